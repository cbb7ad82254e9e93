"""The columns every pair-scene deck records, defined once for the decks and the analysis.

A deck writes one row per sample to ``forces.dat``: the header line (``record_title``) names the
columns with their units, each row (``record_row``) is LAMMPS's own double-precision values.
The variables are defined in ``templates/blocks/measure.lmp`` and the drive blocks.
"""

from __future__ import annotations

#: (column name, LAMMPS immediate expression) in file order
APPROACH_RECORD = [
    ("step", "$(step)"),
    ("time_us", "$(time:%.10g)"),
    ("separation_um", "$(v_sep:%.12g)"),
    ("normal_force_nN", "$(v_fn:%.12g)"),
    ("inplane_force_y_nN", "$(v_fy:%.12g)"),
    ("inplane_force_z_nN", "$(v_fz:%.12g)"),
    ("drift_y_um", "$(v_dy:%.12g)"),
    ("drift_z_um", "$(v_dz:%.12g)"),
    ("twist_deg", "$(v_twist:%.10g)"),
    ("torque_x_nN_um", "$(v_tx:%.12g)"),
    ("applied_force_nN", "$(v_load:%.12g)"),
]


SHEAR_RECORD = [
    ("step", "$(step)"),
    ("time_us", "$(time:%.10g)"),
    ("separation_um", "$(v_sep:%.12g)"),
    ("normal_force_nN", "$(v_fn:%.12g)"),
    ("tangential_force_nN", "$(v_ft:%.12g)"),
    ("shear_displacement_um", "$(v_shear:%.12g)"),
    ("drift_z_um", "$(v_dz:%.12g)"),
    ("twist_deg", "$(v_twist:%.10g)"),
    ("applied_force_nN", "$(v_load:%.12g)"),
]
