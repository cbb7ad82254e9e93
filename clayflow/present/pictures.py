"""Pictures of platelets, two-platelet scenes and assemblies (matplotlib's object API).

Spheres are drawn at their true size (discs of the sphere diameter in data units), face
spheres and edge (rim) spheres in their own colours, so the overlap of neighbouring spheres,
the jitter and the rim are what a reader sees. Every function takes plain arrays (um) and
writes PNG and, beside it, SVG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure

from clayflow.present.figures import DPI, save_figure
from clayflow.store import atomic_path

#: sphere types as in the data files: 1 face, 2 edge
FACE, EDGE = 1, 2
COLOURS = {(0, FACE): "#4c72b0", (0, EDGE): "#c44e52", (1, FACE): "#8fb0de", (1, EDGE): "#f0a1a3"}


def save_picture(fig: Figure, path) -> list[Path]:
    """Write ``fig`` as PNG at ``path`` and as SVG beside it; both paths."""
    png = save_figure(fig, Path(path).with_suffix(".png"))
    svg = png.with_suffix(".svg")
    with atomic_path(svg) as tmp:
        fig.savefig(tmp, dpi=DPI, format="svg")
    return [png, svg]


def _discs(ax, xy: np.ndarray, diameter_um: float, colours, alpha: float = 0.85) -> None:
    """True-size discs (diameter in data units) at ``xy``."""
    d = np.full(len(xy), diameter_um)
    discs = EllipseCollection(d, d, np.zeros(len(xy)), units="xy", offsets=xy,
                              offset_transform=ax.transData, facecolors=colours,
                              edgecolors="white", linewidths=0.15, alpha=alpha)
    discs.set_rasterized(True)  # thousands of discs: pixels in the SVG, axes and text as vectors
    ax.add_collection(discs)
    pad = diameter_um
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")


def _colour_of(types) -> list[str]:
    return [COLOURS[(0, EDGE if t == EDGE else FACE)] for t in types]


def platelet_picture(panels: dict[str, tuple], path, zoom_um: float | None = None) -> list[Path]:
    """One panel per platelet (paper Figs. 1a and 3): ``panels`` maps a title to
    (uv um (N, 2), types, sphere diameter um). ``zoom_um``: also a close-up of a square of
    that width at the rim, where lattice, jitter and edge spheres are told apart."""
    rows = 2 if zoom_um else 1
    fig = Figure(figsize=(4.0 * len(panels), 4.0 * rows))
    axes = fig.subplots(rows, len(panels), squeeze=False)
    for k, (title, (uv, types, diameter)) in enumerate(panels.items()):
        uv, types = np.asarray(uv), np.asarray(types)
        for row in range(rows):
            ax = axes[row][k]
            _discs(ax, uv, diameter, _colour_of(types))
            if row == 1:
                x0 = uv[:, 0].max() - zoom_um
                y0 = -0.5 * zoom_um
                ax.set_xlim(x0, x0 + zoom_um)
                ax.set_ylim(y0, y0 + zoom_um)
                ax.set_title(f"rim close-up ({zoom_um:g} um)", fontsize=9)
            else:
                n_edge = int((types == EDGE).sum())
                ax.set_title(f"{title}\n{len(uv)} spheres ({n_edge} edge, red)", fontsize=9)
            ax.set_xlabel("u (um)")
            ax.set_ylabel("v (um)")
    return save_picture(fig, path)


def scene_picture(xyz, types, mol, diameter_um: float, path, title: str = "") -> list[Path]:
    """A two-platelet scene as LAMMPS gets it (paper Fig. 4a; a cropped fixed platelet shows
    only what it keeps), seen along the scene's thinnest axis and edge-on; the fixed platelet
    (molecule 1) dark, the driven one light; edge spheres red."""
    xyz, types, mol = np.asarray(xyz), np.asarray(types), np.asarray(mol)
    order = np.argsort(mol != 1, kind="stable")  # the fixed platelet first, under the other
    xyz, types, body = xyz[order], types[order], (mol[order] != 1).astype(int)
    colours = [COLOURS[(b, EDGE if t == EDGE else FACE)] for b, t in zip(body, types)]
    wide, middle, thin = np.argsort(np.ptp(xyz, axis=0))[::-1]
    fig = Figure(figsize=(10.0, 4.6))
    views = ((wide, middle), (wide, thin))
    for ax, (i, j), name in zip(fig.subplots(1, 2), views, ("the widest view", "edge-on")):
        _discs(ax, xyz[:, [i, j]], diameter_um, colours, alpha=0.7)
        ax.set_xlabel(f"{'xyz'[i]} (um)")
        ax.set_ylabel(f"{'xyz'[j]} (um)")
        ax.set_title(name, fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_picture(fig, path)


def assembly_picture(xyz, mol, normals, path, title: str = "") -> list[Path]:
    """An assembly in 3-D (unwrapped positions, um; ``normals`` one per platelet in the order
    of the sorted molecule ids), each platelet's spheres coloured by |n_z| of its normal:
    1 lies flat, 0 stands on edge."""
    xyz, mol = np.asarray(xyz), np.asarray(mol)
    ids = np.unique(mol)
    lean = np.abs(np.asarray(normals)[:, 2])
    colour = colormaps["viridis"](lean[np.searchsorted(ids, mol)])
    fig = Figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(xyz[:, 0], xyz[:, 1], xyz[:, 2], c=colour, s=2, depthshade=True, linewidths=0,
               rasterized=True)
    for name in "xyz":
        getattr(ax, f"set_{name}label")(f"{name} (um)")
    ax.set_box_aspect(tuple(float(v) for v in np.ptp(xyz, axis=0)))
    fig.colorbar(ScalarMappable(cmap=colormaps["viridis"]), ax=ax, shrink=0.6,
                 label="|n_z| of the platelet normal (1 flat, 0 on edge)")
    ax.set_title(title or f"{ids.size} platelets", fontsize=10)
    return save_picture(fig, path)
