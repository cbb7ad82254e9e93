"""The paper study on tiny scenes: every part runs, verdicts are computed, not assumed."""

import json

import pytest

from clayflow.campaigns.study import arrangement_protocols, quick_protocols, reproduce

pytestmark = pytest.mark.lammps


def test_arrangements_differ_only_in_arrangement(small_protocol):
    arrangements = arrangement_protocols(small_protocol())
    assert list(arrangements) == ["lattice", "jitter-0.4", "jitter-0.8", "poisson-disk"]
    assert [p.small.jitter for p in arrangements.values()] == [0.0, 0.4, 0.8, 0.4]
    assert [p.small.arrangement for p in arrangements.values()][-1] == "poisson-disk"
    assert len({(p.small.seed, p.big.seed, p.n_steps) for p in arrangements.values()}) == 1


def test_reproduce_runs_approach_and_shear_in_worker_processes(small_protocol, tmp_path):
    _, shear = quick_protocols()
    summary = reproduce(tmp_path / "study", approach=small_protocol(rotations=(0.0, 30.0, 60.0)),
                        shear=shear, arrangements=(("lattice", "jitter", 0.0),
                                                   ("jitter-0.8", "jitter", 0.8)),
                        with_methods=False, jobs=2)
    verdict = summary["approach"]["verdicts"]["jitter-0.8"]
    ratios = verdict["spread_ratio_lattice_over_jittered"]
    assert verdict["reproduced"] == all(r is not None and r > 2.0 for r in ratios.values())
    assert summary["shear"]["backends"] == ["granular", "plugin"]
    for calibration in summary["shear"]["calibration"].values():
        assert calibration["converged"] and abs(calibration["mu_p"] - 0.2) <= 0.005
    # the same first guess on both backends (the anchor at mu_s = 0 is shared): the plugin
    # adds the barrier's friction
    rows = summary["shear"]["equal_mu_s"]
    assert rows and all(row["mu_s"] > 0 for row in rows)
    assert all(row["plugin_intercept_nN"] > row["granular_intercept_nN"] for row in rows)
    anchors = [c["iterates"][0] for c in summary["shear"]["calibration"].values()]
    assert [a["mu_s"] for a in anchors] == [0.0, 0.0]
    assert anchors[0]["mu_p"] == anchors[1]["mu_p"]  # the same deck, no tangential law
    none = summary["shear"]["envelopes"]["no tangential law (jittered)"]
    assert none["mu_p"] == anchors[0]["mu_p"]
    on_disk = json.loads((tmp_path / "study" / "summary.json").read_text())
    assert on_disk["approach"]["verdicts"]["jitter-0.8"]["reproduced"] == verdict["reproduced"]
    report = (tmp_path / "study" / "report.md").read_text()
    assert "| lattice | zero-force separation (um)" in report and "mu_p" in report
    assert "| granular: mu_p | granular: strength at zero load (nN) | plugin: mu_p |" in report
    for name in ("fig5", "fig6b", "fig8b", "fig8c"):
        assert (tmp_path / "study" / "figures" / f"{name}.png").stat().st_size > 10_000
        assert f"figures/{name}.png" in report


def test_study_workers_end_with_a_killed_parent(tmp_path):
    """A study killed with -9 leaves no pool worker running on (one did, and wrote into the
    rerun's folders): the workers get SIGTERM when their parent dies."""
    import os
    import signal
    import subprocess
    import sys
    import time

    code = ("import multiprocessing, sys, time\n"
            "from concurrent.futures import ProcessPoolExecutor\n"
            "from clayflow.protocols.runner import worker_process_init\n"
            "pool = ProcessPoolExecutor(1, initializer=worker_process_init,\n"
            "                           mp_context=multiprocessing.get_context('spawn'))\n"
            "print(pool.submit(__import__('os').getpid).result(), flush=True)\n"
            "pool.submit(time.sleep, 60)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    worker = int(parent.stdout.readline())
    os.kill(worker, 0)  # alive
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{worker}/stat") as handle:
                if handle.read().split(")")[-1].split()[0] == "Z":
                    break  # ended, not yet reaped
        except FileNotFoundError:
            break
        time.sleep(0.05)
    else:
        os.kill(worker, signal.SIGKILL)
        raise AssertionError("the pool worker outlived its killed parent")


def test_the_campaign_progress_line_counts_cases_and_estimates_the_rest():
    import io

    from clayflow.campaigns.progress import HEARTBEAT_S, CampaignProgress

    out = io.StringIO()
    progress = CampaignProgress("study", {"a": 4, "b": 4}, stream=out)
    progress.report("a", "[1/4] rot_000.0: done (1.0 s)")
    progress.report("a", "[2/4] rot_015.0: step 200/400  h = 0.01 um")  # not a case end
    progress.report("b", "load_+000.000: already complete, kept")
    assert "[a] [1/4] rot_000.0: done" in out.getvalue()  # not a terminal: lines go through
    assert progress.line().startswith("[study] tasks 0/2, cases 2/8")
    assert "ETA" in progress.line()
    progress.last -= HEARTBEAT_S + 1  # quiet for longer than the heartbeat
    progress.show()
    assert out.getvalue().rstrip().splitlines()[-1].startswith("[study] tasks 0/2, cases 2/8")
    progress.task_done("a")  # a finished task counts all its cases, estimated or not
    assert progress.line().startswith("[study] tasks 1/2, cases 5/8")
