"""The library of known-good laws shipped in ``potentials/`` (``clayflow law --list``).

``potentials/library.json`` lists each law: its file (a CSV of r_um, force_nN, or a family
with parameters), the interaction and type pairs it was calibrated for, the target it
reproduces (CSV), the calibration statepoint, and how it may carry a tangential law. A law
is loaded by name wherever a law is accepted (``--law NAME``, :func:`load`).
"""

from __future__ import annotations

import json

from clayflow.errors import ParameterError
from clayflow.resources import potentials_dir
from clayflow.laws.normal import SphereLaw, TabulatedLaw, make_law


def entries() -> dict[str, dict]:
    """Every library law by name (the index, as written)."""
    path = potentials_dir() / "library.json"
    if not path.is_file():
        return {}
    return json.loads(path.read_text())


def load(name: str) -> SphereLaw:
    """The library law ``name``."""
    known = entries()
    if name not in known:
        raise ParameterError("law", name, "a library law (" + ", ".join(sorted(known)) + "), a "
                             "family name or a CSV file of r_um, force_nN")
    entry = known[name]
    if "family" in entry:
        return make_law(entry["family"], **entry.get("parameters", {}))
    law = TabulatedLaw.from_csv(potentials_dir() / entry["file"])
    return TabulatedLaw(r_um=law.r_um, force_nN=law.force_nN, source=f"library:{name}")


def resolve_law(text: str, params: dict | None = None, option: str = "--law") -> SphereLaw:
    """A sphere law named on the command line or in a spec: a CSV file of r_um, force_nN, a
    library law (:func:`entries`), or a family (``barrier-well``, ``linear-spring``) with
    ``params``."""
    from pathlib import Path

    if params and (text.lower().endswith(".csv") or text in entries()):
        raise ParameterError(option, text, "a law family (barrier-well, linear-spring) when "
                             f"parameters are given ({', '.join(params)}): a CSV or library "
                             "law has its own")
    if text.lower().endswith(".csv"):
        if not Path(text).is_file():
            raise ParameterError(option, text, "a law family, a library law or an existing CSV file")
        return TabulatedLaw.from_csv(text)
    if text in entries():
        return load(text)
    return make_law(text, **(params or {}))
