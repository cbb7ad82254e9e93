"""Fabric of a platelet assembly (numpy only): platelet normals, orientation tensor, contacts.

- ``platelet_normals``: each platelet's centre and unit normal from its sphere centres: the
  spheres are first made contiguous by the minimum image about the platelet's centre, found
  by a few passes of the minimum image about a running centre that starts at its first
  sphere (valid while a platelet spans less than a box edge; about the first sphere alone it
  broke 6-8 of 40 platelets in compressed periodic samples, where a platelet spans more than
  half the box's z edge), then the normal is the direction of least variance (smallest
  eigenvector of the covariance), pointing to +z.
- ``orientation_tensor``: Q = <n n> over platelets (trace 1); its eigenvalues (ascending),
  principal direction, and the order parameter S_z = <P2(n_z)> = <(3 n_z^2 - 1)/2>
  (1: all normals along z, a bedded fabric; 0: isotropic; -1/2: all normals in the xy plane).
- ``classify_contacts``: platelet pairs that have a sphere pair closer than a distance (the
  law's contact distance: a mechanical contact), each classed by the MAJORITY type pair of its
  sphere pairs within that distance, a tie going to the closest pair: FF (face, face), EF
  (edge, face), EE (edge, edge). The closest pair alone would class stacked platelets EE
  whenever a rim pair happened to be nearest. Coordination Z = 2 C / N_platelets.
- ``stack_sizes``: stacks (tactoids) are the connected groups of platelets joined by FF
  contacts whose normals lie within ``STACK_ANGLE_DEG`` of each other; a platelet in no such
  contact is a stack of one. Reported: the mean stack size over platelets (the size of the
  stack a platelet picked at random is in), the largest stack, and the fraction of platelets
  in stacks of two or more.

Lengths um. Boxes are LAMMPS boxes as a 3 x 3 matrix ``h`` whose rows are the edge vectors
a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz).
"""

from __future__ import annotations

import numpy as np

TYPE_PAIR_CLASSES = ("FF", "EF", "EE")
#: the most two face-face platelets' normals may differ by for them to be one stack (deg)
STACK_ANGLE_DEG = 20.0
#: at most this many passes of the minimum image about a platelet's running centre
_CENTRE_PASSES = 8


def box_matrix(dimensions) -> np.ndarray:
    """Edge-vector matrix h (rows a, b, c) from MDAnalysis dimensions: edge lengths
    (A, B, C, um) and angles (alpha, beta, gamma, degrees).

    >>> box_matrix([2.0, 3.0, 4.0, 90.0, 90.0, 90.0]).diagonal().tolist()
    [2.0, 3.0, 4.0]
    """
    a, b, c, alpha, beta, gamma = (float(v) for v in dimensions)
    ca, cb, cg = (np.cos(np.radians(x)) for x in (alpha, beta, gamma))
    sg = np.sin(np.radians(gamma))
    cy = (ca - cb * cg) / sg
    h = np.array([[a, 0.0, 0.0], [b * cg, b * sg, 0.0],
                  [c * cb, c * cy, c * np.sqrt(max(1.0 - cb * cb - cy * cy, 0.0))]])
    h[np.abs(h) < 1e-12 * max(a, b, c)] = 0.0
    return h


def minimum_image(d: np.ndarray, h: np.ndarray, periodic=(True, True, True)) -> np.ndarray:
    """Displacements ``d`` (n, 3) reduced to the nearest periodic image (triclinic allowed)."""
    s = np.asarray(d, float) @ np.linalg.inv(h)
    periodic = np.asarray(periodic, bool)
    s[:, periodic] -= np.round(s[:, periodic])
    return s @ h


def platelet_normals(xyz: np.ndarray, mol: np.ndarray, h: np.ndarray,
                     periodic=(True, True, True)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(molecule ids, centres um, unit normals) of every platelet (module docstring)."""
    xyz = np.asarray(xyz, float)
    mol = np.asarray(mol).astype(np.int64)
    ids, first, inverse, counts = np.unique(mol, return_index=True, return_inverse=True,
                                            return_counts=True)
    # the minimum image about a reference point holds the spheres within half a box edge of
    # it: about the first sphere, a platelet longer than half an edge (a compressed periodic
    # sample) comes back broken; the mean of that image moves the reference toward the
    # platelet's centre, and a few passes put every sphere within half an edge of it
    reference = xyz[first]
    for _ in range(_CENTRE_PASSES):
        rel = minimum_image(xyz - reference[inverse], h, periodic)
        mean = np.zeros((ids.size, 3))
        np.add.at(mean, inverse, rel)
        mean /= counts[:, None]
        reference = reference + mean
        if np.abs(mean).max() < 1e-12 * np.abs(h).max():
            break
    centred = minimum_image(xyz - reference[inverse], h, periodic)
    cov = np.zeros((ids.size, 3, 3))
    np.add.at(cov, inverse, centred[:, :, None] * centred[:, None, :])
    _, vectors = np.linalg.eigh(cov)
    normals = vectors[:, :, 0]
    normals *= np.where(normals[:, 2:3] < 0, -1.0, 1.0)
    return ids, reference, normals


def orientation_tensor(normals: np.ndarray) -> dict:
    """Q = <n n>, its eigenvalues (ascending), principal direction and S_z (module docstring)."""
    n = np.asarray(normals, float)
    q = n.T @ n / n.shape[0]
    values, vectors = np.linalg.eigh(q)
    return {"Q": q.tolist(), "eigenvalues": values.tolist(), "director": vectors[:, 2].tolist(),
            "S_z": float(np.mean(1.5 * n[:, 2] ** 2 - 0.5)),
            "S_director": float(1.5 * values[2] - 0.5)}


def classify_contacts(i: np.ndarray, j: np.ndarray, r: np.ndarray, mol: np.ndarray,
                      types: np.ndarray, n_platelets: int) -> dict:
    """Platelet contacts from sphere pairs (i, j) at distances r (module docstring).

    Pairs within one platelet are ignored. Returns counts by class and their fractions, the
    sphere pairs per type pair, C, Z = 2 C / N and the fraction of platelets with no contact.
    """
    mol = np.asarray(mol).astype(np.int64)
    types = np.asarray(types).astype(np.int64)
    i, j, r = np.asarray(i), np.asarray(j), np.asarray(r, float)
    inter = mol[i] != mol[j]
    i, j, r = i[inter], j[inter], r[inter]
    ti, tj = np.minimum(types[i], types[j]), np.maximum(types[i], types[j])
    cls = np.where(ti == tj, np.where(ti == 1, 0, 2), 1)  # 0 FF, 1 EF, 2 EE
    sphere_pairs = {name: int(np.sum(cls == k)) for k, name in enumerate(TYPE_PAIR_CLASSES)}
    out = {"contacts": dict.fromkeys(TYPE_PAIR_CLASSES, 0),
           "fractions": dict.fromkeys(TYPE_PAIR_CLASSES, 0.0), "sphere_pairs": sphere_pairs,
           "n_contacts": 0, "coordination": 0.0, "free_fraction": 1.0,
           "face_face_pairs": np.zeros((0, 2), np.int64)}
    if i.size == 0:
        return out
    a, b = np.minimum(mol[i], mol[j]), np.maximum(mol[i], mol[j])
    key = a * (int(mol.max()) + 1) + b
    order = np.lexsort((r, key))  # by platelet pair, closest first
    key_sorted = key[order]
    new = np.r_[True, key_sorted[1:] != key_sorted[:-1]]
    group = np.cumsum(new) - 1
    closest = cls[order][new]
    counts = np.zeros((int(new.sum()), 3), int)
    np.add.at(counts, (group, cls[order]), 1)
    chosen = counts.argmax(axis=1)
    tied = (counts == counts.max(axis=1, keepdims=True)).sum(axis=1) > 1
    chosen[tied] = closest[tied]
    n_c = int(chosen.size)
    touched = np.unique(np.concatenate([a[order][new], b[order][new]]))
    for k, name in enumerate(TYPE_PAIR_CLASSES):
        out["contacts"][name] = int(np.sum(chosen == k))
        out["fractions"][name] = out["contacts"][name] / n_c
    pairs = np.stack([a[order][new], b[order][new]], axis=1)
    out.update(n_contacts=n_c, coordination=2.0 * n_c / n_platelets,
               free_fraction=1.0 - touched.size / n_platelets, face_face_pairs=pairs[chosen == 0])
    return out


def stack_sizes(face_face_pairs: np.ndarray, ids: np.ndarray, normals: np.ndarray,
                angle_deg: float = STACK_ANGLE_DEG) -> np.ndarray:
    """The size (platelets) of every stack (module docstring), one entry per stack.

    >>> ids = np.array([1, 2, 3, 4]); n = np.tile([0.0, 0.0, 1.0], (4, 1))
    >>> sorted(stack_sizes(np.array([[1, 2], [2, 3]]), ids, n).tolist())
    [1, 3]
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    pairs = np.asarray(face_face_pairs, np.int64).reshape(-1, 2)
    index = np.searchsorted(ids, pairs)
    a, b = index[:, 0], index[:, 1]
    aligned = np.abs(np.sum(normals[a] * normals[b], axis=1)) >= np.cos(np.radians(angle_deg))
    a, b = a[aligned], b[aligned]
    graph = coo_matrix((np.ones(a.size), (a, b)), shape=(ids.size, ids.size))
    _, labels = connected_components(graph, directed=False)
    return np.bincount(labels)


def stack_statistics(sizes: np.ndarray) -> dict:
    """Mean stack size over platelets, largest stack, fraction of platelets in stacks of 2+."""
    sizes = np.asarray(sizes)
    total = sizes.sum()
    return {"stack_mean_size": float(np.sum(sizes ** 2) / total), "stack_max_size": int(sizes.max()),
            "stacked_fraction": float(sizes[sizes > 1].sum() / total)}


def frame_fabric(positions, dimensions, mol, types, periodic, contact_distance_um: float,
                 cutoff_um: float) -> dict:
    """Contacts by class and the orientation tensor of one configuration (um).

    Non-periodic axes get a box padded beyond the cutoff, so no pair is found across a wall.
    """
    from MDAnalysis.lib.distances import self_capped_distance

    positions = np.asarray(positions, np.float64)
    dims = np.asarray(dimensions, np.float64).copy()
    periodic = np.asarray(periodic, bool)
    if not periodic.all():  # walled boxes are orthogonal
        dims[:3][~periodic] += 2.0 * cutoff_um + 1.0
    # pairs i < j; the periodic KD-tree took 0.5 s for 30 000 spheres where the grid search
    # (capped_distance, nsgrid) took 40 s
    pairs, r = self_capped_distance(positions, max_cutoff=cutoff_um, box=dims, method="pkdtree")
    i, j = pairs[:, 0], pairs[:, 1]
    mol = np.asarray(mol).astype(np.int64)
    keep = mol[i] != mol[j]
    i, j, r = i[keep], j[keep], r[keep]
    n_platelets = int(np.unique(mol).size)
    near = r < contact_distance_um
    contacts = classify_contacts(i[near], j[near], r[near], mol, types, n_platelets)
    interacting = np.unique(np.minimum(mol[i], mol[j]) * (mol.max() + 1) + np.maximum(mol[i], mol[j]))
    ids, _, normals = platelet_normals(positions, mol, box_matrix(dimensions), periodic)
    stacks = stack_statistics(stack_sizes(contacts.pop("face_face_pairs"), ids, normals))
    return {**contacts, **stacks, "interacting_pairs": int(interacting.size),
            "orientation": orientation_tensor(normals)}


def fabric_row(step: int, time_us: float, fab: dict) -> dict:
    """One row of fabric.csv from :func:`frame_fabric`."""
    q = np.asarray(fab["orientation"]["Q"])
    row = {"step": step, "time_us": time_us, "n_contacts": fab["n_contacts"],
           "coordination": fab["coordination"], "free_fraction": fab["free_fraction"],
           "interacting_pairs": fab["interacting_pairs"], "S_z": fab["orientation"]["S_z"],
           "stack_mean_size": fab["stack_mean_size"], "stack_max_size": fab["stack_max_size"],
           "stacked_fraction": fab["stacked_fraction"]}
    for name in TYPE_PAIR_CLASSES:
        row[f"contacts_{name}"] = fab["contacts"][name]
        row[f"fraction_{name}"] = fab["fractions"][name]
    for (a, b), name in zip(((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)),
                            ("Q_xx", "Q_yy", "Q_zz", "Q_xy", "Q_xz", "Q_yz")):
        row[name] = float(q[a, b])
    return row
