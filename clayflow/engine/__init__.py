"""The engine: the only part of clayflow that imports ``lammps``.

Three steps, as for any file-based calculator: a deck is written elsewhere (``clayflow.deck``);
here it is executed, in-process (``run_deck``) or as ``lmp`` / ``mpirun`` (``run_lmp``); the
results are read by ``clayflow.analysis`` from the files LAMMPS wrote. ``plugin`` compiles,
caches and installs the clayflow/table pair style (it imports no ``lammps`` either).
"""

from clayflow.engine.external import die_with_parent, lmp_executable, run_lmp
from clayflow.engine.failures import translate_error
from clayflow.engine.inprocess import Progress, logical_lines, open_deck, run_deck
from clayflow.engine.plugin import PAIR_STYLE, available_plugin, build_plugin, install_plugin
from clayflow.engine.session import new_lammps, preload_mpi

__all__ = ["PAIR_STYLE", "Progress", "available_plugin", "build_plugin", "die_with_parent",
           "install_plugin",
           "lmp_executable", "logical_lines", "new_lammps", "open_deck", "preload_mpi",
           "run_deck", "run_lmp", "translate_error"]
