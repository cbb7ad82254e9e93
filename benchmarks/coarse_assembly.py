"""Coarse platelets in an assembly: the oedometer of coarse beds against the fine bed (issue 14).

The coarse laws are calibrated through the CLI (``clayflow calibrate coarse``) on the fine
platelets of this bed's size: a 0.2 um driven platelet on a 0.3 um fixed one, Poisson disks,
the default barrier-well law, at each factor F (spacing 0.025 F um; F < 1.6, the thickness
over the spacing). Then one bed (30 platelets, D = 0.2 um fixed, Poisson disks, a ``walls``
box 1:1:2 at solids fraction 0.04, seed 5) is built of fine platelets and of coarse ones at
each factor with their three laws (repeated on every command: the laws do not travel from
the build), settled and pre-compressed to 2 kPa for the same simulated time as the fine bed's
3000 and 14000 steps (each bed at its own planned timestep), then taken through the
oedometer stages. A second fine bed (seed 6) gives the realisation spread.

    python benchmarks/coarse_assembly.py [--factors 1.25,1.5,1.55] [--out /tmp/coarse-assembly]

Finished runs in ``--out`` with the same inputs are kept (the CLI resumes them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from clayflow.cli.main import main as clayflow

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "coarse_assembly.md"
STRESSES = "2,4,8,16,8,4,2"
SPACING_UM = 0.025
#: the fine bed's protocol in steps of its own timestep; coarse beds run the same time
SETTLE_STEPS, PRE_STEPS, STAGE_MAX_STEPS = 3000, 14000, 60000
TOL_E, TOL_K0, TOL_COST = 0.02, 0.03, 4.0
CALIBRATION = ["--big-diameter", "0.3", "--big-seed", "11", "--small-diameter", "0.2",
               "--small-seed", "12", "--arrangement", "poisson-disk", "--cost-platelets", "0"]
TABLE = ["--table-points", "4000"]  # the calibration's (approach) table points, fine and coarse


def _run(argv, runs_dir: Path, check: bool = True) -> int:
    code = clayflow(argv + ["--runs-dir", str(runs_dir)])
    if code and check:
        raise SystemExit(f"clayflow {' '.join(argv)} exited {code}")
    return code


def _json(path: Path) -> dict:
    return json.loads(path.read_text())


def laws(out: Path, factor: float) -> list[str]:
    if factor == 1.0:
        return []
    folder = out / f"coarse-x{factor:g}"
    return ["--law", str(folder / "face-face-law.csv"), "--edge-face-law",
            str(folder / "edge-face-law.csv"), "--edge-edge-law", str(folder / "edge-edge-law.csv")]


def bed(out: Path, name: str, factor: float, seed: int, fine_dt: float | None) -> dict:
    """Build, settle, pre-compress and oedometer of one bed; its run names and timestep."""
    law = laws(out, factor) + TABLE
    build = ["assembly", "build", "--platelets", "30", "--distribution", "fixed", "--diameter",
             "0.2", "--box", "walls", "--aspect", "1,1,2", "--solids-fraction", "0.04",
             "--seed", str(seed), "--arrangement", "poisson-disk", "--spacing",
             f"{SPACING_UM * factor:.6g}", "--min-distance", "0.064", "--name", f"{name}-bed"]
    if factor > 1:  # the calibration's coarse platelet: a straight rim (coarse_platelet)
        build += ["--jitter", "0"]
    _run(build + law, out)
    planned = _json(out / f"{name}-bed" / "statepoint.json")["inputs"]["plan"]["timestep"]
    dt = planned["critical_timestep_us"] * planned["safety"]
    scale = (fine_dt or dt) / dt
    _run(["assembly", "run", "settle", "--from", f"{name}-bed", "--steps",
          str(2 * math.ceil(SETTLE_STEPS * scale / 2)), "--dump-every", "0",
          "--name", f"{name}-settled"] + law, out)
    _run(["assembly", "run", "compress-1d", "--from", f"{name}-settled", "--strain-rate", "-0.2",
          "--steps", str(2 * math.ceil(PRE_STEPS * scale / 2)), "--stop-stress", "2",
          "--dump-every", "0", "--name", f"{name}-pre"] + law, out)
    _run(["assembly", "run", "oedometer", "--from", f"{name}-pre", "--stresses", STRESSES,
          "--stage-max-steps", str(100 * math.ceil(STAGE_MAX_STEPS * scale / 100)), "--name",
          f"{name}-oed"] + law, out)
    return {"name": name, "factor": factor, "seed": seed, "timestep_us": dt, "planned": planned,
            "runs": [f"{name}-{k}" for k in ("settled", "pre", "oed")]}


def measure(out: Path, b: dict) -> dict:
    """Per stage e, K0 (walls), fabric fractions, steps and loop seconds (the run's mean time
    per step x the stage's steps); the bed's costs in all."""
    summary = _json(out / f"{b['name']}-oed" / "summary.json")
    costs = summary["costs"]
    per_step = costs["loop_s"] / costs["steps"]
    stages = [{"kPa": s["target_kPa"], "branch": s["branch"], "e": s["void_ratio"],
               "K0": s["K0_walls"], "FF": s["fraction_FF"], "EF": s["fraction_EF"],
               "EE": s["fraction_EE"], "steps": s["steps"], "loop_s": s["steps"] * per_step,
               "equilibrium": s["equilibrium"]} for s in summary["stages"]]
    before = [_json(out / r / "summary.json")["costs"] for r in b["runs"][:2]]
    return {**b, "stages": stages, "oed_loop_s": costs["loop_s"], "oed_steps": costs["steps"],
            "ns_per_sphere_step": costs["ns_per_sphere_step"],
            "cpu_s_per_us": costs["loop_s"] / (costs["steps"] * b["timestep_us"]),
            "spheres": summary["start"]["n_spheres"],
            "prep_loop_s": sum(c["loop_s"] for c in before),
            "prep_steps": sum(c["steps"] for c in before)}


def errors(coarse: dict, fine: dict) -> dict:
    e = [abs(c["e"] - f["e"]) / f["e"] for c, f in zip(coarse["stages"], fine["stages"])]
    k = [abs(c["K0"] - f["K0"]) for c, f in zip(coarse["stages"], fine["stages"])
         if c["K0"] is not None and f["K0"] is not None]
    return {"e": e, "K0": k, "e_max": max(e), "K0_max": max(k),
            "e_stage": e.index(max(e)), "K0_stage": k.index(max(k)),
            "cost_ratio": fine["oed_loop_s"] / coarse["oed_loop_s"],
            "steps_ratio": fine["oed_steps"] / coarse["oed_steps"],
            "per_step_ratio": (fine["oed_loop_s"] / fine["oed_steps"])
            / (coarse["oed_loop_s"] / coarse["oed_steps"])}


def chart(rows: list, noise: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, tol, label in ((axes[0], "e_max", TOL_E, "max |e_c - e_f| / e_f over stages"),
                                (axes[1], "K0_max", TOL_K0, "max |K0_c - K0_f| over stages")):
        for r in rows:
            ax.plot(r["err"]["cost_ratio"], r["err"][key], "o", color="C0")
            ax.annotate(r["label"], (r["err"]["cost_ratio"], r["err"][key]), fontsize=8,
                        xytext=(4, 4), textcoords="offset points")
        ax.axhline(tol, color="k", ls="--", lw=1, label=f"tolerance {tol:g}")
        ax.axhline(noise[key], color="C2", ls=":", lw=1.5, label="fine seed 5 vs seed 6")
        ax.axvline(TOL_COST, color="grey", ls="-.", lw=1, label=f"{TOL_COST:g}x cheaper")
        ax.set_xlabel("oedometer cost ratio, fine loop s / coarse loop s")
        ax.set_ylabel(label)
        ax.set_xscale("log")
        ax.legend(fontsize=7)
    fig.suptitle("Coarse beds against the fine bed (30 platelets, D 0.2 um, 2-16-2 kPa)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factors", default="1.25,1.5,1.55")
    ap.add_argument("--out", type=Path, default=Path("/tmp/coarse-assembly"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    command = "python benchmarks/coarse_assembly.py " + " ".join(sys.argv[1:])
    header = machine_lines(command)
    print(command)
    factors = [float(f) for f in args.factors.split(",")]
    walls = {}
    for f in factors:  # a calibration that misses a tolerance still writes its laws: judged below
        started = time.perf_counter()
        code = _run(["calibrate", "coarse", *CALIBRATION, "--factor", f"{f:g}",
                     "--name", f"coarse-x{f:g}"], args.out, check=False)
        walls[f] = (time.perf_counter() - started, code)
    started = time.perf_counter()
    fine = bed(args.out, "fine-s5", 1.0, 5, None)
    beds = [bed(args.out, "fine-s6", 1.0, 6, None)]
    fine_dt = fine["timestep_us"]
    for f in factors:
        beds.append(bed(args.out, f"x{f:g}-s5", f, 5, fine_dt))
    wall = time.perf_counter() - started
    fine = measure(args.out, fine)
    rows = []
    for b in beds:
        m = measure(args.out, b)
        m["err"] = errors(m, fine)
        m["label"] = f"x{b['factor']:g}" if b["factor"] > 1 else f"fine seed {b['seed']}"
        rows.append(m)
    noise = rows[0]["err"]
    png = chart([r for r in rows[1:]], noise, args.results.with_suffix(".png"))

    cal = {f: _json(args.out / f"coarse-x{f:g}" / "calibration.json") for f in factors}
    lines = ["# Coarse platelets in an assembly: the oedometer against the fine bed", "", *header,
             "", __doc__.split("\n\n")[1].replace("\n", " "), "",
             f"Stages {STRESSES} kPa (oedometer defaults: inertial number <= 0.005, tolerance "
             f"0.02); settle {SETTLE_STEPS}, pre-compression at most {PRE_STEPS} (to 2 kPa) and "
             f"stages at most {STAGE_MAX_STEPS} steps of the fine bed's timestep "
             f"{fine_dt:.4g} us, the same simulated time for every bed. Table points 4000. "
             f"Wall of this invocation's bed runs: {wall:.0f} s (finished runs are kept).", "",
             "## Calibrations (`clayflow calibrate coarse " + " ".join(CALIBRATION)
             + " --factor F`)", "",
             "| factor | spheres small / big (rim) | face-face held out (fine floor) | edge-face "
             "| edge-edge | all within | wall here (s) |", "|---|---|---|---|---|---|---|"]
    for f, c in cal.items():
        s, i = c["spheres"]["coarse"], c["interactions"]
        cells = [f"{i[n]['held_out']:.3g} ({i[n]['fine_floor']:.3g})" for n in
                 ("face-face", "edge-face", "edge-edge")]
        lines.append(f"| {f:g} | {s['small']} / {s['big']} ({s['small_edge']}) | "
                     + " | ".join(cells) + f" | {'yes' if c['converged'] else 'no'} | "
                     f"{walls[f][0]:.0f} |")
    fs = cal[factors[0]]["spheres"]["fine"]
    lines += ["", f"Fine: {fs['small']} / {fs['big']} spheres ({fs['small_edge']} on the rim).", "",
              "## Beds", "",
              "| bed | spheres | timestep (us) | set by | settle + pre steps / loop s | oedometer "
              "steps | loop s | ns per sphere-step | loop s per simulated us |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in [fine] + rows:
        label = r.get("label", "fine seed 5 (reference)")
        lines.append(f"| {label} | {r['spheres']} | {r['timestep_us']:.4g} | "
                     f"{r['planned']['set_by'].split(',')[0]} | "
                     f"{r['prep_steps']} / {r['prep_loop_s']:.1f} | {r['oed_steps']} | "
                     f"{r['oed_loop_s']:.1f} | {r['ns_per_sphere_step']:.0f} | "
                     f"{r['cpu_s_per_us']:.2f} |")
    lines += ["", "## Per stage", "",
              "e, K0 (walls), contact fractions FF / EF / EE, steps and loop seconds (the run's "
              "mean time per step x the stage's steps); errors against fine seed 5.", ""]
    for r in [fine] + rows:
        label = r.get("label", "fine seed 5 (reference)")
        lines += [f"### {label}", "", "| stage | kPa | e | K0 | FF / EF / EE | steps | loop s | "
                  "equilibrium | e error | K0 error |", "|---|---|---|---|---|---|---|---|---|---|"]
        err = r.get("err")
        for k, s in enumerate(r["stages"]):
            k0 = f"{s['K0']:.3f}" if s["K0"] is not None else "n/a"
            lines.append(f"| {k} | {s['kPa']:g} {s['branch']} | {s['e']:.4f} | {k0} | "
                         f"{s['FF']:.2f} / {s['EF']:.2f} / {s['EE']:.2f} | {s['steps']} | "
                         f"{s['loop_s']:.1f} | {'yes' if s['equilibrium'] else 'NO'} | "
                         + (f"{100 * err['e'][k]:.2f} % | {err['K0'][k]:.3f} |" if err else "- | - |"))
        lines.append("")
    lines += ["## The tradeoff", "",
              f"Tolerances: e within {100 * TOL_E:g} % at every stage, K0 within {TOL_K0:g}, at "
              f"{TOL_COST:g}x or more less cost (oedometer loop seconds, fine over coarse).", "",
              "| bed | max e error (stage) | max K0 error (stage) | cost ratio | steps ratio | "
              "per-step ratio | within e / K0 / cost |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        e = r["err"]
        lines.append(f"| {r['label']} | {100 * e['e_max']:.2f} % ({e['e_stage']}) | "
                     f"{e['K0_max']:.3f} ({e['K0_stage']}) | {e['cost_ratio']:.2f}x | "
                     f"{e['steps_ratio']:.2f} | {e['per_step_ratio']:.2f}x | "
                     f"{'yes' if e['e_max'] <= TOL_E else 'no'} / "
                     f"{'yes' if e['K0_max'] <= TOL_K0 else 'no'} / "
                     f"{'yes' if e['cost_ratio'] >= TOL_COST else 'no'} |")
    within = [r for r in rows[1:] if r["err"]["e_max"] <= TOL_E
              and r["err"]["K0_max"] <= TOL_K0]
    best = max(within, key=lambda r: r["err"]["cost_ratio"]) if within else None
    lines += ["", f"Realisation noise (fine seed 6 against seed 5): e {100 * noise['e_max']:.2f} %, "
              f"K0 {noise['K0_max']:.3f}" + (" - the K0 tolerance is below it: no model can be "
                                              "judged to meet it on one realisation"
                                              if noise["K0_max"] > TOL_K0 else "")
              + (" - the e tolerance is below it" if noise["e_max"] > TOL_E else "") + ".", "",
              ("Cheapest within e and K0: " + (f"{best['label']}, {best['err']['cost_ratio']:.2f}x "
               "cheaper" + (" (short of 4x)" if best["err"]["cost_ratio"] < TOL_COST else "")
               if best else "none"))
              + ".", "", f"![error against cost]({png.name})", ""]
    args.results.write_text("\n".join(lines) + "\n")
    (args.out / "coarse_assembly.json").write_text(json.dumps(rows, indent=1, default=str))
    print(args.results.read_text())


if __name__ == "__main__":
    main()
