"""MDAnalysis readers of clayflow dumps: the Universe, and per-frame platelet quantities.

MDAnalysis shifts dump coordinates so the box starts at 0, so every distance is measured to
an anchor sphere of the fixed platelet that each dump holds; ``dt`` is always passed (its
default of 1 ps is wrong for ``units micro``). Importing this module imports MDAnalysis.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from clayflow.analysis.fabric import fabric_row, frame_fabric


def open_dump(dump_file, timestep_us: float):
    """An MDAnalysis Universe over a clayflow dump (``dt`` given explicitly, in us)."""
    import MDAnalysis as mda

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # masses guessed: not used here
        return mda.Universe(str(dump_file), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                            additional_columns=["mol"], dt=timestep_us)


class PlateletCurve(AnalysisBase):
    """Per-frame quantities of the driven platelet (molecule 2), in the MDAnalysis
    ``AnalysisBase`` pattern: separation along the approach axis x to the anchor sphere of the
    fixed platelet minus ``offset_um`` (um), net normal force (nN, the applied load taken out),
    drift (um), twist about x (deg) and tilt of its plane normal from where it started (rad).
    ``run()`` returns self; rows are in ``results.rows``.
    """

    def __init__(self, trajectory, offset_um: float, applied_force_nN=None, **kwargs):
        super().__init__(trajectory, **kwargs)
        self.offset_um = offset_um
        self.applied_force_nN = applied_force_nN

    def _prepare(self):
        mol = self._trajectory.ts.data["mol"]
        self.small = np.flatnonzero(mol == 2)
        self.anchor = np.flatnonzero(mol == 1)[0]
        ref = self._trajectory.ts.positions[self.small].astype(float)
        self.ref_yz = ref[:, 1:] - ref[:, 1:].mean(axis=0)
        self.ref_centre = ref.mean(axis=0)
        self.ref_normal = _plane_normal(ref)
        self.rows = []

    def _single_frame(self):
        ts = self._ts
        pos = ts.positions.astype(float)
        small = pos[self.small]
        centre = small.mean(axis=0)
        force = ts.forces[self.small].astype(float).sum(axis=0)
        step = int(ts.data["step"])
        load = 0.0 if self.applied_force_nN is None else float(self.applied_force_nN(step))
        yz = small[:, 1:] - centre[1:]
        twist = math.atan2(float(np.sum(self.ref_yz[:, 0] * yz[:, 1] - self.ref_yz[:, 1] * yz[:, 0])),
                           float(np.sum(self.ref_yz[:, 0] * yz[:, 0] + self.ref_yz[:, 1] * yz[:, 1])))
        normal = _plane_normal(small)
        self.rows.append({
            "step": step, "time_us": float(ts.time),
            "separation_um": float(centre[0] - pos[self.anchor, 0] - self.offset_um),
            # the dump's forces include the applied load (addforce): take it out
            "normal_force_nN": float(force[0] + load),
            "drift_y_um": float(centre[1] - self.ref_centre[1]),
            "drift_z_um": float(centre[2] - self.ref_centre[2]),
            "twist_deg": math.degrees(twist),
            "tilt_rad": float(math.acos(min(1.0, abs(float(normal @ self.ref_normal))))),
        })

    def _conclude(self):
        self.results.rows = self.rows


def platelet_curve(universe, offset_um: float, applied_force_nN=None) -> PlateletCurve:
    """Run :class:`PlateletCurve` over a dump's Universe (``applied_force_nN(step)``: the load)."""
    return PlateletCurve(universe.trajectory, offset_um, applied_force_nN).run()


def _plane_normal(points: np.ndarray) -> np.ndarray:
    """Unit normal of the best plane through a platelet's spheres (smallest singular vector)."""
    return np.linalg.svd(points - points.mean(axis=0), full_matrices=False)[2][-1]


class AssemblyFabric(AnalysisBase):
    """Per snapshot: contacts by class (FF/EF/EE), coordination and the orientation tensor,
    in the MDAnalysis ``AnalysisBase`` pattern; ``run()`` returns self, rows in
    ``results.rows`` (one per frame; a step written twice appears twice)."""

    def __init__(self, trajectory, types, periodic, contact_distance_um: float,
                 cutoff_um: float, **kwargs):
        super().__init__(trajectory, **kwargs)
        self.types = np.asarray(types).astype(int)
        self.periodic = periodic
        self.contact_distance_um = contact_distance_um
        self.cutoff_um = cutoff_um

    def _prepare(self):
        self.rows = []

    def _single_frame(self):
        ts = self._ts
        fab = frame_fabric(ts.positions, ts.dimensions, ts.data["mol"], self.types,
                           self.periodic, self.contact_distance_um, self.cutoff_um)
        self.rows.append(fabric_row(int(ts.data["step"]), float(ts.time), fab))

    def _conclude(self):
        self.results.rows = self.rows
