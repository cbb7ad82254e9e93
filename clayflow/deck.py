"""Render LAMMPS decks from ``templates/`` into a run folder's ``deck/``.

Templates are plain LAMMPS input with two kinds of placeholder:
``{{ name }}`` is replaced by a value, and a line ``{{> blocks/file.lmp }}`` is replaced by
that block (rendered with the same values). Inside an include path, ``[name]`` picks a
block by value (``drive_[control].lmp``). Rendering fails loudly on a missing value. LAMMPS
variables (``${deck}``, ``$(step)``) pass through untouched.

A rendered deck is standalone: its paths are relative to ``${deck}`` (default ``.``) and its
outputs go to ``${out}`` (default ``../raw``), so ``lmp -in`` from the deck folder runs it,
and the in-process engine runs the very same files with ``-var deck ... -var out ...``.

Every protocol writes its deck the same way: one case deck ``<tag>.lmp`` per case (rotation,
load, ...) with its data file under ``data/``, then the loop deck ``in.<kind>.lmp`` that
includes them all (written last: its presence marks a complete deck).
"""

from __future__ import annotations

import re
from pathlib import Path

from .errors import ClayflowError, LawError
from .laws import (TABLE_KEYWORD, TYPE_PAIRS, SphereLaw, TangentialLaw, contact_spring,
                   table_laws, tabulate, write_table)
from .resources import templates_dir

_VALUE = re.compile(r"\{\{\s*([A-Za-z_][A-Za-z0-9_]*)\s*\}\}")
_INCLUDE = re.compile(r"^[ \t]*\{\{>\s*([^}\s]+)\s*\}\}[ \t]*$", re.MULTILINE)
_PICK = re.compile(r"\[([A-Za-z_][A-Za-z0-9_]*)\]")


class TemplateError(ClayflowError, KeyError):
    """A template names a value or block that was not given."""

    def __str__(self):
        return self.args[0]


def render(template: str, values: dict, folder: Path | None = None, _depth: int = 0) -> str:
    """Render a template file (name relative to ``folder``, default the shipped templates)."""
    folder = templates_dir() if folder is None else Path(folder)
    path = folder / template
    if not path.is_file():
        raise TemplateError(f"template {template} not found in {folder}")
    if _depth > 8:
        raise TemplateError(f"includes nested too deeply at {template}")
    text = path.read_text()

    def include(match):
        name = _PICK.sub(lambda m: str(_value(values, m.group(1), template)), match.group(1))
        return render(name, values, folder, _depth + 1).rstrip("\n")

    text = _INCLUDE.sub(include, text)
    return _VALUE.sub(lambda m: str(_value(values, m.group(1), template)), text)


def _value(values: dict, key: str, template: str):
    if key not in values:
        raise TemplateError(f"template {template} needs a value for '{key}'")
    value = values[key]
    if isinstance(value, float):
        return f"{value:.12g}"
    return value


def pair_values(laws: dict[str, SphereLaw], tangential: TangentialLaw, tables_dir: Path,
                r_min_um: float, table_points: int, masses: dict[str, float] | None = None) -> dict:
    """Write the tables and return the template values of the pair block.

    Without a tangential law: ``pair_style table``, one table per distinct law. With one:
    ``hybrid/overlay table granular``; each table holds its law minus the linear contact
    spring, and granular ``hooke`` carries that spring, so the summed normal law is unchanged
    and granular's Coulomb limit acts on the law's contact force. ``masses`` (group -> pg per
    sphere) are re-set after the diameters change (LAMMPS ties mass to diameter and density).
    """
    if tangential.active:
        springs = {pair: contact_spring(law) for pair, law in laws.items()}
        distances = {round(rc, 12) for _, rc in springs.values()}
        if len(distances) != 1:
            raise LawError("with a tangential law every type pair needs the same contact distance "
                           f"(granular contact is set by sphere diameters); got {sorted(distances)} um")
    files: dict[int, str] = {}
    names = {}
    for pair, law in table_laws(laws, tangential).items():
        key = id(laws[pair])
        if key not in files:
            files[key] = f"{laws[pair].name}-{len(files) + 1}.table"
            write_table(tabulate(law, r_min_um, table_points), tables_dir / files[key],
                        header=f"law: {law.to_dict() if law.name != 'tabulated' else law.source}")
        names[pair] = files[key]
    substyle = "table " if tangential.active else ""
    coeffs = [f"pair_coeff      {ti} {tj} {substyle}${{deck}}/tables/{names[pair]} "
              f"{TABLE_KEYWORD} {laws[pair].cutoff_um:.12g}" for pair, (ti, tj) in TYPE_PAIRS.items()]
    values = {"pair_mode": "table", "table_points": table_points, "pair_coeffs": "\n".join(coeffs)}
    if tangential.active:
        granular = [f"pair_coeff      {ti} {tj} granular hooke {springs[pair][0]:.12g} 0.0 "
                    f"tangential linear_history {tangential.stiffness_nN_per_um:.12g} 0.0 "
                    f"{tangential.granular_mu:.12g}" for pair, (ti, tj) in TYPE_PAIRS.items()]
        values.update(pair_mode="granular", granular_coeffs="\n".join(granular),
                      contact_distance_um=distances.pop(),
                      mass_commands="\n".join(f"set             group {group} mass {mass:.12g}"
                                               for group, mass in (masses or {}).items()))
    return values


def write_case_deck(deck_dir: Path, template: str, tag: str, values: dict) -> Path:
    """Render one case's deck (``template`` with the values and ``tag``) to ``<tag>.lmp``."""
    path = Path(deck_dir) / f"{tag}.lmp"
    path.write_text(render(template, {**values, "tag": tag}))
    return path


def write_loop_deck(deck_dir: Path, kind: str, tags: list[str]) -> Path:
    """Write ``in.<kind>.lmp``, which runs every case deck in turn (``clear`` between)."""
    includes = "\n".join(f"include         ${{deck}}/{tag}.lmp\nclear" for tag in tags)
    path = Path(deck_dir) / f"in.{kind}.lmp"
    path.write_text(render("loop.lmp", {"kind": kind, "n_cases": len(tags),
                                        "case_includes": includes}))
    return path
