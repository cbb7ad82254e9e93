"""The tradeoff chart, the repeatability map and the stability map of the default scene.

    .venv/bin/python benchmarks/tradeoff.py [--out /tmp/tradeoff] [--skip-stability]

- tradeoff: every method knob one at a time around the automatic plan, on the default scene at
  an aligned (0 deg) and a misaligned (30 deg) rotation, for the paper's jitter 0.4 and for
  Poisson disks, against the slowest dynamic reference (1/32 of the planned drive velocity,
  0.2 of the critical timestep, whole platelets);
- repeatability: spread of the peak attraction across 12 rotations over arrangement (lattice,
  jitter 0.4, jitter 0.8, Poisson disks) x law width (the default barrier-well law with its
  well and barrier 1, 2 and 3 times wider, clayflow.laws.scaled.widened) x spacing;
- stability: ``clayflow stability`` (timestep x contact stiffness, drive speed, load rate).

Each writes its folder (report.md, points.csv, figures) under benchmarks/results/.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.protocols.pair.approach import ApproachProtocol  # noqa: E402
from clayflow.campaigns.tradeoff.charts import repeatability_map, stability_map, tradeoff_chart  # noqa: E402
from clayflow.campaigns.tradeoff.stability import small_load_scene, small_strain_scenes  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def keep(folder: Path, name: str) -> None:
    """Copy a chart's report, tables and figures (not its run folders) into the results."""
    target = RESULTS / name
    target.mkdir(parents=True, exist_ok=True)
    for path in folder.iterdir():
        if path.suffix in (".md", ".csv", ".png", ".json"):
            shutil.copy(path, target / path.name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/tradeoff")
    parser.add_argument("--skip-stability", action="store_true")
    args = parser.parse_args()
    out = Path(args.out)
    for name, arrangement in (("jitter-0.4", "jitter"), ("poisson-disk", "poisson-disk")):
        base = ApproachProtocol(big=PlateletSpec(2.0, seed=1, arrangement=arrangement),
                                small=PlateletSpec(1.0, seed=2, arrangement=arrangement),
                                rotations_deg=(0.0, 30.0))
        tradeoff_chart(base, out / f"tradeoff-{name}", progress=print)
        keep(out / f"tradeoff-{name}", f"tradeoff-{name}")
    base = ApproachProtocol()
    repeatability_map(base, out / "repeatability", widths=(1.0, 2.0, 3.0),
                      spacings_um=(0.025,), progress=print)
    keep(out / "repeatability", "repeatability")
    if not args.skip_stability:
        stability_map(small_load_scene(), small_strain_scenes(), out / "stability", progress=print)
        keep(out / "stability", "stability")


if __name__ == "__main__":
    main()
