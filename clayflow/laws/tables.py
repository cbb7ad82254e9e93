"""Laws sampled as LAMMPS ``pair_style table linear`` files, and the checks made on them.

A table holds r (um), energy (fJ) and force (nN) on an even grid from r_min to the law's
cutoff, under the keyword ``CLAYFLOW``. ``check_table`` measures it before any run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from clayflow.errors import LawError, ParameterError
from clayflow.store import write_lines
from clayflow.laws.normal import SphereLaw

TABLE_KEYWORD = "CLAYFLOW"


@dataclass(frozen=True)
class Table:
    """A law sampled for ``pair_style table linear`` (r in um, energy fJ, force nN)."""

    r_um: np.ndarray
    energy_fJ: np.ndarray
    force_nN: np.ndarray
    keyword: str = TABLE_KEYWORD

    @property
    def r_min_um(self) -> float:
        return float(self.r_um[0])

    @property
    def cutoff_um(self) -> float:
        return float(self.r_um[-1])

    @property
    def n_points(self) -> int:
        return int(self.r_um.size)


def tabulate(law: SphereLaw, r_min_um: float, n_points: int = 4000) -> Table:
    """Sample a law on an even grid from r_min_um to its cutoff."""
    if not (0 < r_min_um < law.cutoff_um):
        raise ParameterError("table r_min_um", r_min_um, f"0 < r_min_um < cutoff ({law.cutoff_um} um)")
    if not (isinstance(n_points, int) and 10 <= n_points <= 1_000_000):
        raise ParameterError("table n_points", n_points, "an integer in [10, 1000000]")
    r = np.linspace(r_min_um, law.cutoff_um, n_points)
    return Table(r_um=r, energy_fJ=np.asarray(law.energy(r), float),
                 force_nN=np.asarray(law.force(r), float))


def write_table(table: Table, path, header: str = "") -> Path:
    """Write a table file that ``pair_style table linear N`` reads (keyword CLAYFLOW)."""
    path = Path(path)
    lines = ["# clayflow sphere normal law, units micro (r um, energy fJ, force nN)"]
    lines += [f"# {line}" for line in header.splitlines()]
    lines += ["", table.keyword,
              f"N {table.n_points} R {table.r_min_um:.12g} {table.cutoff_um:.12g}", ""]
    for i, (r, e, f) in enumerate(zip(table.r_um, table.energy_fJ, table.force_nN), start=1):
        lines.append(f"{i} {r:.12g} {e:.12e} {f:.12e}")
    return write_lines(path, lines)


def read_table(path, keyword: str = TABLE_KEYWORD) -> Table:
    """Read a table file written by :func:`write_table` (or by LAMMPS ``pair_write``)."""
    lines = Path(path).read_text().splitlines()
    start = table_section(lines, keyword, path)
    n = table_points(lines[start + 1], path)
    rows = [line.split() for line in lines[start + 2:] if line.strip() and not line.startswith("#")]
    data = np.array([[float(x) for x in row[1:4]] for row in rows[:n]])
    return Table(r_um=data[:, 0], energy_fJ=data[:, 1], force_nN=data[:, 2], keyword=keyword)


@dataclass(frozen=True)
class TableCheck:
    """What :func:`check_table` measured (forces nN, lengths um)."""

    max_force_nN: float
    consistency_error: float  # max |F + dE/dr| / max |F|
    interpolation_error: float  # max |F_lin - F| at bin midpoints / max |F|
    cutoff_force_nN: float
    cutoff_energy_fJ: float

    def to_dict(self) -> dict:
        return asdict(self)


def check_table(law: SphereLaw, table: Table, closest_r_um: float | None = None,
                consistency_tol: float = 1e-3, interpolation_tol: float = 1e-3) -> TableCheck:
    """Check a table before a run; raise :class:`LawError` naming what is wrong.

    - no NaN or infinity;
    - F = -dE/dr: central differences of the tabulated energy against the tabulated force;
    - resolution: linear interpolation at bin midpoints against the law itself;
    - cutoff: force and energy vanish at the last point (no jump where pairs leave range);
    - range: the table starts below the closest centre distance the protocol can reach.
    """
    if not (np.all(np.isfinite(table.energy_fJ)) and np.all(np.isfinite(table.force_nN))):
        bad = table.r_um[~(np.isfinite(table.energy_fJ) & np.isfinite(table.force_nN))][0]
        raise LawError(f"the table holds NaN or infinity (first at r = {bad:.6g} um): "
                       "the law is not defined there; raise the table's r_min_um")
    scale = max(float(np.abs(table.force_nN).max()), 1e-300)
    dr = np.diff(table.r_um)
    de_dr = np.diff(table.energy_fJ) / dr
    f_mid = 0.5 * (table.force_nN[1:] + table.force_nN[:-1])
    consistency = float(np.abs(f_mid + de_dr).max() / scale)
    mid = 0.5 * (table.r_um[1:] + table.r_um[:-1])
    interpolation = float(np.abs(f_mid - law.force(mid)).max() / scale)
    result = TableCheck(max_force_nN=scale, consistency_error=consistency,
                        interpolation_error=interpolation,
                        cutoff_force_nN=float(table.force_nN[-1]),
                        cutoff_energy_fJ=float(table.energy_fJ[-1]))
    if interpolation > interpolation_tol:
        raise LawError(f"table too coarse: linear interpolation error {interpolation:.2e} of the "
                       f"largest force (accepted <= {interpolation_tol:g}); raise n_points "
                       f"(now {table.n_points})")
    if consistency > consistency_tol:
        raise LawError(f"energy and force disagree: max |F + dE/dr| = {consistency:.2e} of the "
                       f"largest force (accepted <= {consistency_tol:g}); check the law's energy")
    if abs(result.cutoff_force_nN) > 1e-9 * scale or abs(result.cutoff_energy_fJ) > 1e-9 * scale:
        raise LawError(f"the law does not vanish at its cutoff {table.cutoff_um} um "
                       f"(F = {result.cutoff_force_nN:.3g} nN, E = {result.cutoff_energy_fJ:.3g} fJ)")
    if closest_r_um is not None and table.r_min_um > closest_r_um:
        raise LawError(f"the table starts at r = {table.r_min_um:.6g} um but the protocol can bring "
                       f"sphere centres to {closest_r_um:.6g} um: lower the table's r_min_um "
                       "or stop the approach earlier (end_separation_um)")
    return result




def table_section(lines: list[str], keyword: str, path) -> int:
    """Index of the keyword line of a table section; :class:`LawError` if there is none."""
    for i, line in enumerate(lines):
        if line.strip() == keyword:
            return i
    raise LawError(f"{path} has no table section {keyword}: write it with clayflow law, or give "
                   "the keyword the file uses")


def table_points(parameter_line: str, path) -> int:
    """N from a table's parameter line ``N n R lo hi``; :class:`LawError` if malformed."""
    words = parameter_line.split()
    if len(words) < 2 or words[0] != "N" or not words[1].isdigit():
        raise LawError(f"{path}: the line after the keyword must start 'N <points>', "
                       f"got {parameter_line!r}")
    return int(words[1])
