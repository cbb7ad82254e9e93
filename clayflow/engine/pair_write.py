"""What LAMMPS's own ``pair_style table`` gives for a table file (``pair_write``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..laws.tables import table_points, table_section
from .inprocess import send_command
from .session import new_lammps


def pair_write_forces(table_file: Path, keyword: str, cutoff_um: float, r_um: np.ndarray,
                      workdir: Path) -> np.ndarray:
    """Force (nN) that LAMMPS's ``pair_style table linear`` gives at each r, via ``pair_write``.

    ``r_um`` must be evenly spaced; LAMMPS evaluates its interpolated table there.
    """
    lines = Path(table_file).read_text().splitlines()
    n_points = table_points(lines[table_section(lines, keyword, table_file) + 1], table_file)
    out = Path(workdir) / "pair_write.txt"
    out.unlink(missing_ok=True)
    lmp = new_lammps(["-log", "none", "-screen", "none"])
    try:
        for cmd in ["units micro", "atom_style atomic", "region box block 0 1 0 1 0 1",
                    "create_box 1 box", "mass 1 1.0", f"pair_style table linear {n_points}",
                    f"pair_coeff 1 1 {table_file} {keyword} {cutoff_um:.12g}",
                    f"pair_write 1 1 {r_um.size} r {r_um[0]:.15g} {r_um[-1]:.15g} {out} CHECK"]:
            send_command(lmp, cmd)
    finally:
        lmp.close()
    rows = [line.split() for line in out.read_text().splitlines()
            if line.strip()[:1].isdigit()]
    return np.array([float(row[3]) for row in rows])
