"""Figures of assembly runs (matplotlib, Agg backend; every axis carries its unit)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.ticker import NullFormatter

from .plots import _save, plt

#: the stress each protocol's compression curve is drawn against
CURVE_STRESS = {"assembly-compress-iso": ("pressure_kPa", "Mean stress p (kPa)"),
                "assembly-compress-1d": ("lid_stress_kPa", "Lid stress (kPa)")}


def assembly_figure(kind: str, curves: dict, frames: list[dict], path) -> Path:
    """Four panels: the protocol's curve (void ratio against stress, shear stress against
    strain, or the bed over time), stresses and solids fraction over time, contacts by class
    and the fabric (S_z, coordination) per snapshot."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    keep = curves["step"] > 0  # step 0: rigid/small's setup estimate of the virial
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
        ax.set_ylabel("Void ratio e")
        ax.legend(fontsize=8)
    elif kind == "assembly-shear":
        ax.plot(curves["shear_strain"][keep], curves["shear_stress_kPa"][keep], lw=1.2)
        ax.set_xlabel("Shear strain gamma = xz / lz")
        ax.set_ylabel("Shear stress tau = -P_xz (kPa)")
    else:
        ax.plot(t, curves["void_ratio"][keep], lw=1.2)
        ax.set_xlabel("Time (us)")
        ax.set_ylabel("Void ratio e")
    ax = axes[0, 1]
    for column, label in (("pressure_kPa", "p"), ("pzz_kPa", "P_zz"),
                          ("lid_stress_kPa", "lid"), ("floor_stress_kPa", "floor")):
        if column in curves:
            ax.plot(t, curves[column][keep], lw=1, label=label)
    ax.set_xlabel("Time (us)")
    ax.set_ylabel("Stress (kPa)")
    twin = ax.twinx()
    twin.plot(t, curves["solids_fraction"][keep], "k:", lw=1)
    twin.set_ylabel("Solids fraction (dotted)")
    ax.legend(fontsize=8, loc="upper left")
    steps = np.array([f["step"] for f in frames], float)
    ax = axes[1, 0]
    for name in ("FF", "EF", "EE"):
        ax.plot(steps, [f[f"contacts_{name}"] for f in frames], "o-", ms=3, label=name)
    ax.set_xlabel("Step")
    ax.set_ylabel("Platelet contacts")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    ax.plot(steps, [f["S_z"] for f in frames], "o-", ms=3, label="S_z = <P2(n_z)>")
    ax.set_xlabel("Step")
    ax.set_ylabel("Orientation order S_z")
    twin = ax.twinx()
    twin.plot(steps, [f["coordination"] for f in frames], "s--", ms=3, color="C3")
    twin.set_ylabel("Coordination Z (dashed)")
    fig.suptitle(kind)
    return _save(fig, Path(path))
