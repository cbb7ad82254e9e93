"""What every protocol provides, and what every two-platelet protocol shares.

The contract a protocol meets (the runner, the CLI and the study rely on nothing else):

- ``kind``: a class attribute naming it (``"approach"``); its run folders record it as
  ``statepoint["inputs"]["protocol"]`` and its loop deck is ``deck/in.<kind>.lmp``;
- ``check()``: everything checkable before LAMMPS starts; returns what it measured;
- ``case_tags()``: the names of its cases (rotations, loads), in run order;
- ``write_deck(deck_dir)``: a standalone deck: one ``<tag>.lmp`` per case, which writes its
  outputs to ``${out}/<tag>/`` and defines the equal-style variables ``sep`` (um) and ``fn``
  (nN) that the runner watches between chunks; then the loop deck ``in.<kind>.lmp``;
- ``to_dict()``: every input, JSON-ready (the statepoint);
- its analysis function is registered in :mod:`clayflow.protocols.registry`.

Assembly protocols (:mod:`clayflow.protocols.assembly_base`) meet it with one case named after
the kind: their one deck ``in.<kind>.lmp`` writes to ``${out}`` itself, defines ``phi`` and ``p``
(watched), and has a resume deck ``in.<kind>.resume.lmp``; :mod:`.assembly_runner` runs them.
"""

from __future__ import annotations

from dataclasses import asdict

from ..errors import ParameterError
from ..laws import SphereLaw, pair_laws

_STRUCTURED = ("law", "edge_face_law", "edge_edge_law", "big", "small", "tangential",
               "edge_face_tangential", "edge_edge_tangential")


class PairLaws:
    """Mixin for protocol dataclasses with fields law, edge_face_law, edge_edge_law."""

    @property
    def laws(self) -> dict[str, SphereLaw]:
        """Law per type pair: face-face, edge-face, edge-edge."""
        return pair_laws(self.law, self.edge_face_law, self.edge_edge_law)

    @property
    def max_cutoff_um(self) -> float:
        """The longest cutoff of all pair laws (um): the range of the interaction."""
        return max(law.cutoff_um for law in self.laws.values())


class TwoPlatelets(PairLaws):
    """Mixin for protocol dataclasses with fields big, small and the pair laws."""

    @property
    def thickness_um(self) -> float:
        return self.big.thickness_um

    def check_same_thickness(self) -> None:
        """Both platelets must be equally thick (the separation and the scenes assume it)."""
        if self.big.thickness_um != self.small.thickness_um:
            raise ParameterError("small.thickness_um", self.small.thickness_um,
                                 f"the large platelet's thickness ({self.big.thickness_um} um)")

    def to_dict(self) -> dict:
        """Every input as JSON-ready values (the statepoint of a run)."""
        data = {k: ([float(x) for x in v] if isinstance(v, tuple) else v) for k, v in asdict(self).items()
                if k not in _STRUCTURED}
        data["big"] = self.big.to_dict()
        data["small"] = self.small.to_dict()
        data["laws"] = {pair: law.to_dict() for pair, law in self.laws.items()}
        if hasattr(self, "tangential_laws"):
            data["tangential"] = {pair: t.to_dict() for pair, t in self.tangential_laws.items()}
        return data
