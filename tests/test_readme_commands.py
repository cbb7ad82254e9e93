"""The README's picture and run-index commands run as written (outputs sent to a scratch
folder; the run folders they read are made small first). The deck-writing commands are in
test_golden_decks.py."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _commands(prefix: str) -> list[list[str]]:
    lines = [line.split("#")[0].strip() for line in README.read_text().splitlines()]
    return [shlex.split(line)[1:] for line in lines if re.match(rf"clayflow {prefix}\b", line)]


def _cli(args, cwd):
    return subprocess.run([sys.executable, "-m", "clayflow.cli", *args], cwd=cwd,
                          capture_output=True, text=True)


@pytest.mark.lammps
def test_the_readme_picture_and_runs_commands_run(tmp_path):
    setup = [["assembly", "build", "--platelets", "12", "--diameter", "0.2", "--distribution",
              "fixed", "--box", "periodic", "--solids-fraction", "0.04", "--name", "cube"],
             ["deck", "approach", "--rotations", "0", "--out", "runs/jit"],
             ["deck", "approach", "--rotations", "0", "--method", "dynamic", "--out", "runs/dyn"]]
    for args in setup:
        assert _cli(args, tmp_path).returncode == 0
    pictures, runs = _commands("picture"), _commands("runs")
    assert len(pictures) == 4 and len(runs) == 3
    for args in pictures:
        args = [a.replace("docs/images/", "") for a in args]
        result = _cli(args, tmp_path)
        assert result.returncode == 0, (args, result.stderr)
        out = tmp_path / args[args.index("--out") + 1]
        assert out.stat().st_size > 10_000 and out.with_suffix(".svg").exists()
    for args in runs:
        result = _cli(args, tmp_path)
        assert result.returncode == 0, (args, result.stderr)
    listing = _cli(["runs"], tmp_path).stdout
    assert all(name in listing for name in ("cube", "jit", "dyn"))
    assert "method" in _cli(["runs", "diff", "jit", "dyn"], tmp_path).stdout
