"""What sets mu_p / mu_s, and how much mu_s varies between platelet realisations.

1. mu_s for mu_p = 0.2 on 5 realisations (seeds + k x 1000) of the default shear scene, with
   the default sphere law and with the library's ``fig5b-face-face`` law (nearly the same
   platelet normal curve, another sphere law), the Coulomb law k_t = 20 nN/um on the plugin:
   mean +- standard deviation, and the mean run on 2 held-out realisations.
2. The map: mu_p / mu_s at mu_s = 0.27 over sphere laws (default, fig5b-face-face,
   dlvo-face-face, which holds almost no tension: its loads are the non-negative ones), k_t
   (5, 20, 80 nN/um) and arrangement (jitter 0.4, Poisson disks), with
   the paper's 0.20 / 0.18 = 1.11 beside it, as a table and a figure.
3. The tension convention with an offset (mu_s = 0.27, F_s0 = 4e-4 nN, the order of the
   strength calibration's): ``offset`` (F_s0 + mu_s max(F_N, 0)) against ``lowers``
   (max(F_s0 + mu_s F_N, 0)), default law.

    python benchmarks/friction_realisations.py --out /tmp/friction-realisations

Finished runs in ``--out`` with the same inputs are kept (rerun after a change: another --out).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from clayflow.campaigns.calibrate.realisations import calibrate_friction_realisations
from clayflow.errors import CalibrationError
from clayflow.laws import BarrierWellLaw, TangentialLaw
from clayflow.laws.library import resolve_law
from clayflow.laws.tangential import PAPER_MU_S
from clayflow.protocols.pair.shear import DEFAULT_LOADS_NN, ShearProtocol
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "friction_realisations.md"
FIGURE = RESULTS.with_suffix(".png")
TARGET_MU_P = 0.2
MAP_MU_S = 0.27
MAP_KT = (5.0, 20.0, 80.0)
LAWS = {"default (barrier-well)": lambda: BarrierWellLaw(),
        "fig5b-face-face": lambda: resolve_law("fig5b-face-face"),
        "dlvo-face-face": lambda: resolve_law("dlvo-face-face")}
ARRANGEMENTS = {"jitter 0.4": ("jitter", 0.4), "Poisson disks": ("poisson-disk", 0.4)}


TENSION_OFFSET_NN = 4e-4


def scene(law, k_t: float, mu_s: float, arrangement=("jitter", 0.4), offset_nN: float = 0.0,
          tension: str = "offset") -> ShearProtocol:
    compressive = tuple(x for x in DEFAULT_LOADS_NN if x >= 0)
    base = ShearProtocol(law=law, tangential=TangentialLaw("coulomb", k_t, mu_s, offset_nN,
                                                           tension),
                         tangential_backend="plugin", loads_nN=compressive)
    if base.attraction_estimate_nN() > -min(DEFAULT_LOADS_NN) / 0.9:  # else DLVO: no tension
        base = replace(base, loads_nN=DEFAULT_LOADS_NN)
    kind, jitter = arrangement
    return replace(base, big=replace(base.big, arrangement=kind, jitter=jitter),
                   small=replace(base.small, arrangement=kind, jitter=jitter))


def realisation_lines(out: Path) -> list[str]:
    lines = ["## mu_s over platelet realisations (mu_p = 0.2, k_t = 20 nN/um, plugin, jitter 0.4)",
             "", "| sphere law | mu_s per realisation | mu_s mean +- sd (SE) | mu_p / mean mu_s | "
             "held-out mu_p | wall (s) |", "|---|---|---|---|---|---|"]
    for name in ("default (barrier-well)", "fig5b-face-face"):
        started = time.perf_counter()
        try:
            r = calibrate_friction_realisations(scene(LAWS[name](), 20.0, PAPER_MU_S), TARGET_MU_P,
                                                out / "realisations" / name.split()[0],
                                                realisations=5, held_out=2, jobs=2)
        except CalibrationError as exc:
            lines.append(f"| {name} | {exc} | | | | |")
            continue
        per = ", ".join(f"{row['mu_s']:.4f}" for row in r.calibrated)
        held = ", ".join(f"{row['mu_p']:.4f} +- {row['mu_p_std_error']:.4f}" for row in r.held_out)
        lines.append(f"| {name} | {per} | {r.mu_s_mean:.4f} +- {r.mu_s_std:.4f} "
                     f"({r.mu_s_std_error:.4f}) | {TARGET_MU_P / r.mu_s_mean:.3f} | {held} | "
                     f"{time.perf_counter() - started:.0f} |")
        print(lines[-1], flush=True)
    return lines


def map_rows(out: Path) -> list[dict]:
    rows = []
    for law_name, make in LAWS.items():
        for arrangement_name, arrangement in ARRANGEMENTS.items():
            for k_t in MAP_KT:
                protocol = scene(make(), k_t, MAP_MU_S, arrangement)
                folder = out / "map" / f"{law_name.split()[0]}-{arrangement[0]}-kt{k_t:g}"
                a = run_protocol(protocol, folder, progress=lambda line: None,
                                 figures=False).analysis
                e = a.envelope
                rows.append({"law": law_name, "arrangement": arrangement_name, "k_t": k_t,
                             "mu_p": e["mu_p"], "se": e["mu_p_std_error"],
                             "ratio": e["mu_p"] / MAP_MU_S, "strength": e["intercept_nN"]})
                print(rows[-1], flush=True)
    return rows


def tension_lines(out: Path) -> list[str]:
    lines = ["", f"## Tension convention (default law, mu_s = {MAP_MU_S:g}, F_s0 = "
                 f"{TENSION_OFFSET_NN:g} nN, k_t = 20 nN/um, plugin)", "",
             "| tension | limit | mu_p | +- | strength at zero load (nN) |", "|---|---|---|---|---|"]
    limits = {"offset": "F_s0 + mu_s max(F_N, 0)", "lowers": "max(F_s0 + mu_s F_N, 0)"}
    for tension, limit in limits.items():
        protocol = scene(BarrierWellLaw(), 20.0, MAP_MU_S, offset_nN=TENSION_OFFSET_NN,
                         tension=tension)
        e = run_protocol(protocol, out / "tension" / tension, progress=lambda line: None,
                         figures=False).analysis.envelope
        lines.append(f"| {tension} | {limit} | {e['mu_p']:.4f} | {e['mu_p_std_error']:.4f} | "
                     f"{e['intercept_nN']:.4g} |")
        print(lines[-1], flush=True)
    return lines


def map_figure(rows: list[dict], path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.add_subplot()
    for law in LAWS:
        for arrangement, style in zip(ARRANGEMENTS, ("-o", "--s")):
            pts = [r for r in rows if r["law"] == law and r["arrangement"] == arrangement]
            ax.errorbar([r["k_t"] for r in pts], [r["ratio"] for r in pts],
                        yerr=[r["se"] / MAP_MU_S for r in pts], fmt=style, capsize=2,
                        label=f"{law}, {arrangement}")
    ax.axhline(TARGET_MU_P / PAPER_MU_S, color="k", lw=0.8, ls=":")
    ax.text(MAP_KT[0], TARGET_MU_P / PAPER_MU_S * 1.01, "paper: 0.20 / 0.18", fontsize=8)
    ax.set_xscale("log")
    ax.set_xticks(MAP_KT, [f"{k:g}" for k in MAP_KT])
    ax.minorticks_off()
    ax.set_xlabel("sphere tangential stiffness k_t (nN/um)")
    ax.set_ylabel(f"mu_p / mu_s at mu_s = {MAP_MU_S:g}")
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/friction-realisations"),
                        help="folder for the run folders")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    args = parser.parse_args()
    lines = ["# What sets mu_p / mu_s; mu_s over platelet realisations", "",
             *machine_lines("python benchmarks/friction_realisations.py"), ""]
    lines += realisation_lines(args.out)
    rows = map_rows(args.out)
    figure = args.results.with_suffix(".png")
    map_figure(rows, figure)
    lines += ["", f"## mu_p / mu_s at mu_s = {MAP_MU_S:g} (plugin, default scene and loads)", "",
              f"![map]({figure.name})", "",
              "| sphere law | arrangement | k_t (nN/um) | mu_p | +- | mu_p / mu_s | "
              "strength at zero load (nN) |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['law']} | {r['arrangement']} | {r['k_t']:g} | {r['mu_p']:.4f} | "
              f"{r['se']:.4f} | {r['ratio']:.3f} | {r['strength']:.4g} |" for r in rows]
    lines.append(f"\nThe paper: mu_p / mu_s = 0.20 / 0.18 = {TARGET_MU_P / PAPER_MU_S:.3f}.")
    lines += tension_lines(args.out)
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
