"""Run folders: name rules, the lock, damaged files, statepoints."""

import json
import subprocess
import sys

import pytest

from clayflow.errors import ParameterError, RunFolderError
from clayflow.store import RunFolder, check_run_name

INPUTS = {"protocol": "approach", "n_steps": 10}


@pytest.mark.parametrize("name", ["../x", "..", "a/b", "/abs", ".hidden", "-flag", "", "a..b"])
def test_run_names_outside_the_runs_folder_are_refused(name):
    with pytest.raises(ParameterError, match="--name"):
        check_run_name(name)


@pytest.mark.parametrize("name", ["jit", "jitter-0.8", "a_b+c=1"])
def test_plain_run_names_are_accepted(name):
    assert check_run_name(name) == name


def test_a_second_process_on_a_locked_folder_is_refused(tmp_path):
    with RunFolder.open(tmp_path / "run", INPUTS, {}) as folder:
        code = ("import sys; from clayflow.store import RunFolder\n"
                "from clayflow.errors import RunFolderError\n"
                f"try: RunFolder.open({str(folder.path)!r}, {INPUTS!r}, {{}})\n"
                "except RunFolderError as e: print(e); sys.exit(7)\n")
        other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert other.returncode == 7, other.stderr
        assert "in use by another process" in other.stdout
    # released: the same process (or another) may open it again
    RunFolder.open(tmp_path / "run", INPUTS, {}).close()


def test_a_damaged_statepoint_is_a_clear_error_not_a_traceback(tmp_path):
    RunFolder.open(tmp_path / "run", INPUTS, {}).close()
    (tmp_path / "run" / "statepoint.json").write_text("{not json")
    with pytest.raises(RunFolderError, match="no readable statepoint"):
        RunFolder.open(tmp_path / "run", INPUTS, {})
    # and the failed open released the lock
    RunFolder.open(tmp_path / "run", INPUTS, {}, overwrite=True).close()


def test_a_damaged_status_is_a_clear_error(tmp_path):
    with RunFolder.open(tmp_path / "run", INPUTS, {}) as folder:
        (folder.path / "status.json").write_text("[")
        with pytest.raises(RunFolderError, match="status.json is unreadable"):
            folder.status


def test_other_inputs_in_the_same_folder_are_refused(tmp_path):
    RunFolder.open(tmp_path / "run", INPUTS, {}).close()
    with pytest.raises(RunFolderError, match="other inputs"):
        RunFolder.open(tmp_path / "run", {**INPUTS, "n_steps": 11}, {})
    saved = json.loads((tmp_path / "run" / "statepoint.json").read_text())
    assert saved["inputs"] == INPUTS
