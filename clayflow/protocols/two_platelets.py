"""What every two-platelet protocol shares: the platelets, the pair laws, their statepoint."""

from __future__ import annotations

from dataclasses import asdict

from ..laws import SphereLaw, pair_laws

_STRUCTURED = ("law", "edge_face_law", "edge_edge_law", "big", "small", "tangential")


class TwoPlatelets:
    """Mixin for protocol dataclasses with fields big, small, law, edge_face_law, edge_edge_law."""

    @property
    def thickness_um(self) -> float:
        return self.big.thickness_um

    @property
    def laws(self) -> dict[str, SphereLaw]:
        """Law per type pair: face-face, edge-face, edge-edge."""
        return pair_laws(self.law, self.edge_face_law, self.edge_edge_law)

    def to_dict(self) -> dict:
        """Every input as JSON-ready values (the statepoint of a run)."""
        data = {k: ([float(x) for x in v] if isinstance(v, tuple) else v) for k, v in asdict(self).items()
                if k not in _STRUCTURED}
        data["big"] = self.big.to_dict()
        data["small"] = self.small.to_dict()
        data["laws"] = {pair: law.to_dict() for pair, law in self.laws.items()}
        if hasattr(self, "tangential"):
            data["tangential"] = self.tangential.to_dict()
        return data
