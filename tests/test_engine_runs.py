"""The in-process engine: resumed runs (``run N upto``) are chunked like plain runs, a run that
ends early is not continued, and the LAMMPS failures of rigid bodies are translated."""

import fcntl
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from clayflow import engine
from clayflow.engine import external
from clayflow.errors import SimulationError
from clayflow.laws import BarrierWellLaw, tabulate, write_table
from clayflow.protocols.pair.table_check import lammps_table_forces

DECK = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
variable e equal elaplong
run 30
fix rec all print 10 "$(step) $(elaplong)" file {out} screen no
{extra}
"""


@pytest.mark.lammps
@pytest.mark.parametrize("extra,expected", [
    ("run 100 upto start 0", "100 100"),  # a resumed run: up to step 100, counted from 0
    ("run 100 upto", "100 70"),
    ("fix stop all halt 10 v_e > 45 error continue\nrun 200", "80 50"),  # ended early
])
def test_chunked_runs_end_where_lmp_would(tmp_path, extra, expected):
    deck = tmp_path / "in.lmp"
    deck.write_text(DECK.format(extra=extra, out=tmp_path / "end.txt"))
    chunks = []
    engine.run_deck(deck, {}, tmp_path / "log.lammps", chunk_steps=20,
                    on_chunk=lambda p: chunks.append(p.step))
    assert (tmp_path / "end.txt").read_text().strip().splitlines()[-1] == expected
    assert len(chunks) >= 3  # it was chunked


def test_lammps_failures_of_rigid_bodies_are_translated():
    for message, words in [
        ("ERROR on proc 0: Rigid body atoms 586 592 missing on proc 0 at step 0", "ghost cutoff"),
        ("ERROR: Non-numeric atom coords - simulation unstable", "blew up"),
        ("ERROR: Particle on or inside fix wall surface", "wall_epsilon"),
        ("ERROR: Rigid fixes must come before any box changing fix", "order"),
    ]:
        error = engine.translate_error(message)
        assert isinstance(error, SimulationError) and words in str(error), message


# ---------------------------------------------------------------- run_lmp: child processes

#: the small LJ system of DECK, run (practically) for ever, announcing that it started
ENDLESS_DECK = (DECK.split("variable e equal")[0].replace("0 3 0 3 0 3", "0 4 0 4 0 4")
                + 'print "running" file running.txt\nrun 1000000000\n')


def _endless_deck(folder):
    deck = folder / "in.endless.lmp"
    deck.write_text(ENDLESS_DECK)
    return deck


def _record_children(monkeypatch):
    """The processes run_lmp starts, in a list (its Popen, recorded)."""
    started = []

    class Recording(subprocess.Popen):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            started.append(self)

    monkeypatch.setattr(external.subprocess, "Popen", Recording)
    return started


def _live_processes_with(text: str) -> list[int]:
    """Pids of the live (not zombie) processes whose command line holds ``text``."""
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if text in cmdline and stat[stat.rindex(")") + 2] != "Z":
            found.append(int(entry.name))
    return found


def _deck(folder):
    deck = folder / "in.lmp"
    deck.write_text(DECK.format(extra="", out=folder / "end.txt"))
    return deck


def test_a_missing_mpirun_is_a_simulation_error_naming_it(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"  # a Python with no mpirun beside it, and none on PATH
    bin_dir.mkdir()
    monkeypatch.setattr(sys, "executable", str(bin_dir / "python"))
    monkeypatch.setenv("PATH", str(bin_dir))
    started = _record_children(monkeypatch)
    with pytest.raises(SimulationError, match="mpirun") as info:
        engine.run_lmp(_deck(tmp_path), cwd=tmp_path, nprocs=2)
    assert "pip install 'lammps[mpi]'" in info.value.fix and "MPICH" in info.value.fix
    assert not started


def test_a_missing_lmp_is_a_simulation_error_naming_it(tmp_path, monkeypatch):
    monkeypatch.setattr(external, "_lmp_command", lambda: (str(tmp_path / "no" / "lmp"), {}))
    with pytest.raises(SimulationError, match="cannot start .*lmp") as info:
        engine.run_lmp(_deck(tmp_path), cwd=tmp_path)
    assert "pip install 'lammps[mpi]'" in info.value.fix


@pytest.mark.lammps
@pytest.mark.parametrize("nprocs", [1, 2])
def test_a_timeout_stops_the_run_and_leaves_no_process_alive(tmp_path, monkeypatch, nprocs):
    started = _record_children(monkeypatch)
    deck = _endless_deck(tmp_path)
    begin = time.monotonic()
    with pytest.raises(SimulationError, match=r"timeout_s = 1\.5 s") as info:
        engine.run_lmp(deck, cwd=tmp_path, nprocs=nprocs, log_file=tmp_path / "log.lammps",
                       timeout_s=1.5)
    assert time.monotonic() - begin < 4.5  # stopped by SIGTERM, not after the 5 s grace
    assert info.value.run_dir == tmp_path.resolve() and info.value.fix
    assert (tmp_path / "running.txt").is_file()  # it was stopped while running
    (child,) = started
    with pytest.raises(ProcessLookupError):  # its process group is gone ...
        os.killpg(child.pid, 0)
    assert _live_processes_with(str(deck)) == []  # ... and so is every rank (own sessions)


@pytest.mark.lammps
@pytest.mark.parametrize("keep", [True, False])
def test_the_run_folder_lock_stays_held_while_the_child_lives(tmp_path, monkeypatch, keep):
    started = _record_children(monkeypatch)
    lock_file = tmp_path / ".lock"
    fd = os.open(lock_file, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    ended = []

    def run():
        try:
            engine.run_lmp(_endless_deck(tmp_path), cwd=tmp_path, timeout_s=2.0,
                           keep_fds=(fd,) if keep else ())
        except SimulationError as exc:
            ended.append(exc)

    thread = threading.Thread(target=run)
    thread.start()
    try:
        deadline = time.monotonic() + 2.0
        while not started and time.monotonic() < deadline:
            time.sleep(0.01)
        assert started and started[0].poll() is None
        os.close(fd)  # the caller lets go: only a copy in the child can hold the lock now
        probe = os.open(lock_file, os.O_RDWR)
        try:
            if keep:
                with pytest.raises(BlockingIOError):
                    fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)
                assert started[0].poll() is None  # checked while the child lived
            else:
                fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)
                fcntl.flock(probe, fcntl.LOCK_UN)
        finally:
            os.close(probe)
    finally:
        thread.join(15)
    assert ended and "timeout_s" in str(ended[0])
    probe = os.open(lock_file, os.O_RDWR)  # the child is gone, and with it the lock
    try:
        fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)
    finally:
        os.close(probe)


# ---------------------------------------------------------------- LAMMPS's own table forces

@pytest.mark.lammps
def test_lammps_table_forces_follow_the_default_law(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    law = BarrierWellLaw()
    table = tabulate(law, 0.02, 2000)
    path = write_table(table, tmp_path / "law.table")
    r = np.linspace(table.r_min_um, table.cutoff_um, 4 * table.n_points + 1)[1:-1]
    forces = lammps_table_forces(table, path, r)
    assert forces.shape == r.shape
    err = np.abs(forces - law.force(r)).max() / np.abs(table.force_nN).max()
    assert err < 1e-3, f"LAMMPS's table forces deviate by {err:.2e} of max |F|"
    assert list((tmp_path / "tmp").iterdir()) == []  # its temporary folder is gone
