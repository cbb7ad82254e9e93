"""Edge repeatability map: how much edge-face and coplanar edge-edge curves differ between cases.

    nice .venv/bin/python benchmarks/edge_repeatability.py [--out /tmp/edge_repeatability] [--quick]

A case is a rotation x offset x realisation (platelet seeds + k x 1000, as the friction
realisations). Every case is a LAMMPS static scan of the default scene (D = 2 and 1 um,
l = 0.025 um, Poisson disks) with a fixed sphere law: the library's calibrated laws
(``dlvo-face-face``, ``dlvo-edge-face``, ``shape-edge-edge``). Per separation h, over the
cases: max - min and standard deviation, relative to max |target| outside the contact branch
(h from 2 % of the range above the target's zero-force separation, as the calibration's
error), the standard error of the mean, and the cases needed for two standard errors of the
mean to lie within 1 % (edge-face) or 3 % (edge-edge) at every h. Split-half error: the mean
of the first half of the realisations against the second half's, what a calibration fitted to
one half shows on the other.

What carries the spread is measured with a direct sum over the sphere pairs of each case
(numpy, the same laws, checked against the LAMMPS total) at the h where the spread peaks: the
force split by which driven spheres carry it (the facing rim's two corner spheres, the rest of
the facing rim, everything else), and the lateral footprint of the law there (the radius
around a rim sphere within which the fixed platelet's spheres carry half its force, against
the spacing). Designs (``clayflow.geometry.rim``): the default rim, the rim's corner spheres
kept on their sites, and rims 2, 4 and 8 times denser; the cheapest design per tolerance is
the one whose N cases cost the fewest LAMMPS seconds (within 10 % of that, the one with the
fewest spheres). Writes
``benchmarks/results/edge_repeatability.md`` and ``.png``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from machine import machine_lines  # noqa: E402
from clayflow.campaigns.calibrate.seeds import SEED_STRIDE  # noqa: E402
from clayflow.geometry import PlateletSpec, build_platelet  # noqa: E402
from clayflow.laws.curves import scan_separations  # noqa: E402
from clayflow.laws.library import load  # noqa: E402
from clayflow.laws.targets import PlateletTarget  # noqa: E402
from clayflow.protocols.pair.approach import ApproachProtocol  # noqa: E402
from clayflow.protocols.runner import run as run_protocol  # noqa: E402
from clayflow.resources import potentials_dir  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
ZERO_BAND = 0.02  # as the calibration: the error starts this fraction of the range above zero force
TOLERANCE = {"edge-face": 0.01, "edge-edge": 0.03}


@dataclass(frozen=True)
class Design:
    """A platelet design: changes to both PlateletSpecs (the rim laws follow the rim density)."""

    name: str
    changes: tuple = ()

    @property
    def folder(self) -> str:
        return self.name.replace(", ", "-").replace(" ", "")

    @property
    def rim_per_spacing(self) -> int:
        return dict(self.changes).get("rim_spheres_per_spacing", 1)

    def spec(self, diameter_um: float, seed: int) -> PlateletSpec:
        return PlateletSpec(diameter_um, seed=seed, arrangement="poisson-disk", spacing_um=0.025,
                            **dict(self.changes))


DESIGNS = (Design("default"),
           Design("corners", (("fixed_rim_corners", True),)),
           *(Design(f"corners, rim x{k}", (("fixed_rim_corners", True), ("rim_spheres_per_spacing", k)))
             for k in (2, 4, 8)))


def laws(design: Design) -> dict:
    """The library laws; a rim k times denser takes the edge-face law / k and the edge-edge law
    / k^2 (the continuum rule: the same platelet curve from k times as many rim spheres)."""
    from clayflow.laws.scaled import ScaledLaw

    k = design.rim_per_spacing
    ef, ee = load("dlvo-edge-face"), load("shape-edge-edge")
    return {"law": load("dlvo-face-face"),
            "edge_face_law": ef if k == 1 else ScaledLaw(ef, 1.0 / k),
            "edge_edge_law": ee if k == 1 else ScaledLaw(ee, 1.0 / k ** 2)}


def cases(interaction: str, quick: bool) -> dict:
    """Rotations, offsets and realisations of the map."""
    if interaction == "edge-face":
        rotations = (0.0, 60.0, 120.0) if quick else tuple(15.0 * k for k in range(12))
        return {"rotations_deg": rotations, "offsets_um": (0.0, 0.0125),
                "realisations": 2 if quick else 4}
    offsets = (0.0, 0.006, 0.012) if quick else tuple(round(0.003 * k, 4) for k in range(8))
    return {"rotations_deg": (0.0,), "offsets_um": offsets, "realisations": 2 if quick else 4}


def target(interaction: str) -> PlateletTarget:
    name = {"edge-face": "dlvo-edge-face", "edge-edge": "shape-edge-edge"}[interaction]
    return PlateletTarget.from_csv(potentials_dir() / f"{name}.target.csv", interaction)


def protocol(interaction, design: Design, realisation: int, plan: dict, separations) -> ApproachProtocol:
    step = realisation * SEED_STRIDE
    return ApproachProtocol(big=design.spec(2.0, 1 + step), small=design.spec(1.0, 2 + step),
                            interaction=interaction, rotations_deg=plan["rotations_deg"],
                            offsets_um=plan["offsets_um"], method="static",
                            separations_um=tuple(separations), **laws(design))


def measure(interaction: str, design: Design, quick: bool, out: Path) -> dict:
    """Run every case of one design; per-h statistics, costs and the case forces."""
    wanted = target(interaction)
    h_dense = np.linspace(0.0, wanted.range_um, 2000)
    scan = np.sort(scan_separations(h_dense, wanted.force(h_dense), wanted.range_um, 0.0, 120))
    plan = cases(interaction, quick)
    forces, realisation_of, walls = [], [], []
    for r in range(plan["realisations"]):
        p = protocol(interaction, design, r, plan, scan)
        started = time.perf_counter()
        result = run_protocol(p, out / interaction / design.folder / f"r{r}", overwrite=True,
                              progress=lambda line: None, figures=False)
        walls.append((time.perf_counter() - started) / len(p.case_tags()))
        for rows in result.analysis.curves.values():
            order = np.argsort([row["separation_um"] for row in rows])
            forces.append(np.array([rows[i]["normal_force_nN"] for i in order]))
            realisation_of.append(r)
    h = np.sort([row["separation_um"] for row in next(iter(result.analysis.curves.values()))])
    forces, realisation_of = np.array(forces), np.array(realisation_of)
    beyond = h >= wanted.zero_force_um() + ZERO_BAND * float(np.ptp(h))
    scale = float(np.abs(wanted.force(h[beyond])).max())
    n = forces.shape[0]
    sd = forces.std(axis=0, ddof=1) / scale
    half = realisation_of < plan["realisations"] / 2
    split = np.abs(forces[half].mean(axis=0) - forces[~half].mean(axis=0)) / scale
    # alternate rotations (edge-face) or offsets (edge-edge): the calibration's held-out cases
    # lie between its fitted ones
    per_realisation = len(plan["rotations_deg"]) * len(plan["offsets_um"])
    index = np.arange(n) % per_realisation
    alternate = (index // len(plan["offsets_um"]) if len(plan["rotations_deg"]) > 1 else index) % 2 == 0
    between = np.abs(forces[alternate].mean(axis=0) - forces[~alternate].mean(axis=0)) / scale
    means = np.array([forces[realisation_of == r].mean(axis=0) for r in range(plan["realisations"])])
    tol = TOLERANCE[interaction]
    first = protocol(interaction, design, 0, plan, scan)
    return {"interaction": interaction, "design": design, "h": h, "beyond": beyond,
            "scale": scale, "forces": forces, "n_cases": n, "plan": plan, "sd": sd,
            "spread": np.ptp(forces, axis=0) / scale,
            "mean_error": np.abs(forces.mean(axis=0) - wanted.force(h)) / scale,
            "sd_max": float(sd[beyond].max()), "h_worst": float(h[beyond][np.argmax(sd[beyond])]),
            "spread_max": float((np.ptp(forces, axis=0) / scale)[beyond].max()),
            "sem_max": float(sd[beyond].max() / math.sqrt(n)),
            "split_half": float(split[beyond].max()),
            "split_between": float(between[beyond].max()),
            "realisation_sd": float((means.std(axis=0, ddof=1) / scale)[beyond].max()),
            "n_needed": int(math.ceil((2.0 * float(sd[beyond].max()) / tol) ** 2)),
            "seconds_per_case": float(np.median(walls)),
            "spheres": (build_platelet(first.small).n_spheres, build_platelet(first.big).n_spheres),
            "pairs": pairs_at(first, float(h[beyond][np.argmax(sd[beyond])]))}


def pairs_at(p: ApproachProtocol, h_um: float) -> int:
    """Sphere pairs within the longest cutoff in the first case at separation h."""
    from scipy.spatial import cKDTree

    scene = p.scene(p.rotations_deg[0], p.offsets_um[0], h_um)
    return int(cKDTree(scene.small_xyz).count_neighbors(cKDTree(scene.big_xyz), p.max_cutoff_um))


def carriers(m: dict) -> dict:
    """Direct-sum split of each case's force at the worst h by the driven spheres carrying it:
    sd across cases of each part (of max |target|) and the largest |direct - LAMMPS|."""
    from scipy.spatial import cKDTree

    plan, design, interaction = m["plan"], m["design"], m["interaction"]
    i_h = int(np.flatnonzero(m["h"] == m["h_worst"])[0])
    parts, lammps_gap, k = [], 0.0, 0
    for r in range(plan["realisations"]):
        p = protocol(interaction, design, r, plan, m["h"])
        pair_law = {(1, 1): p.law, (1, 2): p.edge_face_law, (2, 1): p.edge_face_law,
                    (2, 2): p.edge_edge_law}
        for rotation in plan["rotations_deg"]:
            for offset in plan["offsets_um"]:
                scene = p.scene(rotation, offset, m["h_worst"])
                small = scene.small
                facing = facing_rim(scene)
                corner = facing & corner_of_row(scene, facing)
                tree = cKDTree(scene.big_xyz)
                near = cKDTree(scene.small_xyz).query_ball_tree(tree, p.max_cutoff_um)
                i = np.repeat(np.arange(small.n_spheres), [len(x) for x in near])
                j = np.concatenate([np.asarray(x, int) for x in near])
                d = scene.small_xyz[i] - scene.big_xyz[j]
                r_ij = np.linalg.norm(d, axis=1)
                fx = np.zeros(r_ij.size)
                for (a, b), law in pair_law.items():
                    pick = (small.types[i] == a) & (scene.big.types[j] == b)
                    fx[pick] = law.force(r_ij[pick]) * d[pick, 0] / r_ij[pick]
                groups = (corner, facing & ~corner, ~facing)
                parts.append([fx[g[i]].sum() for g in groups])
                lammps_gap = max(lammps_gap, abs(sum(parts[-1]) - m["forces"][k, i_h]))
                k += 1
    parts = np.array(parts) / m["scale"]
    return {"sd": parts.std(axis=0, ddof=1), "mean": parts.mean(axis=0),
            "lammps_gap": lammps_gap / m["scale"]}


def facing_rim(scene) -> np.ndarray:
    """The driven platelet's rim spheres whose sites lie on the row facing the fixed one."""
    small = scene.small
    sites_x = scene.small_xyz[:, 0] - (small.uv - small.site_uv)[:, 1 if scene.kind == "edge-face" else 0]
    return small.is_edge & (sites_x < sites_x.min() + 1e-9)


def corner_of_row(scene, facing: np.ndarray) -> np.ndarray:
    """The two ends of the facing row (its corner sites)."""
    along = scene.small.site_uv[:, 0 if scene.kind == "edge-face" else 1]
    ends = np.zeros(facing.size, bool)
    idx = np.flatnonzero(facing)
    ends[idx[np.argmin(along[idx])]] = ends[idx[np.argmax(along[idx])]] = True
    return ends


def footprint(m: dict) -> dict:
    """Lateral radius (um) within which the fixed platelet's spheres carry half of one facing
    sphere's force at the worst h (the continuum sheet for edge-face, a row for edge-edge),
    and the fixed spheres within it."""
    design, interaction = m["design"], m["interaction"]
    law = laws(design)["edge_face_law" if interaction == "edge-face" else "edge_edge_law"]
    spec = design.spec(2.0, 1)
    d = spec.thickness_um + m["h_worst"]
    s = np.linspace(0.0, math.sqrt(max(law.cutoff_um ** 2 - d ** 2, 0.0)), 4000)
    r = np.hypot(d, s)
    # normal force of the spheres at lateral distance s: sheet 2 pi n s ds, row lambda ds
    weight = 2 * math.pi * s if interaction == "edge-face" else np.ones_like(s)
    density = np.cumsum(law.force(r) * d / r * weight)
    rho = float(s[np.argmax(np.abs(density) >= 0.5 * abs(density[-1]))])
    count = (spec.face_density_per_um2 * math.pi * rho ** 2 if interaction == "edge-face"
             else 2 * rho * design.rim_per_spacing / spec.spacing_um)
    # what a continuous rim samples: the fixed spheres in a strip 2 rho50 wide along the facing
    # rim (the driven platelet's side, D/2 + l long)
    rim_length = design.spec(1.0, 2).diameter_um / 2 + spec.spacing_um
    strip = (spec.face_density_per_um2 * 2 * rho * rim_length if interaction == "edge-face"
             else 2 * rho * rim_length * design.rim_per_spacing ** 2 / spec.spacing_um ** 2)
    return {"rho50_um": rho, "spheres_within": count, "strip": strip, "spacing_um": spec.spacing_um}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/edge_repeatability")
    parser.add_argument("--quick", action="store_true", help="fewer cases (a smoke run)")
    args = parser.parse_args()
    command = ".venv/bin/python benchmarks/edge_repeatability.py" + (" --quick" if args.quick else "")
    header = machine_lines(command)
    started = time.perf_counter()
    results = []
    for interaction in ("edge-face", "edge-edge"):
        for design in DESIGNS:
            m = measure(interaction, design, args.quick, Path(args.out))
            m["carriers"], m["footprint"] = carriers(m), footprint(m)
            print(f"{interaction} {design.name}: sd {m['sd_max']:.4f} spread {m['spread_max']:.4f} "
                  f"split-half {m['split_half']:.4f} between {m['split_between']:.4f} "
                  f"realisations {m['realisation_sd']:.4f} N {m['n_needed']} "
                  f"{m['seconds_per_case']:.2f} s/case", flush=True)
            results.append(m)
    write(results, header, time.perf_counter() - started)


def write(results, header, wall) -> None:
    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 4))
    axes = figure.subplots(1, 3)
    for ax, interaction in zip(axes[:2], ("edge-face", "edge-edge")):
        for m in (m for m in results if m["interaction"] == interaction):
            b = m["beyond"]
            ax.plot(m["h"][b], m["sd"][b], label=f"{m['design'].name} (sd)")
            ax.plot(m["h"][b], m["spread"][b], ls=":", color=ax.lines[-1].get_color())
        ax.axhline(TOLERANCE[interaction], color="k", lw=0.6)
        ax.set(title=f"{interaction}: sd (solid), max - min (dotted)", xlabel="separation h (um)",
               ylabel="across cases / max |target|", yscale="log")
        ax.legend(fontsize=7)
    for interaction, marker in (("edge-face", "o"), ("edge-edge", "s")):
        ms = [m for m in results if m["interaction"] == interaction]
        axes[2].plot([m["seconds_per_case"] for m in ms], [m["sd_max"] for m in ms], marker,
                     ls="-", label=interaction)
        for m in ms:
            axes[2].annotate(f"{m['design'].name}: N={m['n_needed']}",
                             (m["seconds_per_case"], m["sd_max"]), fontsize=6)
    axes[2].set(title="sd at the worst h against cost", xlabel="LAMMPS seconds per case",
                ylabel="sd / max |target|", yscale="log")
    axes[2].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(RESULTS / "edge_repeatability.png", dpi=110)

    lines = ["# Edge repeatability map", "", *header, f"- total wall time: {wall:.0f} s", "",
             "Cases = rotations x offsets x realisations (seeds 1, 2 + k x 1000), static scans of "
             "the default scene (D = 2 and 1 um, l = 0.025 um, Poisson disks) with the library's "
             "laws (dlvo-face-face, dlvo-edge-face, shape-edge-edge; a rim k times denser takes "
             "the edge-face law / k and the edge-edge law / k^2). All spreads are relative to max "
             "|target| outside the contact branch and taken from there on (as the calibration's "
             "error). sd: standard deviation across cases at the worst h; SEM = sd / sqrt(cases); "
             "N: cases for 2 SEM <= tolerance (1 % edge-face, 3 % edge-edge) at every h; "
             "split-half: max over h of |mean of realisations 0-1 - mean of 2-3|, what a "
             "calibration fitted to half of these cases would show on the other half; "
             "between: the same for alternate rotations (edge-face) or offsets (edge-edge), all "
             "realisations, the calibration's held-out design; sd of realisation means: how much "
             "the mean over one realisation's cases moves with the seeds.", "",
             "| interaction | design | spheres small / big | pairs at worst h | s per case | cases "
             "| worst h (um) | max - min | sd | SEM | split-half | between | sd of realisation "
             "means | N for tolerance | N cases (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in results:
        lines.append(f"| {m['interaction']} | {m['design'].name} | {m['spheres'][0]} / "
                     f"{m['spheres'][1]} | {m['pairs']} | {m['seconds_per_case']:.2f} | "
                     f"{m['n_cases']} | {m['h_worst']:.5f} | {m['spread_max']:.4f} | "
                     f"{m['sd_max']:.4f} | {m['sem_max']:.4f} | {m['split_half']:.4f} | "
                     f"{m['split_between']:.4f} | {m['realisation_sd']:.4f} | {m['n_needed']} | "
                     f"{m['n_needed'] * m['seconds_per_case']:.0f} |")
    lines.append("")
    for interaction, tol in TOLERANCE.items():
        # the fewest LAMMPS seconds for N cases; within 10 % of that (timing noise on shared
        # cores), the fewest spheres
        ms = [m for m in results if m["interaction"] == interaction]
        cheapest = min(m["n_needed"] * m["seconds_per_case"] for m in ms)
        best = min((m for m in ms if m["n_needed"] * m["seconds_per_case"] <= 1.1 * cheapest),
                   key=lambda m: m["spheres"][0])
        lines.append(f"- cheapest {interaction} model for a mean within {tol:.0%}: "
                     f"**{best['design'].name}**, {best['n_needed']} cases at "
                     f"{best['seconds_per_case']:.2f} s ({best['n_needed'] * best['seconds_per_case']:.0f} "
                     f"LAMMPS seconds; {best['spheres'][0]} spheres in the driven platelet)")
    lines += ["", "## What carries the spread (direct sum at the worst h)", "",
              "sd across cases of each part of the force, of max |target| (mean part in "
              "brackets); footprint: the lateral radius around one facing sphere within which "
              "the fixed spheres carry half its force, how many fixed spheres lie there, and "
              "what the whole facing rim samples: fixed face spheres in the strip 2 rho50 wide "
              "along it (edge-face), or sphere pairs of the two rims within rho50 of each other "
              "(edge-edge).", "",
              "| interaction | design | facing corners | rest of facing rim | all other spheres | "
              "direct sum - LAMMPS | footprint rho50 (um) | spheres within | along the rim | "
              "spacing (um) |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for m in results:
        c, f = m["carriers"], m["footprint"]
        lines.append(f"| {m['interaction']} | {m['design'].name} | "
                     + " | ".join(f"{s:.4f} ({x:+.3f})" for s, x in zip(c["sd"], c["mean"]))
                     + f" | {c['lammps_gap']:.1e} | {f['rho50_um']:.4f} | "
                       f"{f['spheres_within']:.2f} | {f['strip']:.0f} | {f['spacing_um']:g} |")
    lines += ["", "![edge repeatability](edge_repeatability.png)", ""]
    (RESULTS / "edge_repeatability.md").write_text("\n".join(lines))
    print(f"wrote {RESULTS / 'edge_repeatability.md'}")


if __name__ == "__main__":
    main()
