"""Figures (matplotlib's object API; every axis carries its unit).

Each function builds its own :class:`matplotlib.figure.Figure` and writes it with
:func:`save_figure`; nothing touches pyplot, the backend or any other global state.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from clayflow.store import atomic_path
from clayflow.units import axis_label

#: resolution of every PNG written
DPI = 130


def save_figure(fig: Figure, path) -> Path:
    """Lay out ``fig``, write it as PNG to ``path`` (parent folders created) and return the
    Path. The figure is not held anywhere else, so it is freed with its last reference."""
    path = Path(path)
    fig.tight_layout()
    with atomic_path(path) as tmp:  # a killed run leaves the old figure or none, never half
        fig.savefig(tmp, dpi=DPI, format="png")
    return path


def _colours(name: str, n: int):
    """``n`` colours sampled evenly from the colormap ``name`` (at least two samples)."""
    return colormaps[name].resampled(max(n, 2))


def approach_figure(panels: dict[str, dict[str, list[dict]]], path, zoom: bool = True) -> Path:
    """Paper Fig. 5 style: one panel per arrangement, one curve per rotation.

    ``panels`` maps a panel title to {rotation tag: curve rows}. With ``zoom`` the force axis
    is clipped to show the attraction and the barrier (the contact repulsion rises far above).
    """
    path = Path(path)
    fig = Figure(figsize=(5.2 * len(panels), 4.2))
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)
    lows, highs = [], []
    for ax, (title, curves) in zip(axes[0], panels.items()):
        cmap = _colours("viridis", len(curves))
        for i, rows in enumerate(curves.values()):
            h = np.array([r["separation_um"] for r in rows])
            f = np.array([r["normal_force_nN"] for r in rows])
            ax.plot(h, f, color=cmap(i), lw=1.0, label=f"{rows[0]['rotation_deg']:g}")
            lows.append(f.min())
            highs.append(np.max(f[h > h.min() + 0.25 * (h.max() - h.min())], initial=0.0))
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_title(title)
        ax.set_xlabel(axis_label("separation_um"))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(axis_label("normal_force_nN") + ", + repulsive")
    if zoom and lows:
        low = min(lows)
        ax.set_ylim(1.3 * low if low < 0 else -1.0, max(3.0 * max(highs), -1.5 * low, 1.0))
    axes[0][-1].legend(title="rotation (deg)", fontsize=7, ncol=2, loc="upper right")
    return save_figure(fig, path)


def law_figure(law, r_min_um: float, path, pair_write=None) -> Path:
    """Sphere law F(r): full range, and zoomed beyond the contact repulsion.

    ``pair_write``: optional (r, F) samples from LAMMPS's ``pair_write``, drawn on top.
    """
    path = Path(path)
    r = np.linspace(r_min_um, law.cutoff_um * 1.05, 3000)
    f = law.force(r)
    fig = Figure(figsize=(9.5, 3.8))
    axes = fig.subplots(1, 2)
    for ax in axes:
        ax.plot(r, f, lw=1.2, label=f"{law.name} (analytic)")
        if pair_write is not None:
            ax.plot(pair_write[0], pair_write[1], ".", ms=2, label="LAMMPS pair_write")
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_xlabel(axis_label("r_um"))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(axis_label("force_nN") + ", + repulsive")
    axes[0].set_title("full table range")
    beyond = np.flatnonzero(f <= 0.0)
    if beyond.size:
        far = f[beyond[0]:]
        span = max(abs(far.min()), far.max(), 1e-12)
        axes[1].set_xlim(r[beyond[0]] - 0.1 * (r[-1] - r[beyond[0]]), r[-1])
        axes[1].set_ylim(-1.3 * span, 1.3 * span)
    axes[1].set_title("zoom: beyond contact")
    axes[1].legend(fontsize=8)
    return save_figure(fig, path)


def shear_curves_figure(curves: dict, path, title: str = "") -> Path:
    """Paper Fig. 8b style: tangential force vs shear displacement, one curve per load."""
    path = Path(path)
    fig = Figure(figsize=(5.4, 4.0))
    ax = fig.subplots()
    cmap = _colours("plasma", len(curves))
    for i, (load, data) in enumerate(sorted(curves.items())):
        ax.plot(data["shear_displacement_um"], data["tangential_force_nN"], color=cmap(i), lw=1.0,
                label=f"{load:g}")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel(axis_label("shear_displacement_um"))
    ax.set_ylabel(axis_label("tangential_force_nN"))
    ax.set_title(title)
    ax.legend(title="normal load (nN)", fontsize=7)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def envelope_figure(analyses: dict, path) -> Path:
    """Paper Fig. 6b / 8c style: strength vs normal load with the fitted line and mu_p."""
    path = Path(path)
    fig = Figure(figsize=(5.4, 4.0))
    ax = fig.subplots()
    for name, a in analyses.items():
        loads = np.array(sorted(a.per_load))
        strength = np.array([a.per_load[x]["strength_nN"] for x in loads])
        points = ax.plot(loads, strength, "o", ms=4)[0]
        if a.envelope:
            e = a.envelope
            ax.plot(loads, e["intercept_nN"] + e["mu_p"] * loads, "-", color=points.get_color(),
                    lw=1.0, label=f"{name}: mu_p = {e['mu_p']:.3f} +- {e['mu_p_std_error']:.3f}")
    ax.set_xlabel(axis_label("load_nN") + ", + compressive")
    ax.set_ylabel(axis_label("strength_nN"))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def tradeoff_figure(points: list[dict], front: list[int], path, chosen: int | None = None,
                    tolerance: float | None = None, title: str = "") -> Path:
    """Error against cost on log axes, one marker per setting, the Pareto front joined.

    ``points``: rows with ``lammps_s`` (or ``wall_s``), ``curve_error`` and ``label``.
    """
    path = Path(path)
    fig = Figure(figsize=(7.2, 4.8))
    ax = fig.subplots()
    cost = np.array([p["wall_s"] for p in points], float)
    error = np.array([max(p["curve_error"], 1e-6) for p in points], float)
    ok = np.isfinite(cost) & np.isfinite(error)
    ax.scatter(cost[ok], error[ok], s=18, color="0.45", zorder=2)
    for i in np.flatnonzero(ok):
        ax.annotate(points[i]["label"], (cost[i], error[i]), fontsize=5.5, xytext=(3, 2),
                    textcoords="offset points", color="0.3")
    if front:
        ax.plot(cost[front], error[front], "-o", color="C3", ms=4, lw=1.2, label="Pareto front",
                zorder=3)
    if chosen is not None:
        ax.plot(cost[chosen], error[chosen], "*", color="C2", ms=14, zorder=4,
                label=f"cheapest within {tolerance:g}" if tolerance else "chosen")
    if tolerance:
        ax.axhline(tolerance, color="C2", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(axis_label("wall_s"))
    ax.set_ylabel(axis_label("curve_error"))
    ax.set_title(textwrap.fill(title, 90), fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def timestep_map_figure(runs: list, measured: dict, path) -> Path:
    """Stable / unsettled / blown-up runs over timestep fraction x contact stiffness."""
    path = Path(path)
    fig = Figure(figsize=(6.0, 3.8))
    ax = fig.subplots()
    styles = {"stable": ("o", "C2"), "unsettled": ("s", "C1"), "blew up": ("x", "C3")}
    seen = set()
    for run in runs:
        marker, color = styles[run.outcome]
        ax.plot(run.fraction, run.stiffness_nN_per_um, marker, color=color, ms=7,
                label=run.outcome if run.outcome not in seen else None)
        seen.add(run.outcome)
    for k, m in measured.items():
        if math.isfinite(m["largest_stable"]) and math.isfinite(m["smallest_failing"]):
            ax.plot([m["largest_stable"], m["smallest_failing"]], [k, k], "-", color="k", lw=2)
    ax.axvline(1.0, color="0.4", ls="--", lw=0.8, label="predicted critical")
    ax.set_yscale("log")
    ax.set_xlabel(axis_label("fraction"))
    ax.set_ylabel(axis_label("stiffness_nN_per_um"))
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def drive_map_figure(rows: list[dict], path, x: str, xlabel: str, y: str, ylabel: str,
                     series: str | None = None) -> Path:
    """A knob against an error (log-log), e.g. curve error over drive velocity factor; one
    line per value of the ``series`` key if given."""
    path = Path(path)
    fig = Figure(figsize=(5.4, 3.8))
    ax = fig.subplots()
    groups = {}
    for r in rows:
        groups.setdefault(r[series] if series else None, []).append(r)
    for name, members in groups.items():
        xs = np.array([r[x] for r in members], float)
        ys = np.array([max(r[y], 1e-7) for r in members], float)
        ax.plot(xs, ys, "o-", label=name)
        for r, xv, yv in zip(members, xs, ys):
            if r.get("flags"):
                ax.annotate(str(r["flags"]).replace(";", "\n").replace(",", "\n"), (xv, yv),
                            fontsize=5, xytext=(3, 3), textcoords="offset points", color="C3")
    if series:
        ax.legend(fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    return save_figure(fig, path)


def repeatability_figure(rows: list[dict], path) -> Path:
    """Spread of the peak attraction across rotations per arrangement, over law width."""
    path = Path(path)
    fig = Figure(figsize=(5.6, 3.9))
    ax = fig.subplots()
    groups = {}
    for r in rows:
        key = (r["arrangement"] if r["arrangement"] != "jitter" or r["jitter"] > 0 else "lattice",
               r["jitter"], r["spacing_um"])
        groups.setdefault(key, []).append(r)
    for (arrangement, jitter, spacing), members in groups.items():
        members.sort(key=lambda r: r["law_width"])
        label = arrangement if arrangement != "jitter" else f"jitter {jitter:g}"
        ax.plot([r["law_width"] for r in members],
                [max(r["spread_attraction"], 1e-4) for r in members], "o-",
                label=f"{label}, l = {spacing:g} um")
    ax.set_yscale("log")
    ax.set_xlabel(axis_label("law_width"))
    ax.set_ylabel(axis_label("spread_attraction"))
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    return save_figure(fig, path)


def coarse_curves_figure(panels: dict, path) -> Path:
    """Fine against coarse platelets, one panel per interaction: the target (the fine
    platelets' mean over the fitted cases) and the means over the held-out cases of the fine
    and of the coarse platelets. ``panels``: {interaction: {label: (h um, force nN)}}; the
    force axis is clipped to the attraction and barrier (the contact rises far above)."""
    path = Path(path)
    fig = Figure(figsize=(4.6 * len(panels), 3.9))
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    styles = {0: dict(color="k", lw=2.2, alpha=0.35), 1: dict(color="C0", lw=1.2),
              2: dict(color="C3", lw=1.2, ls="--")}
    for ax, (title, curves) in zip(axes, panels.items()):
        low = 0.0
        for k, (label, (h, f)) in enumerate(curves.items()):
            ax.plot(h, f, label=label, **styles.get(k, {}))
            low = min(low, float(np.min(f)))
        ax.set_ylim(1.4 * low if low < 0 else -1.0, -1.5 * low if low < 0 else 1.0)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_title(title)
        ax.set_xlabel(axis_label("separation_um"))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel(axis_label("normal_force_nN") + ", + repulsive")
    return save_figure(fig, path)
