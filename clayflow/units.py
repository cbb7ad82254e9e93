"""Units, declared once.

clayflow works in LAMMPS ``units micro``: length um, mass pg, time us, force nN
(pg um / us^2), energy fJ, velocity um/us. Column names carry their unit as a suffix and
axis labels are built from the same table, so a column and its label cannot disagree.
"""

#: unit of every quantity clayflow writes, keyed by column name
COLUMN_UNITS = {
    "rotation_deg": "deg",
    "step": "",
    "time_us": "us",
    "separation_um": "um",
    "normal_force_nN": "nN",
    "applied_force_nN": "nN",
    "drift_y_um": "um",
    "drift_z_um": "um",
    "twist_deg": "deg",
    "tilt_rad": "rad",
}

_LABELS = {
    "separation_um": "Separation h",
    "normal_force_nN": "Normal force",
    "applied_force_nN": "Applied load",
    "rotation_deg": "Rotation about normal",
    "twist_deg": "Twist",
}


def axis_label(column: str) -> str:
    """Axis label with unit for a column name, e.g. ``'Separation h (um)'``."""
    unit = COLUMN_UNITS[column]
    name = _LABELS.get(column, column)
    return f"{name} ({unit})" if unit else name
