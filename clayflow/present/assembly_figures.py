"""Figures of assembly runs (matplotlib's object API; every axis carries its unit)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

from clayflow.analysis.assembly import measured
from clayflow.present.figures import save_figure
from clayflow.units import axis_label

#: the stress each protocol's compression curve is drawn against: (column, axis label)
CURVE_STRESS = {kind: (column, axis_label(column))
                for kind, column in (("assembly-compress-iso", "pressure_kPa"),
                                     ("assembly-compress-1d", "lid_stress_kPa"))}


def assembly_figure(kind: str, curves: dict, frames: list[dict], path) -> Path:
    """Four panels: the protocol's curve (void ratio against stress, shear stress against
    strain, or the bed over time), stresses and solids fraction over time, contacts by class
    and the fabric (S_z, coordination) per snapshot."""
    fig = Figure(figsize=(10, 7.5))
    axes = fig.subplots(2, 2)
    keep = measured(curves)  # not the setup rows: rigid/small's set-up estimate of the virial
    t = curves["time_us"][keep]
    ax = axes[0, 0]
    if kind in CURVE_STRESS:
        column, label = CURVE_STRESS[kind]
        s, e = curves[column][keep], curves["void_ratio"][keep]
        pos = s > 0
        ax.semilogx(s[pos], e[pos], "-", lw=1.2, label=label.split(" (")[0])
        if kind == "assembly-compress-1d":
            pz = curves["pzz_kPa"][keep]
            ax.semilogx(pz[pz > 0], e[pz > 0], "--", lw=1, label="Virial P_zz")
        ax.xaxis.set_minor_formatter(NullFormatter())  # no overlapping minor labels
        ax.set_xlabel(label)
        ax.set_ylabel(axis_label("void_ratio"))
        ax.legend(fontsize=8)
    elif kind == "assembly-shear":
        ax.plot(curves["shear_strain"][keep], curves["shear_stress_kPa"][keep], lw=1.2)
        ax.set_xlabel(axis_label("shear_strain"))
        ax.set_ylabel(axis_label("shear_stress_kPa"))
    else:
        ax.plot(t, curves["void_ratio"][keep], lw=1.2)
        ax.set_xlabel(axis_label("time_us"))
        ax.set_ylabel(axis_label("void_ratio"))
    ax = axes[0, 1]
    for column, label in (("pressure_kPa", "p"), ("pzz_kPa", "P_zz"),
                          ("lid_stress_kPa", "lid"), ("floor_stress_kPa", "floor")):
        if column in curves:
            ax.plot(t, curves[column][keep], lw=1, label=label)
    ax.set_xlabel(axis_label("time_us"))
    ax.set_ylabel(axis_label("stress_kPa"))
    twin = ax.twinx()
    twin.plot(t, curves["solids_fraction"][keep], "k:", lw=1)
    twin.set_ylabel(axis_label("solids_fraction") + ", dotted")
    ax.legend(fontsize=8, loc="upper left")
    steps = np.array([f["step"] for f in frames], float)
    ax = axes[1, 0]
    for name in ("FF", "EF", "EE"):
        ax.plot(steps, [f[f"contacts_{name}"] for f in frames], "o-", ms=3, label=name)
    ax.set_xlabel(axis_label("step"))
    ax.set_ylabel(axis_label("n_contacts"))
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    ax.plot(steps, [f["S_z"] for f in frames], "o-", ms=3, label="S_z = <P2(n_z)>")
    ax.set_xlabel(axis_label("step"))
    ax.set_ylabel(axis_label("S_z"))
    twin = ax.twinx()
    twin.plot(steps, [f["coordination"] for f in frames], "s--", ms=3, color="C3")
    twin.set_ylabel(axis_label("coordination") + ", dashed")
    fig.suptitle(kind)
    return save_figure(fig, Path(path))


def oedometer_figure(stages: list[dict], indices: dict, path) -> Path:
    """A laboratory report's two panels: void ratio against log10 of the lid stress per stage
    (loading, unloading, reloading; open markers: not in equilibrium) with the fitted Cc and
    Cs lines, and K0 per stage from the side walls and from the virial."""
    fig = Figure(figsize=(10, 4.2))
    ax, bx = fig.subplots(1, 2)
    s = np.array([x["sigma_v_kPa"] for x in stages])
    e = np.array([x["void_ratio"] for x in stages])
    ax.plot(s, e, "-", color="0.6", lw=0.8)
    for branch, marker in (("loading", "o"), ("unloading", "v"), ("reloading", "^")):
        for ok in (True, False):
            pick = [k for k, x in enumerate(stages) if x["branch"] == branch and x["equilibrium"] == ok]
            if pick:
                ax.plot(s[pick], e[pick], marker, ms=6, mfc=None if ok else "none",
                        color={"loading": "C0", "unloading": "C1", "reloading": "C2"}[branch],
                        label=branch + ("" if ok else " (not in equilibrium)"))
    for name, style in (("Cc", "C0--"), ("Cs", "C1--")):
        fit = indices.get(name)
        if fit:
            xs = s[[k for k, x in enumerate(stages) if x["stage"] in fit["stages"]]]
            grid = np.geomspace(xs.min(), xs.max(), 20)
            ax.plot(grid, fit["intercept"] - fit["index"] * np.log10(grid), style, lw=1,
                    label=f"{name} = {fit['index']:.3g}")
    if np.any(s > 0):  # a stage that never loaded the bed (sigma_v 0) has no log axis
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(axis_label("sigma_v_kPa"))
    ax.set_ylabel(axis_label("void_ratio"))
    ax.legend(fontsize=7)
    k = [x["stage"] for x in stages]
    for column, marker, label in (("K0_walls", "s", "side walls / lid"),
                                  ("K0_virial", "o", "virial (P_xx + P_yy) / 2P_zz")):
        values = [x[column] for x in stages]
        if any(v is not None for v in values):
            bx.plot(k, [np.nan if v is None else v for v in values], marker + "-", label=label)
    bx.axhline(1.0, color="0.7", lw=0.8)
    bx.set_xlabel("stage")
    bx.set_ylabel("K0 = sigma_h / sigma_v")
    if bx.get_legend_handles_labels()[0]:  # no K0 of either source: nothing to name
        bx.legend(fontsize=7)
    return save_figure(fig, path)


def rate_check_figure(full: list[dict], half: list[dict], near: list[dict], path) -> Path:
    """The rate check: void ratio against log10 lid stress per stage as planned, each stage
    rerun alone at half the rate and at a rate near the planned one (open markers: not in
    equilibrium), and K0 per stage for all three."""
    fig = Figure(figsize=(10, 4.2))
    ax, bx = fig.subplots(1, 2)
    loaded = False
    for stages, color, label in ((full, "C0", "planned"), (near, "C2", "alone, 0.98x the rate"),
                                 (half, "C3", "alone, half the rate")):
        s = np.array([x["sigma_v_kPa"] for x in stages])
        loaded = loaded or bool(np.any(s > 0))
        e = np.array([x["void_ratio"] for x in stages])
        ax.plot(s, e, "-", color=color, lw=0.8, alpha=0.6)
        for ok in (True, False):
            pick = [k for k, x in enumerate(stages) if x["equilibrium"] == ok]
            if pick:
                ax.plot(s[pick], e[pick], "o", color=color, mfc=None if ok else "none", ms=5,
                        label=label + ("" if ok else " (not in equilibrium)"))
        k = [x["stage"] for x in stages]
        for column, marker in (("K0_walls", "s"), ("K0_virial", "o")):
            values = [np.nan if x[column] is None else x[column] for x in stages]
            if not np.all(np.isnan(values)):
                bx.plot(k, values, marker + "-", color=color, mfc="none" if column == "K0_virial"
                        else None, label=f"{label}, {column.split('_')[1]}")
    if loaded:  # stages that never loaded the bed (sigma_v 0) have no log axis
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(axis_label("sigma_v_kPa"))
    ax.set_ylabel(axis_label("void_ratio"))
    ax.legend(fontsize=7)
    bx.set_xlabel("stage")
    bx.set_ylabel("K0 = sigma_h / sigma_v")
    if bx.get_legend_handles_labels()[0]:  # no K0 from either source: nothing to name
        bx.legend(fontsize=7)
    return save_figure(fig, path)
