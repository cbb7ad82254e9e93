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

from clayflow.errors import ClayflowError, LawError
from clayflow.laws import (TABLE_KEYWORD, TYPE_PAIRS, SphereLaw, TangentialLaw, contact_spring,
                   table_laws, tabulate, write_table)
from clayflow.resources import templates_dir
from clayflow.store import write_text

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


#: how a deck carries the pair laws: ``pair_style table`` (no tangential law), the granular
#: mapping (table + granular), or the clayflow/table plugin (docs/tangential.md)
PAIR_BACKENDS = ("table", "granular", "plugin")


def pair_values(laws: dict[str, SphereLaw], tangential: dict[str, TangentialLaw], backend: str,
                tables_dir: Path, r_min_um: float, table_points: int,
                masses: dict[str, float] | None = None, plugin_file: str | None = None) -> dict:
    """Write the tables and return the template values of the pair block ``pair_<backend>``.

    ``laws`` and ``tangential`` hold the normal and tangential law of each type pair.
    ``table``: ``pair_style table``, one table per distinct law. ``plugin``: the same tables
    in the clayflow/table style, with each pair's tangential law (``plugin_file``: the
    library's name in ``deck/plugin/``). ``granular``: ``hybrid/overlay table granular``;
    each pair with a tangential law has its law minus the linear contact spring in the table
    and that spring as granular ``hooke``, so the summed normal law is unchanged and
    granular's Coulomb limit acts on the law's contact force; ``masses`` (group -> pg per
    sphere) are re-set after the diameters change (LAMMPS ties mass to diameter and density).
    """
    if backend not in PAIR_BACKENDS:
        raise LawError(f"unknown pair backend {backend!r} (one of {', '.join(PAIR_BACKENDS)})")
    active = {pair for pair, t in tangential.items() if t.active}
    if backend == "table" and active:
        raise LawError("pair_style table has no tangential law: use the granular or plugin backend")
    if backend == "granular" and not active:
        raise LawError("the granular mapping is for tangential laws: without one use pair_style table")
    if backend == "plugin" and not plugin_file:
        raise LawError("the plugin backend needs the plugin's file name in deck/plugin/")
    if backend == "granular":
        springs = {pair: contact_spring(laws[pair]) for pair in active}
        distances = {round(rc, 12) for _, rc in springs.values()}
        if len(distances) > 1:
            raise LawError("on the granular backend every type pair with a tangential law needs "
                           "the same contact distance (granular contact is set by sphere "
                           f"diameters); got {sorted(distances)} um")
    files: dict[int, str] = {}
    names = {}
    carried = table_laws(laws, tangential, backend)
    for pair, law in carried.items():
        key = (id(laws[pair]), law.name)
        if key not in files:
            files[key] = f"{laws[pair].name}-{len(files) + 1}.table"
            write_table(tabulate(law, r_min_um, table_points), tables_dir / files[key],
                        header=f"law: {law.to_dict() if law.name != 'tabulated' else law.source}")
        names[pair] = files[key]
    substyle = "table " if backend == "granular" else ""
    coeffs = [f"pair_coeff      {ti} {tj} {substyle}${{deck}}/tables/{names[pair]} "
              f"{TABLE_KEYWORD} {laws[pair].cutoff_um:.12g}"
              + (f" {plugin_mode(tangential[pair])}" if backend == "plugin" else "")
              for pair, (ti, tj) in TYPE_PAIRS.items()]
    values = {"pair_mode": backend, "table_points": table_points, "pair_coeffs": "\n".join(coeffs)}
    if backend == "plugin":
        values["plugin_file"] = plugin_file
    if backend == "granular":
        values.update(granular_coeffs="\n".join(
            granular_coeff(ti, tj, tangential[pair], springs.get(pair))
            for pair, (ti, tj) in TYPE_PAIRS.items()),
            contact_distance_um=distances.pop(),
            mass_commands="\n".join(f"set             group {group} mass {mass:.12g}"
                                     for group, mass in (masses or {}).items()))
    return values


def plugin_mode(tangential: TangentialLaw) -> str:
    """The clayflow/table tangential arguments of one type pair (k_t nN/um, F_s0 nN).

    >>> plugin_mode(TangentialLaw("coulomb", 20.0, 0.2, offset_nN=0.01))
    'coulomb 20 0.2 0.01'
    """
    if tangential.kind == "none":
        return "none"
    if tangential.kind == "spring":
        return f"spring {tangential.stiffness_nN_per_um:.12g}"
    mode = "coulomb" if tangential.tension == "offset" else "coulomb-lowers"
    return (f"{mode} {tangential.stiffness_nN_per_um:.12g} {tangential.mu_s:.12g} "
            f"{tangential.offset_nN:.12g}")


def granular_coeff(ti: int, tj: int, tangential: TangentialLaw, spring) -> str:
    """The granular coefficient line of one type pair: the contact spring and the tangential
    spring, or nothing at all for a pair without a tangential law (its table has the law)."""
    if spring is None:
        return f"pair_coeff      {ti} {tj} granular hooke 0.0 0.0 tangential linear_nohistory 0.0 0.0"
    return (f"pair_coeff      {ti} {tj} granular hooke {spring[0]:.12g} 0.0 "
            f"tangential linear_history {tangential.stiffness_nN_per_um:.12g} 0.0 "
            f"{tangential.granular_mu:.12g}")


def write_case_deck(deck_dir: Path, template: str, tag: str, values: dict) -> Path:
    """Render one case's deck (``template`` with the values and ``tag``) to ``<tag>.lmp``."""
    return write_text(Path(deck_dir) / f"{tag}.lmp", render(template, {**values, "tag": tag}))


def write_loop_deck(deck_dir: Path, kind: str, tags: list[str]) -> Path:
    """Write ``in.<kind>.lmp``, which runs every case deck in turn (``clear`` between)."""
    includes = "\n".join(f"include         ${{deck}}/{tag}.lmp\nclear" for tag in tags)
    return write_text(Path(deck_dir) / f"in.{kind}.lmp",
                      render("loop.lmp", {"kind": kind, "n_cases": len(tags),
                                          "case_includes": includes}))


def record_values(record: list[tuple[str, str]]) -> dict:
    """Template values ``record_row`` and ``record_title`` for a record definition."""
    return {"record_row": " ".join(expr for _, expr in record),
            "record_title": "# " + " ".join(name for name, _ in record)}
