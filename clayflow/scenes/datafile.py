"""LAMMPS data files of platelet scenes (atom style ``hybrid sphere molecular``).

Columns ``id type x y z diameter density molecule`` (diameter um, density pg/um^3, chosen so
each sphere carries its platelet's mass share). Files are written to a temporary name and
renamed, so a data file is never half-written. Pair scenes get a box padded around the atoms
(:func:`write_atoms`); assemblies their own box, with positions wrapped into it along periodic
axes and image flags ``ix iy iz`` after the molecule column, so that each platelet unwraps
whole, which ``fix rigid/small`` needs (:func:`write_box_atoms`).
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from clayflow.geometry import EDGE_TYPE, FACE_TYPE, Platelet
from clayflow.store import open_atomic

DATA_ATOM_STYLE = "hybrid sphere molecular"
#: the atom_style string MDAnalysis needs to read these data files correctly
MDANALYSIS_ATOM_STYLE = "id type x y z diameter density resid"
#: empty space (um) between the outermost sphere surface and the box of a data file
BOX_PADDING_UM = 0.1


def sphere_volume_um3(diameter_um: float) -> float:
    """Volume of one sphere (um^3)."""
    return math.pi * diameter_um ** 3 / 6.0


def sphere_density(platelet: Platelet) -> float:
    """Density (pg/um^3) that gives each sphere its share of the platelet mass."""
    return platelet.sphere_mass_pg / sphere_volume_um3(platelet.spec.thickness_um)


def write_single_platelet(platelet: Platelet, path) -> Path:
    """Write one platelet (molecule 1, in the plane x = 0) as a LAMMPS data file."""
    n = platelet.n_spheres
    return write_atoms(path, platelet.positions(0.0), platelet.types, np.ones(n, int),
                       np.full(n, platelet.spec.thickness_um), np.full(n, sphere_density(platelet)),
                       title=f"clayflow platelet {platelet.spec.to_dict()}")


def write_atoms(path, xyz, types, mol, diam, dens, title: str) -> Path:
    """Atoms section of ``hybrid sphere molecular``; box padded by a sphere + BOX_PADDING_UM."""
    pad = float(diam.max()) + BOX_PADDING_UM
    lo = xyz.min(axis=0) - pad
    hi = xyz.max(axis=0) + pad
    body = np.column_stack([np.arange(1, xyz.shape[0] + 1), types, xyz, diam, dens, mol])
    return _write(path, _header(title, xyz.shape[0], lo, hi), body,
                  "%d %d %.15g %.15g %.15g %.12g %.12g %d")


def write_box_atoms(path, xyz, types, mol, diam, dens, lo, hi, periodic, title: str) -> Path:
    """Atoms in the box [lo, hi] (um), wrapped along periodic axes, with image flags.

    Per-type masses are written too (1.0, unused: per-atom masses from the densities win), so
    that a later ``write_data`` does not write zero masses that ``read_data`` then rejects.
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    wrapped, image = wrap(np.asarray(xyz, float), lo, hi - lo, periodic)
    lines = _header(title, wrapped.shape[0], lo, hi, "%.15g")
    lines[-2:-2] = ["Masses", ""] + [f"{t} 1.0" for t in sorted({FACE_TYPE, EDGE_TYPE})] + [""]
    body = np.column_stack([np.arange(1, wrapped.shape[0] + 1), types, wrapped, diam, dens, mol,
                            image])
    return _write(path, lines, body, "%d %d %.15g %.15g %.15g %.12g %.12g %d %d %d %d")


def wrap(xyz: np.ndarray, lo: np.ndarray, lengths: np.ndarray, periodic) -> tuple[np.ndarray, np.ndarray]:
    """Positions wrapped into [lo, lo + L) along periodic axes, and integer image flags."""
    periodic = np.asarray(periodic, bool)
    image = np.floor((xyz - lo) / lengths).astype(np.int64)
    image[:, ~periodic] = 0
    return xyz - image * lengths, image


def _header(title: str, n_atoms: int, lo, hi, fmt: str = "%.12g") -> list[str]:
    lines = [f"# {title}", "", f"{n_atoms} atoms", f"{max(FACE_TYPE, EDGE_TYPE)} atom types", ""]
    for axis, name in enumerate("xyz"):
        lines.append(f"{fmt % lo[axis]} {fmt % hi[axis]} {name}lo {name}hi")
    return lines + ["", f"Atoms # {DATA_ATOM_STYLE}", ""]


def _write(path, header: list[str], body: np.ndarray, fmt: str) -> Path:
    """The header lines, then one row of ``body`` per atom, written atomically."""
    with open_atomic(path) as handle:
        handle.write("\n".join(header) + "\n")
        np.savetxt(handle, body, fmt=fmt)
    return Path(path)



def read_data_state(path: Path) -> dict:
    """Box and sphere positions of a clayflow or ``write_data`` data file: ``box_lo``,
    ``box_hi``, ``tilt`` (xy, xz, yz), unwrapped positions ``xyz`` (image flags applied, um),
    molecule ids ``mol``, sphere ``types`` and ``diameter_um``, in atom-id order. Columns of
    ``hybrid sphere molecular``: id type x y z diameter density molecule ix iy iz."""
    lo, hi, tilt = [0.0] * 3, [0.0] * 3, [0.0] * 3
    with open(path) as handle:
        for line in handle:
            parts = line.split()
            if len(parts) == 4 and parts[2] in ("xlo", "ylo", "zlo"):
                axis = "xyz".index(parts[2][0])
                lo[axis], hi[axis] = float(parts[0]), float(parts[1])
            elif len(parts) == 6 and parts[3:] == ["xy", "xz", "yz"]:
                tilt = [float(v) for v in parts[:3]]
            elif line.startswith("Atoms"):
                break
        rows = [parts[:11] for parts in _section(handle)]
    atoms = np.array(rows, float)
    atoms = atoms[np.argsort(atoms[:, 0])]  # write_data writes atoms in memory order
    lengths = np.array(hi) - np.array(lo)
    h = np.array([[lengths[0], 0.0, 0.0], [tilt[0], lengths[1], 0.0], [tilt[1], tilt[2], lengths[2]]])
    image = atoms[:, 8:11] if atoms.shape[1] >= 11 else np.zeros((atoms.shape[0], 3))
    return {"box_lo": tuple(lo), "box_hi": tuple(hi), "tilt": tuple(tilt),
            "xyz": atoms[:, 2:5] + image @ h, "mol": atoms[:, 7].astype(np.int64),
            "types": atoms[:, 1].astype(np.int64), "diameter_um": atoms[:, 5]}


def read_speeds(path: Path) -> np.ndarray:
    """Sphere speeds (um/us) from the ``Velocities`` section of a ``write_data`` file (columns
    id vx vy vz ...); an empty array when the file has none (a built assembly at rest)."""
    with open(path) as handle:
        for line in handle:
            if line.startswith("Velocities"):
                break
        rows = [parts[1:4] for parts in _section(handle)]
    return np.linalg.norm(np.array(rows, float), axis=1) if rows else np.zeros(0)


def _section(handle):
    """The split lines of a data-file section, its header already read: from the first
    non-blank line to the next blank one."""
    started = False
    for line in handle:
        parts = line.split()
        if parts:
            started = True
            yield parts
        elif started:
            return


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
