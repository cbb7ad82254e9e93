"""Settling: the platelets fall under a body force onto the floor of a walled box, with drag.

The body force is an accelerated gravity (``body_accel_um_per_us2``, default 100 um/us^2: real
g = 9.81e-6 um/us^2 would need about 1e9 steps), acting on every sphere with ``fix gravity``;
walls (floor and lid, and the side walls of a ``walls`` box) are ``fix wall/harmonic`` on
the spheres; the drag is ``fix viscous``. All three are atom forces that ``fix rigid/small``
sums into forces and torques on the platelets, so they come before it in the deck. The
record holds the floor force (to compare with the total weight), the bed height (top sphere
surface) and the bed's solids fraction.
"""

from __future__ import annotations

from dataclasses import dataclass

from clayflow.errors import require_positive
from clayflow.protocols.assembly.base import AssemblyProtocol
from clayflow.protocols.assembly.records import LATERAL_WALL_RECORD, SETTLE_RECORD, WALL_RECORD

#: epsilon of ``fix wall/harmonic`` (fJ/um^2), E = epsilon (r - r_c)^2, so the wall's stiffness
#: is 2 epsilon nN/um: epsilon 10 let a sphere through a wall at about 32 kPa (the run stops),
#: 50 held past 30 kPa (docs/assembly.md)
WALL_EPSILON_FJ_PER_UM2 = 50.0


@dataclass(frozen=True)
class SettleProtocol(AssemblyProtocol):
    """Settle a walled assembly onto its floor (acceleration um/us^2, wall epsilon fJ/um^2).

    Loop order of ``run``: check; write the deck; run it (in-process in chunks, or mpirun),
    resuming from the newest checkpoint of an unfinished run; analyse the record and the
    snapshots (void ratio, fabric, contacts by FF/EF/EE).
    """

    n_steps: int = 30000
    body_accel_um_per_us2: float = 100.0
    wall_epsilon_fJ_per_um2: float = WALL_EPSILON_FJ_PER_UM2

    kind = "assembly-settle"
    body_force = "gravity"
    boundaries = ("z-walls", "walls")

    @property
    def title(self) -> str:
        return (f"settling under a body force of {self.body_accel_um_per_us2:g} um/us^2 onto the "
                f"floor, {self.n_steps} steps")

    def check_parameters(self) -> None:
        require_positive("body_accel_um_per_us2", self.body_accel_um_per_us2)
        require_positive("wall_epsilon_fJ_per_um2", self.wall_epsilon_fJ_per_um2)

    def drive_speeds(self) -> dict:
        """A sphere falls at most at its terminal speed under its drag, g tau (um/us)."""
        return {"terminal speed g tau": self.body_accel_um_per_us2 * self.damping_time_us}

    def record(self):
        lateral = LATERAL_WALL_RECORD if self.walls == "all" else []
        return super().record() + WALL_RECORD + lateral + SETTLE_RECORD

    def deck_values(self) -> dict:
        return {"body_accel_um_per_us2": self.body_accel_um_per_us2,
                "wall_epsilon_fJ_per_um2": self.wall_epsilon_fJ_per_um2}
