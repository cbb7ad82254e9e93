"""LAMMPS failures translated into clayflow errors that name the cause and a fix."""

from __future__ import annotations

from clayflow.errors import SimulationError

#: the cause of a pair inside its table's inner end: a protocol may know a better fix
#: (:meth:`clayflow.protocols.base.ProtocolBase.failure_fix`)
INTERPENETRATION = ("two spheres came closer than the start of the pair table (the platelets "
                    "interpenetrated or the table starts too far out)")
#: the cause of atoms lost from a box: in a walled box a sphere may have gone through a wall
LOST_ATOMS = "atoms left the simulation (the run blew up)"
_INTERPENETRATION_FIX = ("tabulate the law from a smaller r_min_um, stop the approach earlier, "
                         "or lower the load")

# (pattern in the LAMMPS message, cause, fix)
_KNOWN_FAILURES = [
    ("Pair distance < table inner cutoff", INTERPENETRATION, _INTERPENETRATION_FIX),
    ("Pair clayflow/table: distance", INTERPENETRATION, _INTERPENETRATION_FIX),
    ("does not have the layout this plugin was compiled for",
     "the clayflow/table plugin in the deck was built for another LAMMPS version",
     "rebuild it for this LAMMPS (deck/plugin/build.sh, then -var plugin "
     "plugin/clayflow_table.so), or rerun with clayflow, which builds it for its own LAMMPS"),
    ("Unrecognized pair style 'clayflow/table'",
     "the clayflow/table plugin was not loaded (this LAMMPS lacks the PLUGIN package, or the "
     "plugin load line was removed)",
     "use a LAMMPS built with the PLUGIN package and keep the deck's plugin load line"),
    ("Lost atoms",
     LOST_ATOMS,
     "reduce the timestep or the drive velocity, or raise the damping"),
    ("Out of range atoms",
     "atoms moved too far in one step (the run blew up)",
     "reduce the timestep or the drive velocity"),
    ("Rigid body atoms",
     "a rank could not see all the spheres of a platelet it owns (the ghost cutoff, comm_modify "
     "cutoff, is too small for the platelet extent, or the run blew up)",
     "keep clayflow's ghost cutoff rule (body extent + pair cutoff + skin); lower the timestep "
     "or the rate if the run blew up"),
    ("Non-numeric atom coords",
     "atom coordinates became NaN: the run blew up (on several ranks also a ghost cutoff too "
     "close to the platelet extent)",
     "lower the timestep or the strain rate, raise the damping, keep clayflow's ghost cutoff"),
    ("Particle on or inside fix wall surface",
     "a sphere centre reached a wall plane: the harmonic wall is too soft for the stress on it",
     "raise wall_epsilon_fJ_per_um2 (--wall-epsilon), or stop at a lower stress (stop_stress_kPa, stress_max_kPa)"),
    ("Rigid fixes must come before any box changing fix",
     "the deck defines fix deform before fix rigid/small (command order)",
     "write the deck with clayflow and keep its order: force fixes, rigid/small, computes, "
     "then the box-changing fix"),
    ("Triclinic box skew is too large",
     "the shear tilted the box beyond half its x edge",
     "shorten the run or lower the shear rate (gamma < 0.5 lx/lz)"),
    ("Cannot open",
     "LAMMPS could not open a file",
     "check that the run folder is complete and writable (rerun to regenerate the deck)"),
]


def translate_error(message: str, run_dir=None) -> SimulationError:
    """Turn a LAMMPS error message into a clayflow error with cause and fix."""
    text = message.strip()
    for pattern, cause, fix in _KNOWN_FAILURES:
        if pattern in text:
            return SimulationError(cause, run_dir=run_dir, fix=fix, lammps_message=text)
    return SimulationError("LAMMPS stopped with an error", run_dir=run_dir,
                           fix="see log.lammps in the run folder", lammps_message=text)


def with_fix(error: SimulationError, fix: str, run_dir=None) -> SimulationError:
    """``error`` with another fix (and run folder, when given): the same cause and LAMMPS
    message."""
    return SimulationError(error.cause, run_dir=error.run_dir if run_dir is None else run_dir,
                           fix=fix, lammps_message=error.lammps_message)
