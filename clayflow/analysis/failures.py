"""Detectors of where a method fails, run on what a case recorded (numpy only).

Each detector looks at one case's ``forces.dat`` columns and returns a :class:`Flag` naming
the failure, where it happened, and the fix, or ``None``. Blow-ups (NaN, lost atoms) stop a
run while it goes (``clayflow.protocols.runner``); these flag what a finished run cannot be
trusted for. Lengths um, forces nN.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from clayflow.laws.curves import INTERPENETRATION_TOLERANCE_UM

#: in-plane force (or twist torque / radius) the driven platelet may feel, as a fraction of
#: the largest normal force, before a static point or a quasi-static sample is suspect
INPLANE_TOLERANCE = 1e-3
#: a separation change this many times the median change between samples is a jump
JUMP_FACTOR = 20.0
#: load control: interaction force this far (fraction of the load range) from the load
LOAD_LAG_TOLERANCE = 0.05


@dataclass(frozen=True)
class Flag:
    """A failure seen in a run: which, in which case, what it means, and the fix."""

    kind: str
    case: str
    message: str
    fix: str

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        return f"{self.case}: {self.message}; fix: {self.fix}"


def interpenetration(case: str, data: dict) -> Flag | None:
    """Negative separation: the layers interlocked or were pushed through each other."""
    h = data["separation_um"]
    if h.min() < -INTERPENETRATION_TOLERANCE_UM:
        return Flag("interpenetration", case,
                    f"separation reached {h.min():.3g} um (< 0): the platelets interpenetrate, "
                    "which is unphysical", "stop the approach earlier (end_separation_um), lower "
                    "the load, or stiffen the contact branch of the law")
    return None


def inplane_imbalance(case: str, data: dict, free_force: tuple, free_torque_x: bool,
                      radius_um: float, method: str, registry_sensitive: bool) -> Flag | None:
    """The driven platelet feels an in-plane force (or twist torque) it is free to follow, and
    its normal force depends on where it is in-plane (``registry_sensitive``: the planner's
    registry index above its tolerance, or unknown, as for edge scenes).

    In a static scan it would move there, so the scan misses whatever that motion does (the
    platelets sliding into registry); in a dynamic run it is the drag of a platelet that lags
    its equilibrium (the drive is too fast to be quasi-static). A jittered platelet without
    lattice order drifts under random in-plane forces too, but its normal force does not care.
    """
    index, where = imbalance_index(data, free_force, free_torque_x, radius_um)
    if index <= INPLANE_TOLERANCE or not registry_sensitive:
        return None
    if method == "static":
        return Flag("static-misses-registry", case,
                    f"the platelet feels an in-plane force of {index:.2g} of the largest normal "
                    f"force at h = {where:.4g} um, which a static scan does not let it follow "
                    "(it would slide, possibly into registry)",
                    "run this case dynamically (method='dynamic') or relax each point "
                    "(relax_steps)")
    return Flag("drive-too-fast", case,
                f"the platelet lags its in-plane equilibrium by a drag force of {index:.2g} of "
                f"the largest normal force at h = {where:.4g} um: not quasi-static",
                "slow the drive (drive_velocity_um_per_us or more n_steps) or weaken the drag")


def imbalance_index(data: dict, free_force: tuple, free_torque_x: bool,
                    radius_um: float) -> tuple[float, float]:
    """(max over samples of |free in-plane force| / max |F_n|, and the h where it is largest).

    The twist torque counts as a force at the platelet's radius."""
    scale = max(float(np.abs(data["normal_force_nN"]).max()), 1e-300)
    parts = []
    if free_force[0]:
        parts.append(data["inplane_force_y_nN"])
    if len(free_force) > 1 and free_force[1]:
        parts.append(data["inplane_force_z_nN"])
    inplane = np.sqrt(sum(p ** 2 for p in parts)) if parts else np.zeros_like(data["step"])
    if free_torque_x:
        inplane = np.maximum(inplane, np.abs(data["torque_x_nN_um"]) / max(radius_um, 1e-300))
    i = int(np.argmax(inplane))
    return float(inplane[i] / scale), float(data["separation_um"][i])


def load_jump(case: str, data: dict) -> Flag | None:
    """Load control: the platelet leaves a branch where the interaction carried the load and
    jumps (snap-in to the well, snap-out of it), or the interaction force lags the applied
    load along the curve (the ramp is too fast).

    Only samples where the platelets interact (|F| above 1 % of the load range) count: a
    platelet falling freely towards the other under its load is not on any branch.
    """
    h, f, load = data["separation_um"], data["normal_force_nN"], data["applied_force_nN"]
    span = max(float(np.ptp(load)), float(np.abs(load).max()), 1e-300)
    interacting = np.abs(f) > 0.01 * span
    balanced = interacting & (np.abs(f - load) <= LOAD_LAG_TOLERANCE * span)
    dh = np.abs(np.diff(h))
    typical = float(np.median(dh[interacting[:-1]])) if interacting[:-1].any() else 0.0
    jumps = np.flatnonzero(balanced[:-1] & (dh > JUMP_FACTOR * typical)) if typical > 0 else []
    if len(jumps):
        i = int(jumps[0])
        return Flag("load-control-jump", case,
                    f"the separation jumped from {h[i]:.4g} to {h[i + 1]:.4g} um at a load of "
                    f"{load[i]:.3g} nN: load control skipped an unstable branch of the curve "
                    "(snap-in/snap-out), so that part is not measured",
                    "measure the full curve under strain control (control='strain')")
    if interacting.sum() >= 5:
        lag = float(np.percentile(np.abs(f - load)[interacting], 90) / span)
        if lag > LOAD_LAG_TOLERANCE:
            return Flag("drive-too-fast", case,
                        f"the interaction force differs from the applied load by {lag:.2g} of "
                        "the load range (90th percentile): the load ramp is not quasi-static",
                        "ramp slower (more n_steps) or strengthen the drag (smaller "
                        "damping_time_us)")
    return None
