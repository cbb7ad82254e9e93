"""What LAMMPS's own ``pair_style table linear`` gives for a table file (``pair_write``).

The deck is ``templates/pair_write.lmp``, rendered into a temporary folder and run in-process;
``pair_write`` writes index, r, energy and force at evenly spaced distances.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from clayflow.deck import render
from clayflow.engine import run_deck
from clayflow.errors import AnalysisError, ParameterError
from clayflow.laws import Table

TEMPLATE = "pair_write.lmp"


def lammps_table_forces(table: Table, table_file: Path, r_um: np.ndarray) -> np.ndarray:
    """Force (nN) that LAMMPS's ``pair_style table linear`` gives at each r of ``r_um``.

    ``table`` is the table written in ``table_file`` (by :func:`clayflow.laws.write_table`):
    its keyword, number of points and cutoff set up the pair style. ``r_um`` must be evenly
    spaced, increasing and inside the table (``pair_write`` samples an even grid between its
    ends).
    """
    r = np.asarray(r_um, dtype=float)
    if r.ndim != 1 or r.size < 2:
        raise ParameterError("r_um", f"an array of shape {r.shape}", "at least two distances")
    step = np.diff(r)
    if not (step[0] > 0 and np.allclose(step, step[0], rtol=1e-6, atol=0.0)):
        raise ParameterError("r_um", f"{r[0]:g}..{r[-1]:g} um", "evenly spaced, increasing distances")
    if r[0] < table.r_min_um or r[-1] > table.cutoff_um:
        raise ParameterError("r_um", f"{r[0]:g}..{r[-1]:g} um",
                             f"distances inside the table, {table.r_min_um:g}..{table.cutoff_um:g} um")
    table_file = Path(table_file).resolve()
    if not table_file.is_file():
        raise ParameterError("table_file", str(table_file),
                             "an existing table file (clayflow.laws.write_table writes one)")
    with tempfile.TemporaryDirectory(prefix="clayflow-pair-write-") as folder:
        folder = Path(folder)
        out = folder / "pair_write.txt"
        deck = folder / "in.pair_write.lmp"
        deck.write_text(render(TEMPLATE, {
            "table_points": table.n_points, "table_file": table_file, "keyword": table.keyword,
            "cutoff_um": table.cutoff_um, "n": r.size,
            "r_first_um": f"{r[0]:.15g}", "r_last_um": f"{r[-1]:.15g}", "out_file": out}))
        run_deck(deck, {}, folder / "log.lammps")
        forces = _pair_write_forces(out)
    if forces.size != r.size:
        raise AnalysisError(f"pair_write wrote {forces.size} forces for {r.size} distances")
    return forces


def _pair_write_forces(path: Path) -> np.ndarray:
    """The force column of a ``pair_write`` file (rows: index r energy force)."""
    try:
        lines = Path(path).read_text().splitlines()
    except OSError as exc:
        raise AnalysisError(f"LAMMPS wrote no pair_write output ({exc})") from None
    rows = [line.split() for line in lines if line.strip()[:1].isdigit()]
    return np.array([float(row[3]) for row in rows if len(row) == 4])
