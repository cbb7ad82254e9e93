"""K0 of frictionless platelets against calibrated friction against Jaky, on the same sample.

One periodic sample (40 platelets of D = 0.2 um by default, built as a gas at a solids
fraction of 0.04), for each contact law (the default laws without friction; Coulomb friction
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
and the published numbers (Bandera et al. 2024; Mesri and Hayat 1993; Mayne and Kulhawy 1982).

    python benchmarks/k0_friction.py --out /tmp/k0-friction

Finished runs in ``--out`` with the same inputs are kept (the CLI resumes and keeps them).
"""

from __future__ import annotations

import argparse
import json
import math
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


def _walled(args, laws, tag, out) -> dict:
    """The same platelets in a `walls` box (side walls give K0): built (seed as the periodic
    sample), settled 3000 steps, pre-compressed at -0.2 /us to a lid stress of 0.5 kPa, then
    the same oedometer stages."""
    build = f"k0w-build-{args.platelets}-{args.seed}"
    _run(["assembly", "build", "--platelets", str(args.platelets), "--distribution", "fixed",
          "--diameter", "0.2", "--box", "walls", "--aspect", "1,1,2", "--solids-fraction",
          "0.04", "--seed", str(args.seed), "--name", build], out)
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/k0-friction"))
    ap.add_argument("--platelets", type=int, default=40)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--stage-max-steps", type=int, default=60000)
    ap.add_argument("--iso-steps", type=int, default=30000)
    ap.add_argument("--no-walled", action="store_true",
                    help="without the walled oedometer of the same platelets beside it")
    args = ap.parse_args()
    command = "python benchmarks/k0_friction.py " + " ".join(sys.argv[1:])
    header = machine_lines(command)
    print(command)
    out = args.out
    build = f"k0-build-{args.platelets}-{args.seed}"
    _run(["assembly", "build", "--platelets", str(args.platelets), "--distribution", "fixed",
          "--diameter", "0.2", "--box", "periodic", "--solids-fraction", "0.04", "--seed",
          str(args.seed), "--name", build], out)
    rows, walls = {}, {}
    for case, laws in CASES.items():
        tag = f"k0-{'nf' if not laws else 'mu'}-{args.platelets}-{args.seed}"
        n = args.iso_steps
        _run(["assembly", "run", "compress-iso", "--from", build, "--control", "stress",
                      "--stress-start", "0.5", "--stress-ratio", "1", "--stress-max", "0.5",
                      "--stage-steps", str(n), "--steps", str(n), "--max-rate", "0.2",
                      "--dump-every", "0", *laws, "--name", f"{tag}-iso"], out)
        _run(["assembly", "run", "oedometer", "--from", f"{tag}-iso", "--stresses",
                       STRESSES, "--inertial-max", "0.01", "--stage-max-steps", str(args.stage_max_steps),
                       "--dump-every", "0", *laws, "--name", f"{tag}-oedo"], out)
        steps, strain = _shear_steps(out / f"{tag}-oedo")
        _run(["assembly", "run", "shear", "--from", f"{tag}-oedo", "--start-stage",
                        str(PEAK_STAGE), "--control", "normal-stress", "--normal-stress",
                        f"{PEAK_KPA:g}", "--inertial-max", f"{SHEAR_INERTIAL:g}",
                        "--gain", f"{1.0 / PEAK_KPA:g}", "--max-rate", "0.05", "--steps",
                        str(steps), "--dump-every", "0", *laws, "--name", f"{tag}-shear"], out)
        iso = _json(out / f"{tag}-iso" / "summary.json")
        oedo = _json(out / f"{tag}-oedo" / "summary.json")
        shear = _json(out / f"{tag}-shear" / "summary.json")["shear"]
        rows[case] = {"iso": iso, "oedo": oedo, "shear": shear, "strain": strain,
                      "wall_s": tuple(_wall(out / f"{tag}-{part}")
                                      for part in ("iso", "oedo", "shear"))}
        if not args.no_walled:
            walls[case] = _walled(args, laws, tag, out)
    lines = ["# K0: frictionless platelets against calibrated friction against Jaky", "",
             *header, "",
             f"One periodic sample: {args.platelets} platelets of D = 0.2 um (seed {args.seed}), "
             "built as a gas (solids fraction 0.04), pre-compressed isotropically to 0.5 kPa "
             f"(stress control, {args.iso_steps} steps, max/rate 0.2 /us), then a periodic "
             f"oedometer (stages {STRESSES} kPa, each to equilibrium or at most "
             f"{args.stage_max_steps} steps: |P_zz - target| < 0.02 target and kinetic ratio "
             "< 1e-4 at 5 checks in a row; rate caps planned for I <= 0.01), then shear at "
             f"constant normal stress {PEAK_KPA:g} kPa from the {PEAK_KPA:g} kPa stage's end "
             f"state at a rate planned for I = {SHEAR_INERTIAL:g}. The same sample, laws "
             f"differing only in the tangential law: none, or Coulomb mu_s = {MU_S:g} (k_t 20 "
             "nN/um, plugin), the sphere friction calibrated for platelet mu_p = 0.2 "
             "(benchmarks/results/friction_realisations.md; calibrated there on platelets "
             "with jitter 0.4, the assembly's are 0.8). One realisation.", ""]
    for case, r in rows.items():
        stages = r["oedo"]["stages"]
        lines += [f"## {case}", "",
                  f"Pre-compressed: void ratio {r['iso']['final_record']['void_ratio']:.3f}, "
                  f"mean stress {r['iso']['final_record']['pressure_kPa']:.3g} kPa. LAMMPS "
                  "wall time (s, each run folder's own, on the shared machine): iso {:.0f}, "
                  "oedometer {:.0f}, shear {:.0f}.".format(*r["wall_s"]), "",
                  "| stage | branch | target kPa | P_zz kPa | e | K0 | OCR | steps | equilibrium "
                  "| I | Z |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for s in stages:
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
    lines += ["## Side by side", "",
              "K0_NC: the loading stages at 8 and 16 kPa (16x and 32x the isotropic "
              "pre-stress), their mean; m: the slope of log K0 against log OCR on unloading "
              f"from {PEAK_KPA:g} kPa (stages {PEAK_STAGE} to 7, OCR 1 to 8).", "",
              "| | K0 at 8 kPa | K0 at 16 kPa | K0_NC | phi'_peak deg | phi'_cs deg | "
              "Jaky 1 - sin(phi'_cs) | 1 - sin(phi'_peak) | m | sin(phi'_cs) | K0 at OCR 8 | "
              "K0_NC OCR^sin(phi'_cs) at 8 |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for case, r in rows.items():
        stages = {s["stage"]: s for s in r["oedo"]["stages"]}
        k8, k16 = stages[3]["K0_virial"], stages[4]["K0_virial"]
        knc = 0.5 * (k8 + k16)
        sh, fit = r["shear"], r["oedo"]["oedometer"]["unloading_exponent"]
        m = fit["exponent"] if fit else float("nan")
        last = stages[max(stages)]
        lines.append(f"| {case} | {k8:.3f} | {k16:.3f} | {knc:.3f} | {sh['phi_peak_deg']:.1f} | "
                     f"{sh['phi_cs_deg']:.1f} | {1 - _sin(sh['phi_cs_deg']):.3f} | "
                     f"{1 - _sin(sh['phi_peak_deg']):.3f} | {m:.3f} | "
                     f"{_sin(sh['phi_cs_deg']):.3f} | {last['K0_virial']:.3f} | "
                     f"{knc * last['OCR'] ** _sin(sh['phi_cs_deg']):.3f} |")
    if walls:
        lines += ["", "### The walled oedometer beside it", "",
                  "The same platelets (seed as above) in a `walls` box (aspect 1,1,2, side walls "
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
    lines += ["", "Published, beside (not tuned to): frictionless platelets give K0 close to 1 "
              "in 1-D compression (Bandera et al. 2024, 10 000 kaolinite ellipsoids without "
              "friction); with friction K0_NC close to Jaky's 1 - sin(phi') (Mesri and Hayat "
              "1993); K0 rises on unloading as K0_NC OCR^sin(phi') (Mayne and Kulhawy 1982).",
              ""]
    RESULTS.write_text("\n".join(lines) + "\n")
    print(RESULTS.read_text())


if __name__ == "__main__":
    main()
