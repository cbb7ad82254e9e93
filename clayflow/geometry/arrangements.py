"""Sphere arrangements in the platelet plane: the hexagonal lattice, its jitter, Poisson disks,
blue noise, Lloyd-relaxed points and the golden-angle spiral.

All lengths in um. Functions are pure numpy/scipy and deterministic for a given seed.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix, diags
from scipy.sparse.linalg import factorized
from scipy.spatial import Delaunay, cKDTree

from clayflow.errors import ParameterError


def lattice_sites(spacing: float, reach: float) -> np.ndarray:
    """Hexagonal lattice sites (um) within a square of half-side ``reach`` around 0."""
    n = int(math.ceil(reach / spacing / (math.sqrt(3.0) / 2.0))) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    i, j = i.ravel().astype(float), j.ravel().astype(float)
    u = (i + 0.5 * j) * spacing
    v = (math.sqrt(3.0) / 2.0) * j * spacing
    return np.stack([u, v], axis=1)


def jitter_offsets(n: int, width_um: float, seed: int) -> np.ndarray:
    """(n, 2) uniform random offsets inside a square of side ``width_um`` (um), seeded."""
    rng = np.random.default_rng(seed)
    half = 0.5 * width_um
    return rng.uniform(-half, half, size=(n, 2))


#: the closest two face spheres of a Poisson-disk platelet may come, as a fraction of the
#: lattice spacing: at the lattice's number density this covers 33 % of the plane with the
#: exclusion discs, well below random sequential addition's jamming limit (54.7 %), so the
#: placement never stalls
POISSON_MIN_DISTANCE_FRACTION = 0.6


def poisson_disk(n: int, inside, bounds: tuple, min_distance_um: float, seed: int,
                 fixed: np.ndarray | None = None, max_attempts: int = 200) -> np.ndarray:
    """n points by random sequential addition: uniform candidates, none closer than
    ``min_distance_um`` to a point already placed (or to ``fixed`` points).

    ``inside(points) -> mask`` says where points may go; ``bounds`` = (umin, umax, vmin, vmax).
    A cell grid of side min_distance/sqrt(2) holds at most one point per cell, so each
    candidate checks its 5 x 5 neighbourhood only. Deterministic for a given seed.
    """
    rng = np.random.default_rng(seed)
    cell = min_distance_um / math.sqrt(2.0)
    umin, umax, vmin, vmax = bounds
    nu, nv = int((umax - umin) / cell) + 1, int((vmax - vmin) / cell) + 1
    grid = -np.ones((nu + 4, nv + 4), dtype=np.int64)
    points = np.empty((n, 2))
    others = np.zeros((0, 2)) if fixed is None else np.asarray(fixed, float)
    store = np.vstack([others, np.zeros((n, 2))])

    def cell_of(p):
        return int((p[0] - umin) / cell) + 2, int((p[1] - vmin) / cell) + 2

    for k, p in enumerate(others):
        i, j = cell_of(p)
        if 0 <= i < nu + 4 and 0 <= j < nv + 4:
            grid[i, j] = k
    count, filled = 0, others.shape[0]
    limit2 = min_distance_um ** 2
    attempts = 0
    while count < n:
        batch = rng.uniform((umin, vmin), (umax, vmax), size=(max(64, 2 * (n - count)), 2))
        batch = batch[inside(batch)]
        for p in batch:
            attempts += 1
            i, j = cell_of(p)
            near = grid[i - 2:i + 3, j - 2:j + 3]
            near = near[near >= 0]
            if near.size and (((store[near] - p) ** 2).sum(axis=1) < limit2).any():
                continue
            grid[i, j] = filled
            store[filled] = p
            points[count] = p
            filled += 1
            count += 1
            if count == n:
                break
        if attempts > max_attempts * n:
            raise ParameterError("arrangement", "poisson-disk",
                                 f"a density random sequential addition can reach (placed only "
                                 f"{count} of {n} spheres)")
    return points


#: blue noise: the closest two face spheres may come, as a fraction of the lattice spacing:
#: at the lattice density the exclusion discs then cover 0.9069 x 0.8^2 = 58 % of the plane,
#: beyond random sequential addition's jamming limit (54.7 %), so it is reached by relaxation
BLUE_NOISE_MIN_DISTANCE_FRACTION = 0.8
#: Lloyd relaxation: centroidal-Voronoi iterations after the equal-area transport
LLOYD_ITERATIONS = 10
#: equal-area transport: rounds (weights solved, points to their cells' centroids) and the
#: Newton steps on the weights in each
TRANSPORT_ROUNDS = 2
TRANSPORT_NEWTON_STEPS = 4
#: Lloyd relaxation: sample points per lattice spacing (a square grid; its cells are l/6 wide)
LLOYD_SAMPLES_PER_SPACING = 6
#: the golden angle (rad) between successive points of a Vogel spiral
GOLDEN_ANGLE_RAD = math.pi * (3.0 - math.sqrt(5.0))


def relaxed_apart(start: np.ndarray, depth, face_from_um: float, min_distance_um: float,
                  fixed: np.ndarray, max_iterations: int = 400) -> np.ndarray:
    """``start`` points pushed apart until none is closer than ``min_distance_um`` (um) to
    another or to a ``fixed`` point (blue noise, a maximal Poisson-disk set).

    Each iteration moves the two points of every pair closer than 1.02 x the minimum distance
    apart by half their overlap (a fixed partner: the whole overlap, on the free point); a
    point moved to ``depth(points) < face_from_um`` (um inside the outline) goes back to that
    depth along the depth's gradient. Deterministic (no random numbers). Raises ParameterError
    if it does not get there.
    """
    fixed = np.asarray(fixed, float)
    n_fixed = fixed.shape[0]
    points = np.array(start, float)
    reach = 1.02 * min_distance_um
    for _ in range(max_iterations):
        every = np.vstack([fixed, points])
        pairs = cKDTree(every).query_pairs(reach, output_type="ndarray")
        pairs = pairs[pairs[:, 1] >= n_fixed]  # sorted i < j: j is free
        gap = every[pairs[:, 1]] - every[pairs[:, 0]]
        r = np.linalg.norm(gap, axis=1)
        if (r >= min_distance_um).all():
            return points
        share = np.where(pairs[:, 0] < n_fixed, 1.0, 0.5)
        push = (share * (reach - r) / np.maximum(r, 1e-12 * reach))[:, None] * gap
        move = np.zeros_like(every)
        np.add.at(move, pairs[:, 1], push)
        np.add.at(move, pairs[:, 0], -push)
        points = _kept_inside(points + move[n_fixed:], depth, face_from_um)
    r_min = float(cKDTree(np.vstack([fixed, points])).query(points, k=2)[0][:, 1].min())
    if r_min < min_distance_um:
        raise ParameterError("arrangement", "blue-noise",
                             f"a minimum distance relaxation reaches (got {r_min:.4g} um of "
                             f"{min_distance_um:.4g} um in {max_iterations} iterations)")
    return points


def _kept_inside(points: np.ndarray, depth, depth_from_um: float) -> np.ndarray:
    """Points with ``depth(p) < depth_from_um`` moved up the depth's gradient (by central
    differences over 1e-6 um) until they are at that depth (um)."""
    short = depth_from_um - depth(points)
    out = short > 0
    if out.any():
        p, eps = points[out], 1e-6
        grad = np.stack([(depth(p + eps * e) - depth(p - eps * e)) / (2.0 * eps)
                         for e in np.eye(2)], axis=1)
        points = points.copy()
        points[out] = p + short[out, None] * grad / np.linalg.norm(grad, axis=1, keepdims=True)
    return points


def lloyd_relaxed(start: np.ndarray, depth, domain_from_um: float, spacing_um: float,
                  reach_um: float, fixed: np.ndarray, iterations: int = LLOYD_ITERATIONS) -> np.ndarray:
    """Centroidal-Voronoi (Lloyd) iterations of ``start`` points (um), ``fixed`` points
    (the rim) taking part as generators that never move.

    The domain is every point with ``depth(p) >= domain_from_um`` (um) inside the square of
    half-side ``reach_um`` (:func:`domain_samples`); each iteration assigns every sample to
    its nearest generator (scipy's cKDTree) and moves each free generator to the mean of its
    samples. Lloyd evens out density differences over a few spacings; longer ones relax by
    about (spacing / wavelength)^2 per iteration, so a few iterations keep the start's
    large-scale density (use :func:`equal_area_transport` first). No random numbers.
    """
    samples = domain_samples(depth, domain_from_um, spacing_um, reach_um)
    fixed = np.asarray(fixed, float)
    points = np.array(start, float)
    for _ in range(iterations):
        owner = cKDTree(np.vstack([fixed, points])).query(samples)[1]
        points = _centroids(samples, owner - fixed.shape[0], points)
    return points


def equal_area_transport(start: np.ndarray, depth, domain_from_um: float, spacing_um: float,
                         reach_um: float, fixed: np.ndarray, rounds: int = TRANSPORT_ROUNDS,
                         newton_steps: int = TRANSPORT_NEWTON_STEPS) -> np.ndarray:
    """``start`` points (um) moved so that each, and each ``fixed`` point, owns the same
    area of the domain: the density is then uniform at every scale above a few spacings.

    Each round gives every generator a weight w (um^2) and its power cell (the samples
    nearest in |x - p|^2 - w, found as a 3D nearest neighbour with p lifted by
    sqrt(max w + l^2 - w)); Newton steps on the weights, with the Hessian taken as the
    Delaunay graph's Laplacian with the regular lattice's coefficient 1 / (2 sqrt 3) per edge,
    make the cells' areas equal (the semi-discrete optimal transport of the uniform density
    onto the points); the free points then move to their cells' centroids. Plain Lloyd
    reaches that only over many iterations. No random numbers: the start decides.
    """
    samples = domain_samples(depth, domain_from_um, spacing_um, reach_um)
    cell_area = (spacing_um / LLOYD_SAMPLES_PER_SPACING) ** 2  # um^2 per sample
    lifted = np.hstack([samples, np.zeros((samples.shape[0], 1))])
    fixed = np.asarray(fixed, float)
    points = np.array(start, float)
    for _ in range(rounds):
        generators = np.vstack([fixed, points])
        total = generators.shape[0]
        share = samples.shape[0] / total
        triangles = Delaunay(generators).simplices
        edges = np.unique(np.sort(np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]],
                                             triangles[:, [0, 2]]]), axis=1), axis=0)
        c = np.full(edges.shape[0], -0.5 / math.sqrt(3.0))
        coupling = coo_matrix((np.r_[c, c], (np.r_[edges[:, 0], edges[:, 1]],
                                             np.r_[edges[:, 1], edges[:, 0]])), shape=(total, total))
        laplacian = diags(1e-6 - np.asarray(coupling.sum(axis=1)).ravel()) + coupling
        solve = factorized(laplacian.tocsc())
        weights = np.zeros(total)
        for step in range(newton_steps + 1):
            height = np.sqrt(weights.max() + spacing_um ** 2 - weights)
            owner = cKDTree(np.hstack([generators, height[:, None]])).query(lifted)[1]
            if step < newton_steps:
                area = np.bincount(owner, minlength=total)
                weights += solve((share - area) * cell_area)
        points = _centroids(samples, owner - fixed.shape[0], points)
    return points


def domain_samples(depth, domain_from_um: float, spacing_um: float, reach_um: float) -> np.ndarray:
    """A square grid of points (um), l / LLOYD_SAMPLES_PER_SPACING apart, inside the square of
    half-side ``reach_um`` where ``depth(p) >= domain_from_um``: the domain Lloyd cells tile."""
    step = spacing_um / LLOYD_SAMPLES_PER_SPACING
    axis = np.arange(-reach_um, reach_um + step, step) + 0.5 * step
    u, v = np.meshgrid(axis, axis, indexing="ij")
    samples = np.stack([u.ravel(), v.ravel()], axis=1)
    return samples[depth(samples) >= domain_from_um]


def _centroids(samples: np.ndarray, owner: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Each point moved to the mean of the samples it owns (owner < 0: a fixed generator's);
    a point that owns none stays."""
    n = points.shape[0]
    mine = owner >= 0
    count = np.bincount(owner[mine], minlength=n)
    sums = np.stack([np.bincount(owner[mine], weights=samples[mine, k], minlength=n)
                     for k in (0, 1)], axis=1)
    moved = np.array(points, float)
    has = count > 0
    moved[has] = sums[has] / count[has, None]
    return moved


def golden_spiral(n: int, depth, density_per_um2: float, reach_um: float, seed: int) -> np.ndarray:
    """The n points of a Vogel (golden-angle) spiral of ``density_per_um2`` deepest inside
    the region ``depth(points)`` (um) measures.

    Point k lies at radius sqrt((k + s) / (pi n_density)) and angle phi + k x golden angle;
    each point then owns the area 1 / n_density exactly, at every radius. The seed draws the
    turn phi in [0, 2 pi) and the radial shift s in [0, 1), so two platelets of different
    seeds are not the same spiral. ``reach_um``: the largest radius (um) the region reaches.
    """
    rng = np.random.default_rng(seed)
    phi, shift = rng.uniform(0.0, 2.0 * math.pi), rng.uniform(0.0, 1.0)
    k = np.arange(int(math.ceil(math.pi * reach_um ** 2 * density_per_um2)) + 1, dtype=float)
    radius = np.sqrt((k + shift) / (math.pi * density_per_um2))
    angle = phi + k * GOLDEN_ANGLE_RAD
    points = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    inside = depth(points)
    if n > points.shape[0]:
        raise ParameterError("arrangement", "spiral", f"at most {points.shape[0]} face spheres")
    return points[np.sort(np.argsort(-inside, kind="stable")[:n])]
