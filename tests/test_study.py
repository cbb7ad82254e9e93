"""The paper study on a tiny scene: every arrangement runs, the verdict is computed, not assumed."""

import json

import pytest

from clayflow.study import arrangement_protocols, reproduce_fig5

pytestmark = pytest.mark.lammps


def test_arrangements_differ_only_in_jitter(small_protocol):
    arrangements = arrangement_protocols(small_protocol(), jitters=(0.0, 0.4, 0.8))
    assert list(arrangements) == ["lattice", "jitter-0.4", "jitter-0.8"]
    assert [p.small.jitter for p in arrangements.values()] == [0.0, 0.4, 0.8]
    assert len({(p.small.seed, p.big.seed, p.n_steps) for p in arrangements.values()}) == 1


def test_reproduce_writes_a_study_report_with_verdicts(small_protocol, tmp_path):
    summary = reproduce_fig5(tmp_path / "study", base=small_protocol(rotations=(0.0, 30.0, 60.0)),
                             jitters=(0.0, 0.8), progress=lambda line: None)
    verdict = summary["verdicts"]["jitter-0.8"]
    ratios = verdict["spread_ratio_lattice_over_jittered"]
    assert verdict["reproduced"] == all(r is not None and r > 2.0 for r in ratios.values())
    on_disk = json.loads((tmp_path / "study" / "summary.json").read_text())
    assert on_disk["verdicts"]["jitter-0.8"]["reproduced"] == verdict["reproduced"]
    report = (tmp_path / "study" / "report.md").read_text()
    assert "| lattice | zero-force separation (um)" in report and "fig5.png" in report
    assert (tmp_path / "study" / "figures" / "fig5.png").stat().st_size > 10_000
