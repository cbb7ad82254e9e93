"""The columns an assembly deck records (``raw/record.dat``), defined once for decks and analysis.

Every assembly deck writes the sample columns (``setup_row`` flags the rows printed at a
run's setup); walls, stress targets, shear and the free dynamics add theirs. Names carry their unit; stresses are in kPa (= nN/um^2, the pressure unit
of ``units micro``) over the sample volume, compressive positive (LAMMPS's pressure tensor,
``pxx`` ... ``pyz``), from the virial with rigid bodies. The variables are defined in
``templates/assembly/blocks/measure.lmp`` and the wall and load blocks.
"""

from __future__ import annotations

#: (column name, LAMMPS immediate expression) in file order
SAMPLE_RECORD = [
    ("step", "$(step)"),
    ("time_us", "$(time:%.10g)"),
    # 1 on a row printed at the setup of a run (step 0, or the step a resumed run starts
    # from): its stresses hold rigid/small's set-up estimate of the constraint virial, not
    # the virial of a step; analyses leave such rows out of stress results
    ("setup_row", "$(elapsed==0)"),
    ("sample_volume_um3", "$(v_vsample:%.12g)"),
    ("solids_fraction", "$(v_phi:%.10g)"),
    ("void_ratio", "$(v_void:%.10g)"),
    ("pressure_kPa", "$(v_p:%.10g)"),
    ("pxx_kPa", "$(v_pxx:%.10g)"),
    ("pyy_kPa", "$(v_pyy:%.10g)"),
    ("pzz_kPa", "$(v_pzz:%.10g)"),
    ("pxy_kPa", "$(v_pxy:%.10g)"),
    ("pxz_kPa", "$(v_pxz:%.10g)"),
    ("pyz_kPa", "$(v_pyz:%.10g)"),
    ("pair_only_pressure_kPa", "$(v_ppair:%.10g)"),
    ("ke_trans_fJ", "$(c_ket:%.8g)"),
    ("ke_rot_fJ", "$(c_ker:%.8g)"),
    ("pe_fJ", "$(pe:%.10g)"),
    ("lx_um", "$(lx:%.12g)"),
    ("ly_um", "$(ly:%.12g)"),
    ("lz_um", "$(lz:%.12g)"),
]
#: floor (fixed in the lab frame) and lid (the box's top face): force of each wall on the
#: spheres, stress, position, and the bed's total z momentum (pg um/us), which with the drag
#: accounts for the difference between floor and lid forces
WALL_RECORD = [
    ("floor_force_nN", "$(v_ffloor:%.10g)"),
    ("lid_force_nN", "$(v_flid:%.10g)"),
    ("floor_stress_kPa", "$(v_floorstress:%.10g)"),
    ("lid_stress_kPa", "$(v_lidstress:%.10g)"),
    ("floor_z_um", "$(v_zfloor:%.12g)"),
    ("lid_z_um", "$(v_zlid:%.12g)"),
    ("bed_pz_pg_um_per_us", "$(vcm(all,z)*mass(all):%.10g)"),
]
#: x and y walls of an oedometer cell (boundary ``walls``)
LATERAL_WALL_RECORD = [
    ("x_wall_stress_kPa", "$(v_xwallstress:%.10g)"),
    ("y_wall_stress_kPa", "$(v_ywallstress:%.10g)"),
]
SETTLE_RECORD = [("top_sphere_z_um", "$(c_zmax:%.12g)")]
TARGET_RECORD = [("target_stress_kPa", "$(v_ptarget:%.10g)")]
#: oedometer stages: the stage index, the servo's engineering rate of the lid-to-floor height
#: (1/us, positive: the lid rises), kinetic energy over target x solid volume, and 1 where the
#: equilibrium test of a check holds at that row (protocols/assembly/oedometer.py)
OEDOMETER_RECORD = [
    ("stage", "$(v_stage)"),
    ("lid_rate_per_us", "$(v_boxrate:%.10g)"),
    ("kinetic_ratio", "$(v_kinetic:%.10g)"),
    ("equilibrium_check", "$(v_ok)"),
]
SAMPLE_SHEAR_RECORD = [
    ("shear_strain", "$(xz/lz:%.10g)"),
    ("shear_stress_kPa", "$(-v_pxz:%.10g)"),
]
#: free dynamics: total momentum (pg um/us) and energy (fJ), at full precision
MOMENTUM_RECORD = [
    ("px_pg_um_per_us", "$(vcm(all,x)*mass(all):%.17g)"),
    ("py_pg_um_per_us", "$(vcm(all,y)*mass(all):%.17g)"),
    ("pz_pg_um_per_us", "$(vcm(all,z)*mass(all):%.17g)"),
    ("total_energy_fJ", "$(pe+c_ket+c_ker:%.17g)"),
]
