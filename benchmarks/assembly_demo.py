"""A 200-platelet assembly built, settled and compressed (1-D) with the integrated protocols,
and the same compression deck under ``mpirun -np 2 lmp -in``.

1. build: 200 platelets, D uniform 0.2-0.4 um, thickness 0.04 um, spacing 0.025 um, jitter 0.8,
   random orientations, z-walls box 1:1:2 at solids fraction 0.05 (``BuildAssembly``);
2. settle: accelerated gravity 100 um/us^2, drag time 0.005 us, ``--settle-steps`` steps;
3. 1-D compression (periodic sides, zero lateral strain): engineering strain rate
   ``--rate`` /us, stopping at a lid stress of ``--stop-stress`` kPa, in-process on 1 rank;
4. the compression run folder's own deck, from its deck folder, as
   ``mpirun -np 2 <venv>/bin/lmp -in in.assembly-compress-1d.lmp -var out <raw-np2>``;
5. a second 1-D compression from the first one's end state (the same rate, ``--extend-steps``
   steps, stopping at ``--stop-stress``), on 1 rank: the curve continued to higher stress.

Stages 1-3 are run folders under ``--out`` (a stage already complete is kept); the wall times
are the in-process LAMMPS runs (status.json) and LAMMPS's own loop times (log). Curves: void
ratio against lid stress on 1 and 2 ranks, compared at fixed lid stresses (the trajectories
diverge at round-off, so the comparison is statistical: how far apart the two curves lie,
against the curve's own scatter). Units: stresses kPa, lengths um, times s.

Usage: python benchmarks/assembly_demo.py [--out DIR] [--results FILE]
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from clayflow.analysis.assembly import read_record, run_costs
from clayflow.protocols.runner import analyse as analyse_assembly
from clayflow.analysis.logs import read_runs
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import OedometricCompression
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.scenes.assembly import AssemblySpec
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

STRESSES_KPA = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0)


def stages(out: Path, settle_steps: int, compress_steps: int, rate: float, stop: float):
    say = lambda text: print(text, flush=True)  # noqa: E731
    spec = AssemblySpec(n_platelets=200, boundary="z-walls", box_aspect=(1.0, 1.0, 2.0),
                        solids_fraction=0.05, seed=1)
    build = BuildAssembly(source=spec)
    started = time.perf_counter()
    build.start  # the random sequential addition itself
    build_s = time.perf_counter() - started
    run_protocol(build, out / "build", progress=say)
    settle = SettleProtocol(source=str(out / "build"), n_steps=settle_steps)
    run_protocol(settle, out / "settle", progress=say)
    compress = OedometricCompression(source=str(out / "settle"), n_steps=compress_steps,
                                     strain_rate_per_us=rate, stop_stress_kPa=stop)
    run_protocol(compress, out / "compress", progress=say)
    return build_s, settle, compress


def extend(out: Path, steps: int, rate: float, stop: float):
    more = OedometricCompression(source=str(out / "compress"), n_steps=steps,
                                 strain_rate_per_us=rate, stop_stress_kPa=stop)
    run_protocol(more, out / "compress-2", progress=lambda text: print(text, flush=True))
    return more


def mpirun_same_deck(out: Path, kind: str) -> tuple[str, float]:
    """Run the compression folder's deck on 2 ranks into ``compress/raw-np2``; the command."""
    deck = out / "compress" / "deck"
    raw = (out / "compress" / "raw-np2").resolve()
    bin_dir = Path(sys.executable).parent
    cmd = [str(bin_dir / "mpirun"), "-np", "2", str(bin_dir / "lmp"), "-in", f"in.{kind}.lmp",
           "-var", "out", str(raw), "-log", str(raw / "log.lammps"), "-screen", "none"]
    if not (raw / "final.data").exists():
        raw.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        subprocess.run(cmd, cwd=deck, check=True)
        (raw / "wall_s.txt").write_text(f"{time.perf_counter() - started:.3f}\n")
    display = f"cd {deck} && " + " ".join(shlex.quote(c) for c in
                                           ["mpirun", "-np", "2", "lmp", "-in", f"in.{kind}.lmp",
                                            "-var", "out", "../raw-np2"])
    return display, float((raw / "wall_s.txt").read_text())


def curve_at(record: dict, stresses) -> list:
    """Void ratio where the lid stress first reaches each stress (linear in log stress)."""
    s, e = record["lid_stress_kPa"], record["void_ratio"]
    out = []
    for target in stresses:
        above = np.flatnonzero(s >= target)
        if not above.size or above[0] == 0:
            out.append(None)
            continue
        k = above[0]
        w = (np.log(target) - np.log(max(s[k - 1], 1e-12))) / (np.log(s[k]) - np.log(max(s[k - 1], 1e-12)))
        out.append(float(e[k - 1] + w * (e[k] - e[k - 1])))
    return out


def stress_agreement(a: dict, b: dict) -> dict:
    """Lid stress of two runs at the same steps (the box, hence e, is the same by construction):
    rms and max relative difference where the lid stress is above 1 kPa."""
    steps = np.intersect1d(a["step"], b["step"])
    sa = a["lid_stress_kPa"][np.searchsorted(a["step"], steps)]
    sb = b["lid_stress_kPa"][np.searchsorted(b["step"], steps)]
    keep = (sa > 1.0) & (sb > 1.0)
    rel = (sb[keep] - sa[keep]) / sa[keep]
    return {"rows": int(keep.sum()), "rms": float(np.sqrt(np.mean(rel ** 2))) if rel.size else None,
            "max": float(np.abs(rel).max()) if rel.size else None,
            "first_step_off_1e-6": int(steps[keep][np.argmax(np.abs(rel) > 1e-6)]) if (np.abs(rel) > 1e-6).any() else None}


def scatter(record: dict) -> float:
    """The curve's own noise: rms of void ratio about a running median over 9 rows (stress > 1 kPa)."""
    keep = record["lid_stress_kPa"] > 1.0
    e = record["void_ratio"][keep]
    if e.size < 20:
        return float("nan")
    smooth = np.array([np.median(e[max(0, k - 4):k + 5]) for k in range(e.size)])
    return float(np.sqrt(np.mean((e - smooth) ** 2)))


def figure(records: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for label, rec in records.items():
        pos = rec["lid_stress_kPa"] > 0.05
        ax.semilogx(rec["lid_stress_kPa"][pos], rec["void_ratio"][pos], lw=1.2, label=label)
    ax.set_xlabel("Lid stress (kPa)")
    ax.set_ylabel("Void ratio e")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/assembly-demo")
    parser.add_argument("--results", default=str(Path(__file__).parent / "results" / "assembly_demo.md"))
    parser.add_argument("--settle-steps", type=int, default=24000)
    parser.add_argument("--compress-steps", type=int, default=24000)
    parser.add_argument("--rate", type=float, default=-0.035)
    parser.add_argument("--stop-stress", type=float, default=30.0)
    parser.add_argument("--extend-steps", type=int, default=16000)
    args = parser.parse_args()
    out = Path(args.out)
    header = machine_lines("python benchmarks/assembly_demo.py " + " ".join(sys.argv[1:]))
    build_s, settle, compress = stages(out, args.settle_steps, args.compress_steps, args.rate,
                                       args.stop_stress)
    command, np2_wall = mpirun_same_deck(out, compress.kind)
    more = extend(out, args.extend_steps, args.rate, args.stop_stress)
    names = ("build", "settle", "compress", "compress-2")
    analyses = {name: analyse_assembly(out / name, figures=True) for name in names}
    rec1 = read_record(out / "compress" / "raw" / "record.dat")
    rec2 = read_record(out / "compress" / "raw-np2" / "record.dat")
    s = analyses["compress"].summary()
    start = s["start"]
    cost1 = run_costs(out / "compress" / "raw", start["n_platelets"], start["n_spheres"])
    cost2 = run_costs(out / "compress" / "raw-np2", start["n_platelets"], start["n_spheres"])
    cpu2 = [r["cpu_percent"] for r in read_runs(out / "compress" / "raw-np2" / "log.lammps") if r["cpu_percent"]]
    wall = {name: json.loads((out / name / "status.json").read_text()).get("case_wall_s", {})
            for name in names}
    rec3 = read_record(out / "compress-2" / "raw" / "record.dat")
    agree = stress_agreement(rec1, rec2)
    e1, e2 = curve_at(rec1, STRESSES_KPA), curve_at(rec2, STRESSES_KPA)
    figure({"1 rank (in-process)": rec1, "2 ranks (mpirun -np 2 lmp -in)": rec2,
            "continued from the end state (1 rank)": rec3},
           Path(args.results).with_suffix(".png"))
    lines = ["# A 200-platelet assembly: built, settled, compressed (1-D); the same deck on 2 ranks", "",
             *header, f"- run folders: `{out}/build`, `{out}/settle`, `{out}/compress` "
             "(1 rank, in-process), `compress/raw-np2` (the 2-rank run of the same deck)",
             f"- 2-rank command: `{command}`", ""]
    lines += ["## Stages (1 rank, in-process)", "",
              "| stage | steps | wall (s) | LAMMPS loop (s) | ms/step | us per platelet-step | ns per sphere-step |",
              "|---|---|---|---|---|---|---|",
              f"| build (random sequential addition, numpy) | - | {build_s:.2f} | - | - | - | - |"]
    for name in names:
        c = analyses[name].costs or {}
        w = sum(wall[name].values())
        if c:
            lines.append(f"| {name} | {c['steps']} | {w:.1f} | {c['loop_s']:.1f} | {c['ms_per_step']:.3g} | "
                         f"{c['us_per_platelet_step']:.3g} | {c['ns_per_sphere_step']:.3g} |")
        else:
            lines.append(f"| {name} (run 0 check) | 0 | {w:.2f} | - | - | - | - |")
    for name in ("settle", "compress", "compress-2"):
        b = (analyses[name].costs or {}).get("breakdown")
        if b:
            lines.append("")
            lines.append(f"{name} breakdown, ms/step (last timed chunk, {b['steps']} steps, CPU "
                         f"{b['cpu_percent']} %): " + ", ".join(f"{k} {v:.3g}" for k, v in b["ms_per_step_avg"].items()))
    st = analyses["settle"].summary()
    lines += ["", "## The assembly", "",
              f"{start['n_platelets']} platelets, {start['n_spheres']} spheres "
              f"({start['spheres_per_platelet_mean']:.1f} per platelet), D "
              + "/".join(f"{v:.3f}" for v in start["diameter_um_min_mean_max"]) + " um (min/mean/max); "
              f"timestep {compress.plan.timestep_us:.4g} us ({compress.plan.reasons['timestep']}); "
              f"ghost cutoff {compress.plan.ghost_cutoff_um} um ({compress.plan.reasons['ghost_cutoff']}).", "",
              "| state | solids fraction | void ratio | contacts | FF / EF / EE fractions | Z | S_z | Q eigenvalues |",
              "|---|---|---|---|---|---|---|---|"]
    for name in names:
        a = analyses[name].summary()
        c, q, r = a["final_contacts"], a["final_orientation"], a["final_record"]
        f = c["fractions"]
        lines.append(f"| {name} | {r['solids_fraction']:.4f} | {r['void_ratio']:.4f} | {c['n_contacts']} | "
                     f"{f['FF']:.3f} / {f['EF']:.3f} / {f['EE']:.3f} | {c['coordination']:.2f} | "
                     f"{q['S_z']:.3f} | " + ", ".join(f"{v:.3f}" for v in q["eigenvalues"]) + " |")
    sett = st["settle"]
    lines += ["", f"Settled: floor force {sett['floor_force_nN']:.4g} nN = "
              f"{100 * sett['floor_force_over_weight']:.1f} % of the weight {sett['total_weight_nN']:.4g} nN; "
              f"bed height {sett['bed_height_um']:.4g} um.", ""]
    q = s["final_orientation"]["Q"]
    lines += ["Orientation tensor Q after compression: "
              + "; ".join("[" + ", ".join(f"{v:.3f}" for v in row) + "]" for row in q) + ".", ""]
    comp = s["compression"]
    s2 = analyses["compress-2"].summary()
    e3 = curve_at(rec3, STRESSES_KPA)
    lines += ["## Compression curve (1 rank vs 2 ranks)", "",
              f"Cc = -de/dlog10(lid stress) over the last factor 8 of stress: "
              f"{comp.get('compression_index_Cc', float('nan')):.3f}; lateral stress ratio "
              f"(P_xx + P_yy)/2 / P_zz (virial) at the end: {s['lateral_stress_ratio_virial']:.3f}; "
              f"lid stress / virial P_zz: {s['lid_over_virial_pzz']:.3f}.", "",
              f"Continued (compress-2, {more.n_steps} steps from the end state, same rate): Cc "
              f"{s2['compression'].get('compression_index_Cc', float('nan')):.3f}, lateral stress ratio "
              f"{s2['lateral_stress_ratio_virial']:.3f}, lid stress at the end "
              f"{s2['final_record']['lid_stress_kPa']:.4g} kPa.", "",
              "| lid stress (kPa) | e, 1 rank | e, 2 ranks | difference | e, continued run |",
              "|---|---|---|---|---|"]
    fmt = lambda v: "-" if v is None else f"{v:.4f}"  # noqa: E731
    for target, a, b, c in zip(STRESSES_KPA, e1, e2, e3):
        diff = f"{b - a:+.4f}" if a is not None and b is not None else "-"
        lines.append(f"| {target:g} | {fmt(a)} | {fmt(b)} | {diff} | {fmt(c)} |")
    lines += ["", f"Lid stress at the same steps, 2 ranks against 1 (e is the same by construction: "
              f"strain control), where it is above 1 kPa: rms relative difference {agree['rms']:.2g}, "
              f"max {agree['max']:.2g} over {agree['rows']} rows; first step where they differ by more "
              f"than 1e-6: {agree['first_step_off_1e-6']}."]
    lines += ["", f"Scatter of each curve about its running median (rms void ratio, lid stress > 1 kPa): "
              f"1 rank {scatter(rec1):.2g}, 2 ranks {scatter(rec2):.2g}.", "",
              "| run | loop (s) | steps | ms/step | CPU use (%) |", "|---|---|---|---|---|",
              f"| 1 rank, in-process (chunked) | {cost1['loop_s']:.1f} | {cost1['steps']} | {cost1['ms_per_step']:.3g} | "
              f"{cost1.get('breakdown', {}).get('cpu_percent')} |",
              f"| 2 ranks, mpirun -np 2 lmp -in | {cost2['loop_s']:.1f} | {cost2['steps']} | {cost2['ms_per_step']:.3g} | "
              f"{', '.join(f'{c:g}' for c in cpu2)} |", "",
              f"Speed ratio 1 rank / 2 ranks on the whole compression: {cost1['ms_per_step'] / cost2['ms_per_step']:.2f} "
              f"(2-rank wall including start-up {np2_wall:.1f} s). Figure: "
              f"`{Path(args.results).with_suffix('.png').name}` (both curves and the continued one); "
              "`assembly_demo_compress2.png` is the continued run's own figure (`figures/assembly.png` "
              "of its run folder: curve, stresses, contacts by class, fabric).", ""]
    results = Path(args.results)
    old = results.read_text() if results.exists() else ""
    reading = old.split(READING, 1)[1] if READING in old else "\nTBD\n"
    results.write_text("\n".join(lines) + "\n" + READING + reading)
    shutil.copyfile(out / "compress-2" / "figures" / "assembly.png",
                    results.with_name("assembly_demo_compress2.png"))
    print("\n".join(lines))


READING = "## Reading (written by hand after the run; not produced by the script)\n"


if __name__ == "__main__":
    main()
