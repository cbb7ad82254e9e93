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
    # sphere laws (r, F tables)
    "r_um": "um",
    "force_nN": "nN",
    # pair shear
    "load_nN": "nN",
    "shear_displacement_um": "um",
    "tangential_force_nN": "nN",
    "strength_nN": "nN",
    # cost, accuracy and stability maps ("-": dimensionless)
    "wall_s": "s",
    "curve_error": "-",
    "fraction": "-",
    "stiffness_nN_per_um": "nN/um",
    "law_width": "-",
    "spread_attraction": "-",
    # assemblies
    "void_ratio": "-",
    "solids_fraction": "-",
    "stress_kPa": "kPa",
    "pressure_kPa": "kPa",
    "lid_stress_kPa": "kPa",
    "sigma_v_kPa": "kPa",
    "stress_ratio": "-",
    "shear_stress_kPa": "kPa",
    "shear_strain": "-",
    "n_contacts": "-",
    "S_z": "-",
    "coordination": "-",
}

_LABELS = {
    "separation_um": "Separation h",
    "normal_force_nN": "Normal force",
    "applied_force_nN": "Applied load",
    "rotation_deg": "Rotation about normal",
    "twist_deg": "Twist",
    "step": "Step",
    "time_us": "Time",
    "r_um": "Centre distance r",
    "force_nN": "Sphere normal force",
    "load_nN": "Normal load",
    "shear_displacement_um": "Shear displacement",
    "tangential_force_nN": "Tangential force",
    "strength_nN": "Max tangential force",
    "wall_s": "Cost: wall time of the run",
    "curve_error": "Error: max |F - F_ref| / max |F_ref|, outside contact",
    "fraction": "Timestep / predicted critical timestep 2/omega",
    "stiffness_nN_per_um": "Contact stiffness",
    "law_width": "Law feature width / default width, spacing fixed",
    "spread_attraction": "Peak attraction: (max - min) / mean\nacross rotations",
    "void_ratio": "Void ratio e",
    "solids_fraction": "Solids fraction",
    "stress_kPa": "Stress",
    "pressure_kPa": "Mean stress p",
    "lid_stress_kPa": "Lid stress",
    "sigma_v_kPa": "Vertical stress sigma_v (lid; periodic: virial P_zz)",
    "stress_ratio": "Stress ratio tau / sigma_n",
    "shear_stress_kPa": "Shear stress tau = -P_xz",
    "shear_strain": "Shear strain gamma = xz / lz",
    "n_contacts": "Platelet contacts",
    "S_z": "Orientation order S_z",
    "coordination": "Coordination Z",
}


def axis_label(column: str) -> str:
    """Axis label with unit for a column name, e.g. ``'Separation h (um)'``."""
    unit = COLUMN_UNITS[column]
    name = _LABELS.get(column, column)
    return f"{name} ({unit})" if unit else name
