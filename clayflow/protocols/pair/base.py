"""What the two-platelet protocols share: a large platelet, a small one, the pair laws."""

from __future__ import annotations

from clayflow.protocols.base import PairLaws, ProtocolBase
from clayflow.scenes.face_face import check_same_thickness


class TwoPlatelets(PairLaws, ProtocolBase):
    """Mixin for protocol dataclasses with fields big, small and the pair laws."""

    structured_fields = ("law", "edge_face_law", "edge_edge_law", "big", "small", "tangential",
                         "edge_face_tangential", "edge_edge_tangential")
    watch = ("sep", "fn")

    @property
    def thickness_um(self) -> float:
        return self.big.thickness_um

    def check_same_thickness(self) -> None:
        """Both platelets must be equally thick (the separation and the scenes assume it)."""
        check_same_thickness(self.big, self.small)

    def to_dict(self) -> dict:
        """Every input as JSON-ready values (the statepoint of a run)."""
        return {**super().to_dict(), "big": self.big.to_dict(), "small": self.small.to_dict(),
                **self.laws_dict()}

    def describe(self, watched: dict) -> str:
        return f"h = {watched['sep']:.5f} um  F = {watched['fn']:.4g} nN"

    def blowup(self) -> tuple[str, str]:
        return ("the platelet force or position",
                "reduce timestep_us (or let clayflow choose it) or raise the damping")
