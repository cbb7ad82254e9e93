"""The run index: kinds, states (a dead run is stale, a live one names its pid), filters, key
inputs and headlines, the diff of two runs' inputs, and the command's exit codes."""

import subprocess
import sys

from clayflow.present.index import diff_lines, index_lines
from clayflow.store import RunFolder, write_json
from clayflow.store.index import diff_inputs, list_runs, lock_holder

SHEAR = {"protocol": "shear", "loads_nN": [0.0, 1.0, 2.0], "direction_deg": 0.0,
         "tangential": {"face-face": {"kind": "coulomb", "mu_s": 0.2}}}


def _runs(root):
    with RunFolder.open(root / "done", SHEAR) as folder:
        folder.record_case_time("load_+000.000", 2.5)
        folder.record_case_time("load_+001.000", 1.5)
        folder.set_status("complete", ["load_+000.000", "load_+001.000"])
        write_json(folder.path / "summary.json", {"envelope": {"mu_p": 0.2113, "intercept_nN": 4.0}})
    with RunFolder.open(root / "died", {**SHEAR, "direction_deg": 30.0}) as folder:
        folder.set_status("running", [])  # its process ended without saying so
    (root / "not-a-run").mkdir()
    with RunFolder.open(root / "study", {"campaign": "reproduce", "paper": False}, subfolders=False):
        pass
    nested = RunFolder.open(root / "study" / "inner", {"protocol": "approach", "control": "load"})
    nested.set_status("running", [])
    return nested  # still open: its lock is held by this process


def test_the_index_lists_kinds_states_inputs_and_results(tmp_path):
    live = _runs(tmp_path)
    try:
        top = {e.name: e for e in list_runs(tmp_path)}
        assert set(top) == {"done", "died", "study"}
        assert top["done"].state == "complete" and top["done"].lammps_s == 4.0
        assert top["died"].state == "stale" and top["died"].pid is None
        assert top["study"].kind == "reproduce" and top["study"].lammps_s is None
        deep = {e.name: e for e in list_runs(tmp_path, depth=2)}
        assert deep["study/inner"].state == "running"
        assert deep["study/inner"].pid == lock_holder(tmp_path / "study" / "inner") > 0
        lines = index_lines(list(deep.values()))
        done = next(line for line in lines if line.startswith("done "))
        assert "mu_p 0.2113" in done and "loads nN=3 (0, 1, 2)" in done and "4.0 s" in done
        assert "running (pid" in next(line for line in lines if line.startswith("study/inner"))
    finally:
        live.close()
    assert lock_holder(tmp_path / "study" / "inner") is None  # closed: free again


def test_two_runs_differ_in_what_was_given(tmp_path):
    _runs(tmp_path).close()
    runs = {e.name: e for e in list_runs(tmp_path)}
    differences = diff_inputs(runs["done"], runs["died"])
    assert differences == [("direction_deg", 0.0, 30.0)]
    assert diff_lines(runs["done"], runs["done"], []) == ["done and done have the same inputs"]


def test_the_runs_command_filters_and_refuses_what_is_not_a_run(tmp_path):
    _runs(tmp_path).close()

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "clayflow.cli", "runs", "--runs-dir",
                               str(tmp_path), *args], capture_output=True, text=True)

    stale = cli("--state", "stale")
    assert stale.returncode == 0 and stale.stdout.split()[0] == "died"
    assert cli("--kind", "reproduce").stdout.startswith("study ")
    diff = cli("diff", "done", "died")
    assert diff.returncode == 0 and "direction_deg" in diff.stdout
    wrong = cli("diff", "done", "not-a-run")
    assert wrong.returncode == 2 and "not-a-run" in wrong.stderr and "Traceback" not in wrong.stderr
