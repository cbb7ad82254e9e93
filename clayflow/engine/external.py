"""Run a deck with the wheel's ``lmp`` executable, or ``mpirun -np N lmp``.

The child is tied to the caller. It starts in a session (process group) of its own, on Linux
with ``PR_SET_PDEATHSIG = SIGTERM``, so a caller killed with ``kill -9`` still ends it (mpirun
then ends its ranks); a plain ``subprocess.run`` would leave mpirun running, re-parented to
init. On any exception while waiting (Ctrl-C, a SIGTERM the caller turned into an exception,
the timeout) the whole group gets SIGTERM, then SIGKILL after a grace period, and is waited
for before the exception goes on.

The wheel's ``lmp`` console script is a Python wrapper that runs the real binary as a child
of its own: the death signal, which reaches only the direct child, would end the wrapper and
orphan the binary. So the binary is started directly, with the environment the wrapper gives
it (MPICH's library folder on ``LD_LIBRARY_PATH``).
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import importlib.util
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from clayflow.errors import SimulationError
from clayflow.engine.failures import translate_error

#: seconds a process group has between SIGTERM and SIGKILL
TERM_GRACE_S = 5.0

_INSTALL_FIX = "pip install 'lammps[mpi]' (the LAMMPS wheel with MPICH's mpirun) in this environment"


def lmp_executable() -> str:
    """Path of the ``lmp`` console script of the LAMMPS wheel in this environment."""
    candidate = Path(sys.executable).with_name("lmp")
    if candidate.exists():
        return str(candidate)
    found = shutil.which("lmp")
    if not found:
        raise SimulationError("no 'lmp' executable found", fix=_INSTALL_FIX)
    return found


def run_lmp(deck_file: Path, cwd: Path, nprocs: int = 1, variables: dict | None = None,
            log_file: Path | None = None, timeout_s: float | None = None,
            keep_fds: tuple[int, ...] = ()) -> subprocess.CompletedProcess:
    """Run a deck with the ``lmp`` executable (``mpirun -np N`` when nprocs > 1), in ``cwd``.

    Returns the finished process (``returncode``, ``stdout``, ``stderr``). Raises
    :class:`SimulationError` (cause, run folder ``cwd``, fix) when ``lmp`` or ``mpirun`` is
    missing, when LAMMPS fails (with the log's ERROR lines), and when ``timeout_s`` expires
    (the run is then stopped first). Whatever ends the wait, no child outlives this call.

    ``keep_fds``: file descriptors the child inherits (``pass_fds``), e.g. the run folder's
    lock: an ``fcntl.flock`` lock belongs to the open file description, so the folder stays
    locked while any child holding a copy lives, even a child orphaned by a killed caller.
    """
    cwd = Path(cwd).resolve()
    lmp, env = _lmp_command()
    cmd = [lmp, "-nocite", "-in", str(Path(deck_file).resolve()), "-screen", "none"]
    if log_file is not None:
        log_file = Path(log_file).resolve()  # the run starts in cwd: paths from here
        log_file.parent.mkdir(parents=True, exist_ok=True)  # else LAMMPS aborts silently
        cmd += ["-log", str(log_file)]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if nprocs > 1:
        cmd = [_mpirun_executable(nprocs, cwd), "-np", str(nprocs), *cmd]
    if not cwd.is_dir():
        raise SimulationError(f"the run folder {cwd} does not exist", run_dir=cwd,
                              fix="write the deck first (or pass the deck folder as cwd)")
    try:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, env=env, start_new_session=True,
                                pass_fds=tuple(keep_fds), preexec_fn=_death_signal_preexec())
    except FileNotFoundError as exc:
        missing = exc.filename or cmd[0]
        raise SimulationError(f"cannot start {missing}: no such executable", run_dir=cwd,
                              fix=_INSTALL_FIX + (", or install MPICH (mpirun on PATH), or run "
                                                  "with nprocs=1" if nprocs > 1 else "")) from None
    except OSError as exc:
        raise SimulationError(f"cannot start {cmd[0]}: {exc}", run_dir=cwd,
                              fix=_INSTALL_FIX + " and check the file descriptors in keep_fds "
                                  "are open") from None
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        _end_group(proc)
        raise SimulationError(
            f"LAMMPS did not finish within timeout_s = {timeout_s:g} s and was stopped",
            run_dir=cwd, lammps_message="\n".join(_log_errors(log_file)),
            fix="raise timeout_s, or make the run shorter (fewer steps, a smaller scene) "
                "or faster (more ranks)") from None
    except BaseException:  # Ctrl-C, SIGTERM as an exception, ...: end the run, then go on
        _end_group(proc)
        raise
    if proc.returncode != 0:
        tail = (stdout + stderr).strip().splitlines()[-5:]
        raise translate_error("\n".join(_log_errors(log_file) + tail), run_dir=cwd)
    return subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr)


def _lmp_command() -> tuple[str, dict]:
    """The executable to start for ``lmp`` and the environment it runs in."""
    env = dict(os.environ)
    binary = _wheel_binary()
    if binary is None:
        return lmp_executable(), env
    mpi_dir = _mpich_lib_dir()
    if mpi_dir is not None:  # as the wheel's wrapper does
        current = env.get("LD_LIBRARY_PATH", "")
        env["LD_LIBRARY_PATH"] = f"{current}:{mpi_dir}" if current else mpi_dir
    return binary, env


def _wheel_binary() -> str | None:
    """The real ``lmp`` binary inside the LAMMPS wheel, or None (then the console script runs).

    None also where plugins are registered through the ``lammps.plugins`` entry points: only
    the wrapper sets them up.
    """
    if not sys.platform.startswith("linux"):
        return None
    try:
        spec = importlib.util.find_spec("lammps")
        if importlib.metadata.entry_points(group="lammps.plugins"):
            return None
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    binary = Path(list(spec.submodule_search_locations)[0]) / "lmp"
    return str(binary) if binary.is_file() and os.access(binary, os.X_OK) else None


def _mpich_lib_dir() -> str | None:
    """Folder of the MPICH wheel's ``libmpi.so`` (which the wheel's binary needs), or None."""
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for entry in files:
        if "libmpi.so" in entry.name:
            return str(Path(entry.locate()).parent)
    return None


def _mpirun_executable(nprocs: int, cwd: Path) -> str:
    """``mpirun`` beside this Python (the MPICH wheel's), else the one on PATH."""
    beside = Path(sys.executable).with_name("mpirun")
    if beside.exists():
        return str(beside)
    found = shutil.which("mpirun")
    if found:
        return found
    raise SimulationError(
        f"no 'mpirun' found (neither beside {sys.executable} nor on PATH) to run on {nprocs} ranks",
        run_dir=cwd, fix=_INSTALL_FIX + ", or install MPICH (mpirun on PATH), or run with nprocs=1")


def die_with_parent() -> bool:
    """Have the kernel send SIGTERM to this process when its parent dies (Linux
    ``prctl(PR_SET_PDEATHSIG)``); for worker processes, so that a killed parent leaves no
    orphan writing its run folders. Returns whether it took effect."""
    prctl = _prctl()
    return prctl is not None and prctl() == 0


def _prctl():
    """A callable that sets ``PR_SET_PDEATHSIG`` = SIGTERM for the calling process, or None
    off Linux or without a usable libc."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    args = (ctypes.c_int(1), ctypes.c_ulong(int(signal.SIGTERM)),  # PR_SET_PDEATHSIG = 1
            ctypes.c_ulong(0), ctypes.c_ulong(0), ctypes.c_ulong(0))
    return lambda: prctl(*args)


def _death_signal_preexec():
    """A ``preexec_fn`` that has the kernel send SIGTERM to the child when its parent dies.

    The signal follows the death of the parent *thread*: the thread that starts the child
    waits for it here, so the two coincide. None where :func:`_prctl` is.
    """
    prctl = _prctl()
    if prctl is None:
        return None
    parent = os.getpid()

    def preexec():
        prctl()  # should it fail, the child still runs, only without the death signal
        if os.getppid() != parent:  # the parent died before the prctl took effect
            os._exit(1)

    return preexec


def _end_group(proc: subprocess.Popen, grace_s: float = TERM_GRACE_S) -> None:
    """SIGTERM the child's process group, SIGKILL it after ``grace_s``, and wait for it.

    MPICH's mpirun starts its proxy and every rank in sessions of their own, out of reach of
    the group signal: mpirun ends them on SIGTERM (and its proxy on losing mpirun), and
    whichever of the child's descendants is still alive once it is gone gets SIGKILL.
    """
    pgid = proc.pid  # start_new_session: the child leads its own group
    descendants = _descendants(proc.pid)
    try:
        _signal_group(pgid, signal.SIGTERM)
        try:
            proc.communicate(timeout=grace_s)
        except subprocess.TimeoutExpired:
            pass
    finally:  # also when interrupted again while waiting: no more grace
        _signal_group(pgid, signal.SIGKILL)  # the leader, or what it left in its group
        try:
            proc.communicate(timeout=grace_s)
        except subprocess.TimeoutExpired:  # pipes held by a process outside the group
            proc.wait()
        except ValueError:  # pipes already closed by an earlier communicate
            proc.wait()
        _kill_left_over(descendants, grace_s)


def _descendants(pid: int) -> list[tuple[int, str]]:
    """(pid, start time) of every live descendant of ``pid``, from ``/proc`` (Linux; else [])."""
    children: dict[int, list[tuple[int, str]]] = {}
    for entry in Path("/proc").glob("[0-9]*") if sys.platform.startswith("linux") else ():
        fields = _stat_fields(int(entry.name))
        if fields is not None and fields[0] != "Z":
            children.setdefault(int(fields[1]), []).append((int(entry.name), fields[19]))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child[0])
    return found


def _kill_left_over(processes: list[tuple[int, str]], wait_s: float) -> None:
    """SIGKILL those of ``processes`` still alive (the same start time: not a reused pid), and
    wait up to ``wait_s`` for them to be gone (dead, even if not yet reaped)."""
    deadline = time.monotonic() + wait_s
    alive = processes
    while alive:
        alive = [(pid, start) for pid, start in alive
                 if (fields := _stat_fields(pid)) is not None and fields[0] != "Z"
                 and fields[19] == start]
        for pid, _ in alive:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        if not alive or time.monotonic() > deadline:
            return
        time.sleep(0.02)


def _stat_fields(pid: int) -> list[str] | None:
    """The fields of ``/proc/<pid>/stat`` after the command name (state first), or None."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rindex(")") + 2:].split()


def _signal_group(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _log_errors(log_file: Path | None) -> list[str]:
    """The ERROR lines of a log (with ``-screen none`` the message is only there)."""
    try:
        lines = Path(log_file).read_text().splitlines() if log_file is not None else []
    except OSError:
        return []
    return [line for line in lines if line.startswith("ERROR")][-2:]
