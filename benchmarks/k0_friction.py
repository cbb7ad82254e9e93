"""K0 of frictionless platelets against calibrated friction against Jaky, on the same samples.

Periodic samples (40 platelets of D = 0.2 um by default, built as a gas at a solids fraction of
0.04; one per seed, ``--seeds 5,6,7``, or ``--seed``), for each contact law (the default laws without friction; Coulomb friction
with the sphere mu_s = 0.27 calibrated for a platelet mu_p of 0.2 on the plugin backend,
benchmarks/results/friction_realisations.md):

1. pre-compressed isotropically to a mean stress of 0.5 kPa (compress-iso, stress control);
2. a periodic oedometer: stages 1, 2, 4, 8, 16 kPa loading, 8, 4, 2 kPa unloading, each held to
   equilibrium (the z edge servoed on the virial P_zz, x and y fixed; K0 = (P_xx + P_yy) /
   2 P_zz); K0_NC, K0 against OCR and its exponent m (K0 = K0_NC OCR^m);
3. sheared at constant normal stress 16 kPa from the 16 kPa stage's end state (its peak), at
   a shear rate planned for an inertial number of 0.01, to a shear strain of 0.4 (or 90 % of
   the tilt limit): phi'_peak = atan(max tau / sigma_n), phi'_cs (the mean ratio over the last
   quarter of the strain).

Then K0_NC beside Jaky's 1 - sin(phi'_cs) (and 1 - sin(phi'_peak)), m beside sin(phi'_cs),
and the published numbers (Bandera et al. 2024; Mesri and Hayat 1993; Mayne and Kulhawy 1982);
with several seeds, each of them over the seeds per law: mean, standard deviation (n - 1) and
the per-seed values. The walled oedometer of the same platelets (a `walls` box) runs beside
them for the first seed only; ``--no-walled`` leaves it out and keeps the walled section of
the previous results file, marked as such. ``--rate-check`` runs the first seed's periodic
oedometer again with its rate check (each stage alone at 0.5 and 0.98 x its rates), per law;
without it the previous file's rate-check section is kept the same way.

    python benchmarks/k0_friction.py --out /tmp/k0-friction
    python benchmarks/k0_friction.py --out /tmp/k0-seeds --seeds 5,6,7 --no-walled
    python benchmarks/k0_friction.py --out /tmp/k0-seeds --seeds 5,6,7 --no-walled --rate-check

Finished runs in ``--out`` with the same inputs are kept (the CLI resumes and keeps them).
The "Reading" section of the results file is written by hand and kept across renders.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines, run_clayflow as _run  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "k0_friction.md"
STRESSES = "1,2,4,8,16,8,4,2"
PEAK_STAGE, PEAK_KPA = 4, 16.0
#: the sphere friction calibrated for mu_p = 0.2 (default law, plugin, 5 realisations:
#: 0.2698 +- 0.0009, benchmarks/results/friction_realisations.md)
MU_S = 0.27
CASES = {"frictionless": [],
         "mu_p 0.2": ["--tangential", "coulomb", "--mu-s", f"{MU_S:g}",
                      "--tangential-backend", "plugin"]}
SHEAR_STRAIN = 0.4
SHEAR_INERTIAL = 0.01
RATE = "## The rate check of the periodic oedometer"
WALLED = "## The walled oedometer beside it"
PUBLISHED = "Published, beside (not tuned to):"
KEPT = "Not rerun by this command: kept from the results file of"
READING = "## Reading (written by hand after the run; not produced by the script)\n"


def _json(path: Path) -> dict:
    return json.loads(path.read_text())


def _wall(folder: Path) -> float:
    """The LAMMPS wall time a run folder recorded (s): the same when the run was kept."""
    return sum(_json(folder / "status.json").get("case_wall_s", {}).values())


def _shear_steps(oedo: Path) -> tuple[int, float]:
    """Steps to the shear strain (or 90 % of the tilt limit) at the planned rate, from the
    peak stage's box and the plan's timestep."""
    start = _json(oedo / "deck" / "assembly.json")
    dt = _json(oedo / "statepoint.json")["inputs"]["plan"]["timestep_us"]
    rho = start["total_mass_pg"] / start["solid_volume_um3"]
    rate = SHEAR_INERTIAL * math.sqrt(PEAK_KPA / rho) / start["diameter_um_min_mean_max"][1]
    box = [[float(v) for v in line.split()[:2]] for line in
           (oedo / "raw" / f"stage{PEAK_STAGE}.data").read_text().splitlines()
           if line.endswith(("xlo xhi", "zlo zhi"))]
    lx, lz = box[0][1] - box[0][0], box[1][1] - box[1][0]
    strain = min(SHEAR_STRAIN, 0.9 * 0.5 * lx / lz)
    return 2 * math.ceil(strain / (rate * dt) / 2), strain


def _oedometer(args, laws, tag, name, *extra) -> list[str]:
    """The periodic oedometer of ``tag``'s pre-compressed sample, as a CLI call."""
    return ["assembly", "run", "oedometer", "--from", f"{tag}-iso", "--stresses", STRESSES,
            "--inertial-max", "0.01", "--stage-max-steps", str(args.stage_max_steps),
            "--dump-every", "0", *laws, *extra, "--name", name]


def _rate_check(args, laws, tag, out) -> dict:
    """The periodic oedometer of ``tag`` again with its rate check (clayflow.campaigns.
    rate_check: each stage alone at 0.5 and 0.98 x its rates from the planned run's state)."""
    _run(_oedometer(args, laws, tag, f"{tag}-rc", "--rate-check"), out)
    return _json(out / f"{tag}-rc" / "rate_check.json")


def _rate_lines(checks: dict, seed: int) -> list[str]:
    lines = ["", RATE, "",
             f"Seed {seed}'s periodic oedometer again (the same inputs), each stage then rerun "
             "alone from the planned run's state at the end of the stage before, at 0.5 and at "
             "0.98 x its z-edge rate cap and servo gain, one rank each. Rate effect |e_half - "
             "e_near| / (1 + e_near) (the reruns differ only in the rate); near-rate difference "
             "|e_near - e| / (1 + e) (the restart and 2 % of the rate: the reruns start from "
             "data files, which hold no tangential springs, so with friction they start with "
             "every spring at zero); passed: all three in equilibrium and the rate effect <= "
             "0.005; unresolved: the near-rate difference above 0.005 too.", "",
             "| | stage | target kPa | e | e half rate | e near rate | rate effect | near-rate "
             "difference | K0 | half rate | near rate | verdict |", "|" + "---|" * 12]
    for case, summary in checks.items():
        for r in summary["rows"]:
            k0 = [f"{v:.3f}" if v is not None else "n/a" for v in
                  (r["K0_virial"], r["K0_virial_half_rate"], r["K0_virial_near_rate"])]
            lines.append(f"| {case} | {r['stage']} | {r['target_kPa']:g} | {r['void_ratio']:.4f} "
                         f"| {r['void_ratio_half_rate']:.4f} | {r['void_ratio_near_rate']:.4f} | "
                         f"{r['rate_effect']:.1e} | {r['near_rate_difference']:.1e} | "
                         f"{' | '.join(k0)} | {r['verdict']} |")
    lines.append("")
    for case, summary in checks.items():
        n, failed, unresolved = (len(summary["rows"]), len(summary["failing_stages"]),
                                 len(summary["unresolved_stages"]))
        lines.append(f"- {case}: {n - failed - unresolved} of {n} passed, {unresolved} "
                     f"unresolved, {failed} failed.")
    return lines


def _walled(args, seed, laws, tag, out) -> dict:
    """The same platelets in a `walls` box (side walls give K0): built (seed as the periodic
    sample), settled 3000 steps, pre-compressed at -0.2 /us to a lid stress of 0.5 kPa, then
    the same oedometer stages."""
    build = f"k0w-build-{args.platelets}-{seed}"
    _run(["assembly", "build", "--platelets", str(args.platelets), "--distribution", "fixed",
          "--diameter", "0.2", "--box", "walls", "--aspect", "1,1,2", "--solids-fraction",
          "0.04", "--seed", str(seed), "--name", build], out)
    _run(["assembly", "run", "settle", "--from", build, "--steps", "3000", "--dump-every", "0",
          *laws, "--name", f"{tag}-w-settled"], out)
    _run(["assembly", "run", "compress-1d", "--from", f"{tag}-w-settled", "--strain-rate",
          "-0.2", "--steps", "14000", "--stop-stress", "0.5", "--dump-every", "0", *laws,
          "--name", f"{tag}-w-pre"], out)
    # the walled lid moved at half its cap when these ran (a sample count, fixed since): 0.005
    _run(["assembly", "run", "oedometer", "--from", f"{tag}-w-pre", "--stresses", STRESSES,
                 "--inertial-max", "0.005",
                 "--stage-max-steps", str(args.stage_max_steps), "--dump-every", "0", *laws,
                 "--name", f"{tag}-w-oedo"], out)
    return {"oedo": _json(out / f"{tag}-w-oedo" / "summary.json"),
            "wall_s": _wall(out / f"{tag}-w-oedo")}


def _sin(deg):
    return math.sin(math.radians(deg))


def _periodic(args, seed, laws, out) -> dict:
    """One seed's periodic sample under one law: pre-compressed isotropically, the oedometer,
    the shear from its peak stage; their summaries and LAMMPS wall times."""
    build = f"k0-build-{args.platelets}-{seed}"
    tag = f"k0-{'nf' if not laws else 'mu'}-{args.platelets}-{seed}"
    n = args.iso_steps
    _run(["assembly", "run", "compress-iso", "--from", build, "--control", "stress",
          "--stress-start", "0.5", "--stress-ratio", "1", "--stress-max", "0.5",
          "--stage-steps", str(n), "--steps", str(n), "--max-rate", "0.2",
          "--dump-every", "0", *laws, "--name", f"{tag}-iso"], out)
    _run(_oedometer(args, laws, tag, f"{tag}-oedo"), out)
    steps, strain = _shear_steps(out / f"{tag}-oedo")
    _run(["assembly", "run", "shear", "--from", f"{tag}-oedo", "--start-stage",
          str(PEAK_STAGE), "--control", "normal-stress", "--normal-stress", f"{PEAK_KPA:g}",
          "--inertial-max", f"{SHEAR_INERTIAL:g}", "--gain", f"{1.0 / PEAK_KPA:g}",
          "--max-rate", "0.05", "--steps", str(steps), "--dump-every", "0", *laws,
          "--name", f"{tag}-shear"], out)
    return {"tag": tag, "iso": _json(out / f"{tag}-iso" / "summary.json"),
            "oedo": _json(out / f"{tag}-oedo" / "summary.json"),
            "criterion": _json(out / f"{tag}-oedo" / "statepoint.json")["inputs"],
            "shear": _json(out / f"{tag}-shear" / "summary.json")["shear"], "strain": strain,
            "wall_s": tuple(_wall(out / f"{tag}-{part}") for part in ("iso", "oedo", "shear"))}


def _numbers(r: dict) -> dict:
    """One seed's and law's side-by-side numbers. K0_NC: the mean of the loading stages at 8
    and 16 kPa; m: the oedometer's unloading exponent from the peak (nan without a fit)."""
    stages = {s["stage"]: s for s in r["oedo"]["stages"]}
    k8, k16 = stages[3]["K0_virial"], stages[4]["K0_virial"]
    knc = 0.5 * (k8 + k16)
    sh, fit = r["shear"], r["oedo"]["oedometer"]["unloading_exponent"]
    last = stages[max(stages)]
    sin_cs = _sin(sh["phi_cs_deg"])
    indices = r["oedo"]["oedometer"]
    cc, cs = (indices[k]["index"] if indices[k] else float("nan") for k in ("Cc", "Cs"))
    return {"k8": k8, "k16": k16, "K0_NC": knc, "phi_peak": sh["phi_peak_deg"],
            "phi_cs": sh["phi_cs_deg"], "jaky": 1 - sin_cs, "jaky_peak": 1 - _sin(sh["phi_peak_deg"]),
            "m": fit["exponent"] if fit else float("nan"), "sin_cs": sin_cs,
            "e16": stages[PEAK_STAGE]["void_ratio"], "k_last": last["K0_virial"],
            "Cc": cc, "Cs": cs, "Cc_over_Cs": cc / cs,
            "swelling_strain": cs / (1.0 + stages[PEAK_STAGE]["void_ratio"]),
            "mayne": knc * last["OCR"] ** sin_cs,
            "not_in_equilibrium": [s["stage"] for s in r["oedo"]["stages"] if not s["equilibrium"]]}


#: the summary over the seeds: label, value of one seed's numbers, format
SUMMARY = [("K0_NC (mean of 8 and 16 kPa)", lambda n: n["K0_NC"], ".3f"),
           ("phi'_peak (deg)", lambda n: n["phi_peak"], ".1f"),
           ("phi'_cs (deg)", lambda n: n["phi_cs"], ".1f"),
           ("Jaky 1 - sin(phi'_cs)", lambda n: n["jaky"], ".3f"),
           ("K0_NC - Jaky", lambda n: n["K0_NC"] - n["jaky"], "+.3f"),
           ("m (unloading)", lambda n: n["m"], ".3f"),
           ("sin(phi'_cs)", lambda n: n["sin_cs"], ".3f"),
           ("m - sin(phi'_cs)", lambda n: n["m"] - n["sin_cs"], "+.3f"),
           ("e at 16 kPa", lambda n: n["e16"], ".3f"),
           ("Cc (4-16 kPa)", lambda n: n["Cc"], ".3f"),
           ("Cs (16 -> 2 kPa)", lambda n: n["Cs"], ".3f"),
           ("Cc / Cs", lambda n: n["Cc_over_Cs"], ".2f"),
           ("Cs / (1 + e at 16 kPa)", lambda n: n["swelling_strain"], ".4f")]


def _summary(numbers: dict[int, dict]) -> list[str]:
    """One law's table over the seeds: mean, standard deviation (n - 1; '-' for one seed) and
    each seed's value."""
    seeds = list(numbers)
    lines = ["| | mean | sd | " + " | ".join(f"seed {s}" for s in seeds) + " |",
             "|---|---|---|" + "---|" * len(seeds)]
    for label, value, fmt in SUMMARY:
        xs = [value(numbers[s]) for s in seeds]
        sd = f"{statistics.stdev(xs):{fmt.lstrip('+')}}" if len(xs) > 1 else "-"
        lines.append(f"| {label} | {statistics.fmean(xs):{fmt}} | {sd} | "
                     + " | ".join(f"{x:{fmt}}" for x in xs) + " |")
    off = [f"seed {s}: stages {', '.join(map(str, n['not_in_equilibrium']))}"
           for s, n in numbers.items() if n["not_in_equilibrium"]]
    return lines + ["", "Oedometer stages not in equilibrium: "
                    + ("; ".join(off) if off else "none") + "."]


def _kept(previous: str, title: str, ends: tuple[str, ...]) -> list[str]:
    """The section ``title`` of the previous results file (not rerun by this command), up to
    the first of ``ends`` after it, with a line naming the run it came from; [] when that file
    has none."""
    if title not in previous:
        return []
    rest = previous.split(title, 1)[1]
    for end in ends:
        rest = rest.split(end, 1)[0]
    lines = (title + rest).rstrip("\n").splitlines()
    if not any(line.startswith(KEPT.split(":")[0]) for line in lines):  # older wording too
        head = {line.split(":", 1)[0]: line.split(":", 1)[1].strip() for line in previous.splitlines()
                if line.startswith(("- date:", "- command:"))}
        lines[2:2] = [f"{KEPT} {head.get('- date', '?')} ({head.get('- command', '?')}).", ""]
    return ["", *lines]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/k0-friction"))
    ap.add_argument("--platelets", type=int, default=40)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--seeds", type=lambda text: [int(v) for v in text.split(",")],
                    help="periodic samples, one per seed (e.g. 5,6,7; default: --seed alone); "
                         "the walled oedometer uses the first")
    ap.add_argument("--stage-max-steps", type=int, default=60000)
    ap.add_argument("--iso-steps", type=int, default=30000)
    ap.add_argument("--rate-check", action="store_true",
                    help="the first seed's periodic oedometer again with its rate check, per "
                         "law (without it the previous results file's section is kept, marked)")
    ap.add_argument("--no-walled", action="store_true",
                    help="without the walled oedometer of the same platelets beside it (the "
                         "previous results file's walled section is kept, marked)")
    args = ap.parse_args()
    seeds = args.seeds or [args.seed]
    command = "python benchmarks/k0_friction.py " + " ".join(sys.argv[1:])
    header = machine_lines(command)
    print(command)
    out = args.out
    rows, walls, checks = {case: {} for case in CASES}, {}, {}
    for seed in seeds:
        _run(["assembly", "build", "--platelets", str(args.platelets), "--distribution", "fixed",
              "--diameter", "0.2", "--box", "periodic", "--solids-fraction", "0.04", "--seed",
              str(seed), "--name", f"k0-build-{args.platelets}-{seed}"], out)
        for case, laws in CASES.items():
            rows[case][seed] = _periodic(args, seed, laws, out)
            if args.rate_check and seed == seeds[0]:
                checks[case] = _rate_check(args, laws, rows[case][seed]["tag"], out)
            if not args.no_walled and seed == seeds[0]:
                walls[case] = _walled(args, seed, laws, rows[case][seed]["tag"], out)
    crit = rows["frictionless"][seeds[0]]["criterion"]
    creep = (f", and the z edge stopped (its mean rate over the checks' window below an "
             f"inertial number of {crit['creep_inertial_max']:g})" if "creep_inertial_max" in crit
             else "")
    realisations = (f"{len(seeds)} realisations (seeds {', '.join(map(str, seeds))}), each its own "
                    "sample under both laws" if len(seeds) > 1 else f"One realisation (seed {seeds[0]})")
    lines = ["# K0: frictionless platelets against calibrated friction against Jaky", "",
             *header, "",
             f"Periodic samples: {args.platelets} platelets of D = 0.2 um, "
             "built as a gas (solids fraction 0.04), pre-compressed isotropically to 0.5 kPa "
             f"(stress control, {args.iso_steps} steps, max/rate 0.2 /us), then a periodic "
             f"oedometer (stages {STRESSES} kPa, each to equilibrium or at most "
             f"{args.stage_max_steps} steps: |P_zz - target| < {crit['stress_tolerance']:g} target "
             f"and kinetic ratio < {crit['kinetic_ratio_max']:g}{creep}, at {crit['checks']} "
             "checks in a row; rate caps planned for I <= 0.01), then shear at "
             f"constant normal stress {PEAK_KPA:g} kPa from the {PEAK_KPA:g} kPa stage's end "
             f"state at a rate planned for I = {SHEAR_INERTIAL:g}. The same sample, laws "
             f"differing only in the tangential law: none, or Coulomb mu_s = {MU_S:g} (k_t 20 "
             "nN/um, plugin), the sphere friction calibrated for platelet mu_p = 0.2 "
             "(benchmarks/results/friction_realisations.md; calibrated there on platelets "
             f"with jitter 0.4, the assembly's are 0.8). {realisations}.", ""]
    for seed in seeds:
        for case in CASES:
            r = rows[case][seed]
            lines += [f"## {case}, seed {seed}", "",
                      f"Pre-compressed: void ratio {r['iso']['final_record']['void_ratio']:.3f}, "
                      f"mean stress {r['iso']['final_record']['pressure_kPa']:.3g} kPa. LAMMPS "
                      "wall time (s, each run folder's own, on the shared machine): iso {:.0f}, "
                      "oedometer {:.0f}, shear {:.0f}.".format(*r["wall_s"]), "",
                      "| stage | branch | target kPa | P_zz kPa | e | K0 | OCR | steps | equilibrium "
                      "| I | Z |", "|---|---|---|---|---|---|---|---|---|---|---|"]
            for s in r["oedo"]["stages"]:
                lines.append(f"| {s['stage']} | {s['branch']} | {s['target_kPa']:g} | "
                             f"{s['sigma_v_kPa']:.4g} | {s['void_ratio']:.4f} | {s['K0_virial']:.3f} "
                             f"| {s['OCR']:.3g} | {s['steps']} | {'yes' if s['equilibrium'] else 'NO'} "
                             f"| {s['inertial_number']:.3g} | {s['coordination']:.2f} |")
            sh = r["shear"]
            lines += ["", f"Shear at {PEAK_KPA:g} kPa to gamma = {r['strain']:.3g} (rate "
                      f"{sh['shear_rate_per_us']:.3g} /us, I = {sh['inertial_number']:.3g}, mean "
                      f"sigma_n {sh['normal_stress_mean_kPa']:.3g} kPa): peak tau/sigma_n "
                      f"{sh['peak_stress_ratio']:.3f} at gamma {sh['shear_strain_at_peak_ratio']:.3g}"
                      f", phi'_peak {sh['phi_peak_deg']:.1f} deg; critical state tau/sigma_n "
                      f"{sh['critical_state_stress_ratio']:.3f} +- {sh['critical_state_ratio_sd']:.3f}"
                      f" (gamma {sh['critical_state_strain_range'][0]:.3g} to "
                      f"{sh['critical_state_strain_range'][1]:.3g}), phi'_cs {sh['phi_cs_deg']:.1f} "
                      f"deg ({sh['phi_cs_spread_deg'][0]:.1f} to {sh['phi_cs_spread_deg'][1]:.1f}).",
                      ""]
    numbers = {case: {seed: _numbers(r) for seed, r in by_seed.items()}
               for case, by_seed in rows.items()}
    lines += ["## Side by side", "",
              "K0_NC: the loading stages at 8 and 16 kPa (16x and 32x the isotropic "
              "pre-stress), their mean; m: the slope of log K0 against log OCR on unloading "
              f"from {PEAK_KPA:g} kPa (stages {PEAK_STAGE} to 7, OCR 1 to 8).", "",
              "| | seed | K0 at 8 kPa | K0 at 16 kPa | K0_NC | phi'_peak deg | phi'_cs deg | "
              "Jaky 1 - sin(phi'_cs) | 1 - sin(phi'_peak) | m | sin(phi'_cs) | K0 at OCR 8 | "
              "K0_NC OCR^sin(phi'_cs) at 8 |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, by_seed in numbers.items():
        for seed, n in by_seed.items():
            lines.append(f"| {case} | {seed} | {n['k8']:.3f} | {n['k16']:.3f} | {n['K0_NC']:.3f} | "
                         f"{n['phi_peak']:.1f} | {n['phi_cs']:.1f} | {n['jaky']:.3f} | "
                         f"{n['jaky_peak']:.3f} | {n['m']:.3f} | {n['sin_cs']:.3f} | "
                         f"{n['k_last']:.3f} | {n['mayne']:.3f} |")
    if len(seeds) > 1:
        lines += ["", f"## Over the seeds (N = {len(seeds)}: seeds {', '.join(map(str, seeds))})", "",
                  "Per law: the mean and standard deviation (n - 1) over the realisations, and "
                  "each seed's value (each seed a sample of its own, built, pre-compressed, "
                  "loaded and sheared as above)."]
        for case, by_seed in numbers.items():
            lines += ["", f"### {case} (N = {len(seeds)})", "", *_summary(by_seed)]
    previous = RESULTS.read_text() if RESULTS.exists() else ""
    lines += (_rate_lines(checks, seeds[0]) if checks
              else _kept(previous, RATE, (WALLED, PUBLISHED)))
    if walls:
        lines += ["", WALLED, "",
                  f"The same platelets (seed {seeds[0]}, the first periodic sample's) in a `walls` "
                  "box (aspect 1,1,2, side walls "
                  "give K0 as side-wall stress / lid stress), settled 3000 steps, pre-compressed "
                  "at -0.2 /us to a lid stress of 0.5 kPa, the same stages and defaults "
                  "(lid servo on the lid stress).", "",
                  "| | stage | target kPa | e | K0 walls | K0 virial | OCR | steps | equilibrium |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for case, w in walls.items():
            for st in w["oedo"]["stages"]:
                lines.append(f"| {case} | {st['stage']} | {st['target_kPa']:g} | "
                             f"{st['void_ratio']:.4f} | {st['K0_walls']:.3f} | "
                             f"{st['K0_virial']:.3f} | {st['OCR']:.3g} | {st['steps']} | "
                             f"{'yes' if st['equilibrium'] else 'NO'} |")
        lines += ["", "Walled oedometer LAMMPS wall time (s, the run folders' own): " + ", ".join(
            f"{case} {w['wall_s']:.0f}" for case, w in walls.items()) + "."]
    else:
        lines += _kept(previous, WALLED, (PUBLISHED,))
    lines += ["", PUBLISHED + " frictionless platelets give K0 close to 1 "
              "in 1-D compression (Bandera et al. 2024, 10 000 kaolinite ellipsoids without "
              "friction); with friction K0_NC close to Jaky's 1 - sin(phi') (Mesri and Hayat "
              "1993); K0 rises on unloading as K0_NC OCR^sin(phi') (Mayne and Kulhawy 1982).",
              ""]
    reading = previous.split(READING, 1)[1] if READING in previous else "\nTBD\n"
    RESULTS.write_text("\n".join(lines) + "\n" + READING + reading)
    print(RESULTS.read_text())


if __name__ == "__main__":
    main()
