"""Which backend runs the tangential laws (``auto``, ``granular``, ``plugin``), and why.

``auto`` keeps the granular mapping only where it is the paper's law exactly (every type pair
with a tangential law is Coulomb with F_s0 = 0 on a normal law with a linear contact spring and
no repulsion beyond contact: :func:`clayflow.laws.granular_fit`), and takes the clayflow/table
plugin wherever the law needs it. Without a compiler ``auto`` says so in one line and falls
back to granular with its documented limits, or refuses a law granular cannot express.
``granular`` is refused for such a law; ``plugin`` fails when the plugin cannot be built.
Without any tangential law both run plain ``pair_style table`` (``plugin`` keeps the plugin).
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from pathlib import Path

from clayflow.errors import LawError, ParameterError, PluginBuildError
from clayflow.laws import SphereLaw, TangentialLaw, contact_spring, granular_fit, pair_tangential_laws

BACKENDS = ("auto", "granular", "plugin")
_log = logging.getLogger("clayflow")
_said: set = set()


@dataclass(frozen=True)
class BackendChoice:
    """The backend a run uses (``table``, ``granular`` or ``plugin``), asked for and why.

    ``plugin_path`` is the cached library (not part of the statepoint: it names this machine).
    """

    requested: str
    backend: str
    reason: str
    plugin_path: str | None = None

    def to_dict(self) -> dict:
        return {"requested": self.requested, "backend": self.backend, "reason": self.reason}


class TangentialPairs:
    """Mixin for protocol dataclasses with ``tangential``, ``edge_face_tangential``,
    ``edge_edge_tangential``, ``tangential_backend`` and a ``laws`` mapping per type pair."""

    @property
    def tangential_laws(self) -> dict[str, TangentialLaw]:
        """Tangential law per type pair: face-face, edge-face, edge-edge."""
        return pair_tangential_laws(self.tangential, self.edge_face_tangential,
                                    self.edge_edge_tangential)

    def laws_dict(self) -> dict:
        """The normal and the tangential law per type pair, JSON-ready."""
        return {**super().laws_dict(),
                "tangential": {pair: t.to_dict() for pair, t in self.tangential_laws.items()}}

    @functools.cached_property
    def backend(self) -> BackendChoice:
        """The tangential backend used (table, granular or plugin) and why; builds the plugin
        on first use where it is chosen."""
        return choose_backend(self.tangential_backend, self.laws, self.tangential_laws)


def check_backend_name(name: str) -> str:
    if name not in BACKENDS:
        raise ParameterError("tangential_backend", name, "one of " + ", ".join(BACKENDS))
    return name


def choose_backend(requested: str, laws: dict[str, SphereLaw],
                   tangential: dict[str, TangentialLaw]) -> BackendChoice:
    """Resolve ``requested`` for these per-type-pair laws (see the module docstring)."""
    check_backend_name(requested)
    active = [pair for pair, t in tangential.items() if t.active]
    if requested != "plugin" and not active:
        return BackendChoice(requested, "table", "no tangential law: pair_style table")
    fits = {pair: granular_fit(laws[pair], tangential[pair]) for pair in active}
    cannot, missed = {}, {}  # message -> the type pairs it concerns
    for pair, (why, misses) in fits.items():
        for into, message in ([(cannot, why)] if why else []) + [(missed, m) for m in misses]:
            into.setdefault(message, []).append(pair)
    cannot, missed = _by_pairs(cannot), _by_pairs(missed)
    distances = {round(contact_spring(laws[p])[1], 12) for p, (why, _) in fits.items() if not why}
    if len(distances) > 1:
        cannot.append(f"type pairs with different contact distances {sorted(distances)} um "
                      "(granular contact is set by the sphere diameters)")
    if requested == "granular":
        if cannot:
            raise LawError("the granular mapping cannot express this tangential law ("
                           + "; ".join(cannot) + "): use tangential_backend plugin or auto")
        return BackendChoice(requested, "granular",
                             "requested; granular misses " + "; ".join(missed) if missed
                             else "requested; granular is the paper's law exactly here")
    if requested == "auto" and not cannot and not missed:
        return BackendChoice(requested, "granular", "granular is the paper's law exactly here "
                             "(Coulomb, F_s0 = 0, linear contact spring, no repulsion beyond "
                             "contact)")
    from clayflow.engine.plugin import available_plugin  # compiles on first use (no lammps import)

    needs = "; ".join(([f"granular cannot express {'; '.join(cannot)}"] if cannot else [])
                      + ([f"granular would miss {'; '.join(missed)}"] if missed else []))
    try:
        path = available_plugin()
    except PluginBuildError as exc:
        if requested == "plugin":
            raise
        if cannot:
            raise LawError(f"this tangential law needs the clayflow/table plugin ({needs}), "
                           f"which cannot be built here: {exc}") from None
        _say_once(f"clayflow: the clayflow/table plugin cannot be built ({exc}): using the "
                  f"granular mapping instead, which misses {'; '.join(missed)} "
                  "(docs/tangential.md)")
        return BackendChoice(requested, "granular", f"fallback: the plugin cannot be built "
                             f"({exc}); {needs}")
    reason = "requested" if requested == "plugin" else needs
    return BackendChoice(requested, "plugin", reason, str(path))


def _by_pairs(messages: dict) -> list[str]:
    return [f"{', '.join(pairs)}: {message}" for message, pairs in messages.items()]


def _say_once(line: str) -> None:
    """One line on stderr (logging's last-resort handler, or the caller's) per process."""
    if line not in _said:
        _said.add(line)
        _log.warning(line)


def plugin_file(choice: BackendChoice, deck_dir) -> str | None:
    """Install the chosen plugin into ``deck/plugin/`` (plugin backend); its file name."""
    if choice.backend != "plugin":
        return None
    from clayflow.engine.plugin import install_plugin

    return install_plugin(Path(deck_dir), Path(choice.plugin_path))


def plugin_unavailable() -> str | None:
    """Why the clayflow/table plugin cannot be built here (one line), or None when it can
    (building it on first use, cached)."""
    from clayflow.engine.plugin import available_plugin

    try:
        available_plugin()
    except PluginBuildError as exc:
        return str(exc)
    return None
