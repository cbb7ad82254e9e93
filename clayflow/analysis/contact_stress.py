"""The stress the sphere laws' normal forces carry in a rigid-platelet assembly, law by law.

Love-Weber over the sphere pairs of different platelets within a law's cutoff,

    sigma_ab = (1 / V) sum F(r) (d_a / r) l_b     (symmetrised)

(kPa = nN/um^2; compression positive): F the law's tabulated normal force (nN, repulsive
positive, linear between the table's points as ``pair_style table linear`` is), d the pair's
separation (um), l the branch vector between the two platelets' centres (um; the minimum
image), V the sample volume (um^3). The branch vector, not d: a rigid platelet carries stress
through its body from one contact to the next, and LAMMPS's virial with ``fix rigid/small``
counts it so (its constraint term); with d alone the stress inside the platelets would be
lost. It is split by the law that acts: face-face (sphere types 1 1), edge-face (1 2) and
edge-edge (2 2). Not in it: the tangential springs, the contacts with walls (their branch
from a platelet's centre to the wall) and the body force. Set beside the stresses a run
measured (lid, side walls, virial) it says how much of them the normal laws carry, and which
law carries it. Pairs inside a platelet never act (the deck excludes them) and are left out.
"""

from __future__ import annotations

import csv
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from clayflow.analysis.fabric import TYPE_PAIR_CLASSES, box_matrix, minimum_image, platelet_normals
from clayflow.errors import AnalysisError
from clayflow.laws.tables import Table, read_table
from clayflow.scenes.datafile import read_data_state

#: sphere type pair (lower type first) -> the law's class
LAW_OF_TYPES = {(1, 1): "FF", (1, 2): "EF", (2, 2): "EE"}
_PAIR_COEFF = re.compile(r"^pair_coeff\s+(\d+)\s+(\d+)\s+(\S+\.table)\s+(\S+)", re.MULTILINE)


def deck_tables(deck_file) -> dict[str, Table]:
    """The normal law's table of each class (FF, EF, EE) from an assembly deck's
    ``pair_coeff`` lines (``${deck}`` is the deck's folder). Refused for a deck whose normal
    law is not in its tables alone: the granular backend puts the contact spring in
    ``pair granular``."""
    deck_file = Path(deck_file)
    text = deck_file.read_text()
    if re.search(r"^pair_style\s+hybrid/overlay\s+table.*granular", text, re.MULTILINE):
        raise AnalysisError(f"{deck_file}: the granular backend splits the normal law between "
                            "pair table and pair granular; the stress by law needs the table or "
                            "plugin backend (--tangential-backend plugin)")
    tables = {}
    for i, j, path, keyword in _PAIR_COEFF.findall(text):
        law = LAW_OF_TYPES[tuple(sorted((int(i), int(j))))]
        tables[law] = read_table(path.replace("${deck}", str(deck_file.parent)), keyword)
    if set(tables) != set(TYPE_PAIR_CLASSES):
        raise AnalysisError(f"{deck_file}: pair_coeff lines with tables for {sorted(tables)}, "
                            "not for every type pair (1 1, 1 2, 2 2)")
    return tables


@dataclass(frozen=True)
class Wall:
    """A ``fix wall/harmonic`` plane: normal ``axis`` (0 x, 1 y, 2 z) at ``position_um``;
    ``side`` +1 for a lower wall (it pushes spheres to +axis), -1 for an upper one. It acts on
    a sphere whose centre is within ``cutoff_um`` of it with 2 epsilon (cutoff - distance) nN."""

    axis: int
    position_um: float
    side: int
    epsilon_fJ_per_um2: float
    cutoff_um: float


def oedometer_walls(box_lo, box_hi, floor_z_um: float, lid_z_um: float, side_walls: bool,
                    epsilon_fJ_per_um2: float, cutoff_um: float) -> list[Wall]:
    """The walls of an oedometer deck (walls_z.lmp, walls_all.lmp): floor and lid, and with
    ``side_walls`` the x and y box faces."""
    planes = [(2, floor_z_um, 1), (2, lid_z_um, -1)]
    if side_walls:
        planes += [(a, box_lo[a], 1) for a in (0, 1)] + [(a, box_hi[a], -1) for a in (0, 1)]
    return [Wall(a, float(z), side, epsilon_fJ_per_um2, cutoff_um) for a, z, side in planes]


def law_stress(positions, dimensions, mol, types, periodic, tables: dict[str, Table],
               volume_um3: float, walls: list[Wall] = ()) -> dict:
    """The normal laws' stress of one configuration, by law (module docstring), and what
    ``walls`` carry.

    ``positions`` (n, 3) um, wrapped into the box or not, ``dimensions`` MDAnalysis box
    (orthogonal where an axis is not periodic), ``periodic`` per axis. Returns per law (FF, EF, EE):
    ``stress_kPa`` (3 x 3), ``pairs`` (sphere pairs within its cutoff) and ``repulsive_pairs``;
    ``laws_kPa``, their sum; with walls (positions then in the deck's own frame, not shifted):
    ``walls_kPa``, the walls' forces on the spheres with the branch from each platelet's
    centre to the wall plane, ``bodies_kPa`` = laws + walls (what the normal forces carry),
    and ``boundary_kPa``, the walls' mean traction -(1 / V) sum x_w (x) f_w: the sample's whole
    mean stress in static equilibrium, which ``bodies_kPa`` falls short of by what the
    tangential springs carry (and inertia).
    """
    from MDAnalysis.lib.distances import self_capped_distance

    if not volume_um3 > 0.0:
        raise AnalysisError(f"sample volume {volume_um3} um^3: must be > 0")
    positions = np.asarray(positions, np.float64)
    mol = np.asarray(mol).astype(np.int64)
    types = np.asarray(types).astype(np.int64)
    periodic = np.asarray(periodic, bool)
    cutoff = max(t.cutoff_um for t in tables.values())
    dims = np.asarray(dimensions, np.float64).copy()
    if not periodic.all():  # walled boxes are orthogonal; no pair across a wall
        dims[:3][~periodic] += 2.0 * cutoff + 1.0
    # the search finds the candidates (its distances are single precision); the separations
    # are recomputed in double precision
    pairs, _ = self_capped_distance(positions, max_cutoff=cutoff * (1 + 1e-6), box=dims,
                                    method="pkdtree")
    i, j = pairs[:, 0], pairs[:, 1]
    keep = mol[i] != mol[j]
    i, j = i[keep], j[keep]
    h = box_matrix(dims)
    d = minimum_image(positions[j] - positions[i], h, periodic)
    r = np.linalg.norm(d, axis=1)
    # each sphere's offset from its platelet's centre, so that the branch between the centres
    # goes through the image of this very pair
    ids, centres, _ = platelet_normals(positions, mol, h, periodic)
    body = np.searchsorted(ids, mol)
    offset = minimum_image(positions - centres[body], h, periodic)
    branch = d - offset[j] + offset[i]
    lo, hi = np.minimum(types[i], types[j]), np.maximum(types[i], types[j])
    out, total = {}, np.zeros((3, 3))
    for (a, b), law in LAW_OF_TYPES.items():
        table = tables[law]
        mine = (lo == a) & (hi == b) & (r < table.cutoff_um)
        rr = r[mine]
        force = np.interp(rr, table.r_um, table.force_nN)
        stress = np.einsum("p,pa,pb->ab", force / rr, d[mine], branch[mine]) / volume_um3
        stress = 0.5 * (stress + stress.T)
        total += stress
        out[law] = {"stress_kPa": stress.tolist(), "pairs": int(mine.sum()),
                    "repulsive_pairs": int(np.sum(force > 0.0))}
    out["laws_kPa"] = total.tolist()
    if walls:
        carried, boundary = np.zeros((3, 3)), np.zeros((3, 3))
        for wall in walls:
            gap = wall.side * (positions[:, wall.axis] - wall.position_um)
            near = np.flatnonzero(gap < wall.cutoff_um)
            force = np.zeros((near.size, 3))
            force[:, wall.axis] = wall.side * 2.0 * wall.epsilon_fJ_per_um2 * (
                wall.cutoff_um - gap[near])
            at_wall = positions[near].copy()
            at_wall[:, wall.axis] = wall.position_um
            arm = offset[near].copy()
            arm[:, wall.axis] += at_wall[:, wall.axis] - positions[near, wall.axis]
            carried -= np.einsum("pa,pb->ab", arm, force) / volume_um3
            boundary -= np.einsum("pa,pb->ab", at_wall, force) / volume_um3
        carried = 0.5 * (carried + carried.T)
        out.update(walls_kPa=carried.tolist(), bodies_kPa=(total + carried).tolist(),
                   boundary_kPa=(0.5 * (boundary + boundary.T)).tolist())
    return out


def oedometer_law_stresses(run_dir) -> list[dict]:
    """Per stage of an oedometer run folder: what the normal laws and the walls carry of the
    stage's measured stresses, from its end state (``raw/stage<k>.data``, ``stage<k>.lid``).

    The reference stress is the walls' mean traction where walls give it (floor and lid: the
    vertical; side walls: the horizontal, ``walls`` boxes) and the virial of the stage row
    otherwise (a periodic oedometer's P_zz; periodic sides' (P_xx + P_yy) / 2, over the bed's
    volume, which the floor and lid do not push). Per row:
    ``sigma_v_kPa``, ``sigma_h_kPa`` (the references), ``K0`` (theirs), ``K0_normal`` (the
    normal laws and the walls alone), ``normal_v`` and ``normal_h`` (the share of sigma_v and
    sigma_h they carry; 1 - that is the tangential springs' share, and inertia's), and per law
    and the walls ``<name>_v`` and ``<name>_h`` (shares of sigma_v and sigma_h).
    """
    run_dir = Path(run_dir)
    start = json.loads((run_dir / "summary.json").read_text())["start"]
    inputs = json.loads((run_dir / "statepoint.json").read_text())["inputs"]
    tables = deck_tables(run_dir / "deck" / "in.assembly-oedometer.lmp")
    periodic = [bool(p) for p in start["periodic"]]
    with open(run_dir / "stages.csv") as handle:
        stages = list(csv.DictReader(handle))
    rows = []
    for stage in stages:
        k = int(stage["stage"])
        state = read_data_state(run_dir / "raw" / f"stage{k}.data")
        lo, hi = np.array(state["box_lo"]), np.array(state["box_hi"])
        walls = []
        if not periodic[2]:
            lid = float((run_dir / "raw" / f"stage{k}.lid").read_text().split()[0])
            walls = oedometer_walls(lo, hi, start["floor_z_um"], lid, not periodic[0],
                                    inputs["wall_epsilon_fJ_per_um2"], 0.5 * start["thickness_um"])
        volume = start["solid_volume_um3"] / float(stage["solids_fraction"])
        found = law_stress(state["xyz"], [*(hi - lo), 90.0, 90.0, 90.0], state["mol"],
                           state["types"], periodic, tables, volume, walls)
        carried = np.array(found.get("bodies_kPa", found["laws_kPa"]))
        if walls:
            boundary = np.array(found["boundary_kPa"])
            sigma_v = boundary[2, 2]
        else:
            sigma_v = float(stage["virial_pzz_kPa"])
        sigma_h = (0.5 * (boundary[0, 0] + boundary[1, 1]) if not periodic[0]
                   else float(stage["side_virial_kPa"]))
        row = {"stage": k, "branch": stage["branch"], "target_kPa": float(stage["target_kPa"]),
               "sigma_v_kPa": sigma_v, "sigma_h_kPa": sigma_h, "K0": sigma_h / sigma_v,
               "K0_normal": 0.5 * (carried[0, 0] + carried[1, 1]) / carried[2, 2],
               "normal_v": carried[2, 2] / sigma_v,
               "normal_h": 0.5 * (carried[0, 0] + carried[1, 1]) / sigma_h}
        parts = {law: found[law]["stress_kPa"] for law in TYPE_PAIR_CLASSES}
        if walls:
            parts["walls"] = found["walls_kPa"]
        for name, stress in parts.items():
            stress = np.array(stress)
            row[f"{name}_v"] = stress[2, 2] / sigma_v
            row[f"{name}_h"] = 0.5 * (stress[0, 0] + stress[1, 1]) / sigma_h
        rows.append(row)
    return rows
