"""Speed vs accuracy of the approach protocol: drive speed (n_steps) and engine mode.

Default scene (ApproachProtocol defaults: D = 2 and 1 um platelets, spacing l = 0.025 um,
jitter 0.4, strain control, timestep 1e-4 us) at rotations 0 and 30 deg. Units: lengths um,
forces nN, wall times s (time.perf_counter); relative errors are dimensionless.

1. Drive speed. For each n_steps (dump_every = n_steps // 50, sample_every = n_steps // 200,
   so every run has ~50 dump frames and ~200 samples) the protocol is run in-process, both
   rotations in one ``protocol.run``; wall per rotation = that run's time (checks, deck,
   LAMMPS, analysis) / 2, median of --repeats. Reference = 40000 steps. Per metric
   (zero-force separation h0, peak attraction F_att, peak repulsion F_rep; from
   result.analysis.per_case) the error is max over rotations of |value - reference|,
   relative = divided by |reference|. Curve error = max over rotations and samples of
   |F(h) - F_ref(h)| (F_ref interpolated at the run's separations, forces.dat), divided by
   the reference's max |F| over h > 0.002 um.
2. Engine mode, rotation 0 deg at 20000 steps: in-process (``protocol.run``, analysis off)
   vs ``lmp -in`` of the same deck vs ``mpirun -np 2 lmp`` vs ``lmp -sf omp -pk omp 2``
   (OMP_NUM_THREADS=2). Median wall of --repeats per mode, ratio to in-process, and the curve
   error of each mode's forces.dat against the in-process one (same definition as above).

Usage: python benchmarks/speed_accuracy.py [--out DIR] [--results FILE] [--repeats N]
Run folders go to ``--out/steps/n<n_steps>/`` and ``--out/engine/<mode>/``
(default /tmp/speed_accuracy); the figure is written next to --results as .png.
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import os
import platform
import shlex
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from clayflow import engine  # noqa: E402
from clayflow.analysis import read_forces_dat  # noqa: E402
from clayflow.protocols.approach import ApproachProtocol  # noqa: E402
from clayflow.runfolder import rotation_tag  # noqa: E402

ROTATIONS_DEG = (0.0, 30.0)
N_STEPS = (2500, 5000, 10000, 20000, 40000)
REFERENCE_STEPS = N_STEPS[-1]
ENGINE_STEPS, ENGINE_ROTATION = 20000, 0.0
MODES = {"in-process": None, "lmp": "lmp", "mpirun -np 2": "mpirun2",  # mode -> folder
         "lmp -sf omp (2 threads)": "omp2"}
METRICS = {"zero_force_separation_um": ("h0", "um"), "peak_attraction_nN": ("F_att", "nN"),
           "peak_repulsion_nN": ("F_rep", "nN")}
FORCE_SCALE_MIN_H_UM = 0.002
TOLERANCE = 0.01


def protocol_for(n_steps: int, rotations=ROTATIONS_DEG) -> ApproachProtocol:
    return ApproachProtocol(rotations_deg=tuple(rotations), n_steps=n_steps,
                            dump_every=n_steps // 50, sample_every=n_steps // 200)


def curve_error(forces_dat: Path, reference_dat: Path) -> float:
    """max |F - F_ref| at the run's separations / max |F_ref| over h > 0.002 um."""
    run, ref = read_forces_dat(forces_dat), read_forces_dat(reference_dat)
    h_ref, f_ref = ref["separation_um"][::-1], ref["normal_force_nN"][::-1]  # h falls in time
    diff = run["normal_force_nN"] - np.interp(run["separation_um"], h_ref, f_ref)
    return float(np.abs(diff).max() / np.abs(f_ref[h_ref > FORCE_SCALE_MIN_H_UM]).max())


def timed(call) -> tuple[float, object]:
    """(wall time in s, return value) of ``call()``."""
    started = time.perf_counter()
    value = call()
    return time.perf_counter() - started, value


def run_mode(mode: str, protocol: ApproachProtocol, folder: Path, engine_dir: Path) -> float:
    """Wall time (s) of one engine-mode run; forces.dat goes to ``<engine_dir>/<MODES[mode]>/<tag>/``."""
    if mode == "in-process":
        return timed(lambda: protocol.run(folder, overwrite=True, progress=lambda s: None,
                                          analyse=False))[0]
    deck, out = folder / "deck", engine_dir / MODES[mode]
    deck_file, log = deck / f"{rotation_tag(ENGINE_ROTATION)}.lmp", out / "log.lammps"
    out.mkdir(parents=True, exist_ok=True)
    if mode.startswith("lmp -sf omp"):
        cmd = [engine.lmp_executable(), "-nocite", "-sf", "omp", "-pk", "omp", "2", "-in",
               str(deck_file), "-var", "out", str(out), "-screen", "none", "-log", str(log)]
        return timed(lambda: subprocess.run(cmd, cwd=deck, check=True, capture_output=True,
                                            env={**os.environ, "OMP_NUM_THREADS": "2"}))[0]
    nprocs = 2 if mode.startswith("mpirun") else 1
    return timed(lambda: engine.run_lmp(deck_file, cwd=deck, nprocs=nprocs,
                                        variables={"out": out}, log_file=log))[0]


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in rows])


def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor() or "unknown")
    return (f"{os.cpu_count()} cores (nproc {len(os.sched_getaffinity(0))}), {cpu}; "
            f"Python {platform.python_version()}, lammps {md.version('lammps')}, "
            f"mpich {md.version('mpich')}, clayflow {md.version('clayflow')}, "
            f"numpy {md.version('numpy')}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/speed_accuracy"))
    parser.add_argument("--results", type=Path,
                        default=Path(__file__).resolve().parent / "results" / "speed_accuracy.md")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    load_before = os.getloadavg()
    tags = [rotation_tag(a) for a in ROTATIONS_DEG]

    # 1. drive speed: every n_steps once per repeat, so all see the same machine load
    walls = {n: [] for n in N_STEPS}
    per = {}
    for repeat in range(args.repeats):
        for n in N_STEPS:
            wall, result = timed(lambda: protocol_for(n).run(
                args.out / "steps" / f"n{n}", overwrite=True, progress=lambda s: None))
            walls[n].append(wall / len(ROTATIONS_DEG))
            per[n] = result.analysis.per_case
            print(f"repeat {repeat + 1}: n_steps {n}: {walls[n][-1]:.2f} s per rotation", flush=True)

    ref_dat = {t: args.out / "steps" / f"n{REFERENCE_STEPS}" / "raw" / t / "forces.dat" for t in tags}
    median = {n: float(np.median(walls[n])) for n in N_STEPS}
    errors = {}  # n -> metric -> (abs, rel); "curve" -> rel
    for n in N_STEPS:
        errors[n] = {}
        for key in METRICS:
            pairs = [(per[n][t][key], per[REFERENCE_STEPS][t][key]) for t in tags]
            errors[n][key] = (max(abs(v - r) for v, r in pairs), max(abs(v - r) / abs(r) for v, r in pairs))
        errors[n]["curve"] = max(curve_error(args.out / "steps" / f"n{n}" / "raw" / t / "forces.dat",
                                             ref_dat[t]) for t in tags)
    speed_table = table(
        ["n_steps", "dump_every", "sample_every", "wall per rotation (s)", "wall / reference"]
        + [f"{s} error ({u}) [rel]" for s, u in METRICS.values()] + ["curve error (rel)"],
        [[str(n), str(n // 50), str(n // 200), f"{median[n]:.2f}",
          f"{median[n] / median[REFERENCE_STEPS]:.3f}"]
         + [f"{errors[n][k][0]:.3g} [{errors[n][k][1]:.2e}]" for k in METRICS]
         + [f"{errors[n]['curve']:.2e}"] for n in N_STEPS])
    values_table = table(
        ["n_steps", "rotation (deg)"] + [f"{s} ({u})" for s, u in METRICS.values()],
        [[str(n), f"{a:g}"] + [f"{per[n][rotation_tag(a)][k]:.5g}" for k in METRICS]
         for n in N_STEPS for a in ROTATIONS_DEG])
    within = [n for n in N_STEPS if all(errors[n][k][1] < TOLERANCE for k in METRICS)]
    cheapest = (f"cheapest n_steps within {TOLERANCE:.0%} of the {REFERENCE_STEPS}-step reference "
                f"on h0, F_att and F_rep (both rotations): {min(within, key=median.get)}")

    # 2. engine mode: the modes interleaved within each repeat; the deck is the in-process one
    protocol = protocol_for(ENGINE_STEPS, (ENGINE_ROTATION,))
    folder = args.out / "engine" / "in-process"
    tag = rotation_tag(ENGINE_ROTATION)
    dats = {m: (folder / "raw" if sub is None else args.out / "engine" / sub) / tag / "forces.dat"
            for m, sub in MODES.items()}
    mode_walls = {m: [] for m in MODES}
    for repeat in range(args.repeats):
        for mode in MODES:
            mode_walls[mode].append(run_mode(mode, protocol, folder, args.out / "engine"))
            print(f"repeat {repeat + 1}: {mode}: {mode_walls[mode][-1]:.2f} s", flush=True)
    mode_median = {m: float(np.median(w)) for m, w in mode_walls.items()}
    engine_table = table(
        ["mode", "median wall (s)", "repeats (s)", "ratio to in-process", "curve diff vs in-process (rel)"],
        [[m, f"{mode_median[m]:.2f}", ", ".join(f"{w:.2f}" for w in mode_walls[m]),
          f"{mode_median[m] / mode_median['in-process']:.3f}",
          f"{curve_error(dats[m], dats['in-process']):.2e}"]
         for m in MODES])

    # 3. figure
    figure_path = args.results.with_suffix(".png")
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8))
    shown = [n for n in N_STEPS if n != REFERENCE_STEPS]
    series = {**{f"{s} (max rel. error)": [errors[n][k][1] for n in shown]
                 for k, (s, _) in METRICS.items()},
              "F(h) curve (max diff / max |F_ref|)": [errors[n]["curve"] for n in shown]}
    for (label, errs), marker in zip(series.items(), "osD^"):
        left.loglog(errs, [median[n] for n in shown], marker=marker, label=label)
        for n, err in zip(shown, errs):
            left.annotate(str(n), (err, median[n]), textcoords="offset points", xytext=(4, 4), fontsize=7)
    left.axvline(TOLERANCE, color="grey", ls=":", lw=1, label=f"{TOLERANCE:.0%} tolerance")
    left.set_xlabel(f"relative error vs {REFERENCE_STEPS}-step reference (-)")
    left.set_ylabel("wall time per rotation (s)")
    left.set_title("drive speed: labels are n_steps")
    left.legend(fontsize=8)
    bars = right.bar(range(len(MODES)), [mode_median[m] for m in MODES], color="tab:blue")
    right.bar_label(bars, labels=[f"{mode_median[m]:.2f} s" for m in MODES], fontsize=8)
    right.set_xticks(range(len(MODES)), [m.replace(" (", "\n(") for m in MODES], fontsize=8)
    right.set_ylabel(f"median wall time, one rotation, {ENGINE_STEPS} steps (s)")
    right.set_title(f"engine mode (median of {args.repeats})")
    fig.tight_layout()
    args.results.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure_path, dpi=120)

    # 4. report
    print("\n" + speed_table + "\n\n" + values_table + "\n\n" + engine_table + "\n\n" + cheapest)
    command = shlex.join([os.path.relpath(sys.executable), *sys.argv])
    load = f"{load_before[0]:.2f} before, {os.getloadavg()[0]:.2f} after"
    args.results.write_text(
        "# Speed vs accuracy of the approach protocol\n\n"
        f"- command: `{command}`\n- date: {datetime.now().astimezone():%Y-%m-%d %H:%M %Z}\n"
        f"- machine: {machine()}\n- load average (1 min): {load}\n"
        f"- run folders: `{args.out}/steps/n<n_steps>/`, `{args.out}/engine/<mode>/`\n"
        f"- figure: `{figure_path.name}`\n\n"
        "The machine was shared (another process may have been running on its 2 cores), so "
        "wall times are noisy: methods were measured side by side in the same run, interleaved "
        f"within each of {args.repeats} repeats; read medians and ratios, not absolute times.\n\n"
        "## Drive speed\n\n"
        "Default scene (D = 2 and 1 um, l = 0.025 um, jitter 0.4, strain control), rotations "
        "0 and 30 deg, dump_every = n_steps // 50, sample_every = n_steps // 200. Wall per "
        "rotation = median over repeats of one protocol.run of both rotations (checks, deck, "
        "LAMMPS, analysis) / 2. Errors vs the "
        f"{REFERENCE_STEPS}-step reference, max over both rotations: absolute [relative]. Curve "
        "error = max |F(h) - F_ref(h)| over all samples (F_ref interpolated at the same h), / "
        f"the reference's max |F| over h > {FORCE_SCALE_MIN_H_UM} um.\n\n"
        f"{speed_table}\n\n{cheapest}.\n\nPer-rotation values:\n\n{values_table}\n\n"
        "## Engine mode\n\n"
        f"Rotation {ENGINE_ROTATION:g} deg, {ENGINE_STEPS} steps, the same deck. in-process = "
        "protocol.run with analyse=False (includes checks and writing the deck); the others run "
        "the written deck as a subprocess (includes process start). lmp -sf omp: "
        "`-sf omp -pk omp 2`, OMP_NUM_THREADS=2 (pair table/omp). Curve diff = max |F - F_inproc| "
        f"/ max |F_inproc| over h > {FORCE_SCALE_MIN_H_UM} um.\n\n{engine_table}\n")
    print(f"\nwritten {args.results} and {figure_path}")


if __name__ == "__main__":
    main()
