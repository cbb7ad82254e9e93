"""LAMMPS failures translated into clayflow errors that name the cause and a fix."""

from __future__ import annotations

from ..errors import SimulationError

# (pattern in the LAMMPS message, cause, fix)
_KNOWN_FAILURES = [
    ("Pair distance < table inner cutoff",
     "two spheres came closer than the start of the pair table (the platelets interpenetrated "
     "or the table starts too far out)",
     "tabulate the law from a smaller r_min_um, stop the approach earlier, or lower the load"),
    ("Lost atoms",
     "atoms left the simulation (the run blew up)",
     "reduce the timestep or the drive velocity, or raise the damping"),
    ("Out of range atoms",
     "atoms moved too far in one step (the run blew up)",
     "reduce the timestep or the drive velocity"),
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
