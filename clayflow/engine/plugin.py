"""The clayflow/table pair style: compiled on first use, cached, copied into decks.

The style (``pair_clayflow_table.cpp``, shipped in this package) gives per type pair the
tabulated normal law and the paper's tangential law over the law's whole range
(docs/tangential.md). It is compiled against the C++ headers of the installed LAMMPS wheel
with the MPICH wheel's ``mpicxx`` driving the system compiler, once per LAMMPS version and
source: the library is cached as ``clayflow_table-lammps<version>-<key>.so`` (key = hash of
source, LAMMPS version and flags) in ``$CLAYFLOW_PLUGIN_CACHE``, else
``$XDG_CACHE_HOME/clayflow/plugins`` (``~/.cache/clayflow/plugins``). Concurrent builds are
safe: each compiles to its own temporary file and renames it atomically.

The compiler is ``$CLAYFLOW_CXX`` when set (and then only that: pointing it at a missing
file simulates a machine without one), else the first of ``$CXX``, ``g++``, ``c++``,
``clang++`` found. Nothing here imports ``lammps``.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.resources
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from clayflow.errors import PluginBuildError
from clayflow.store import atomic_path, write_text

PAIR_STYLE = "clayflow/table"
SOURCE_NAME = "pair_clayflow_table.cpp"
#: environment variables: the one compiler to use; the cache folder
CXX_ENV, CACHE_ENV = "CLAYFLOW_CXX", "CLAYFLOW_PLUGIN_CACHE"
#: the sub-folder of a deck that holds the plugin, its source and build.sh
DECK_FOLDER = "plugin"
_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_INT_DEFINES = ("LAMMPS_SMALLSMALL", "LAMMPS_SMALLBIG", "LAMMPS_BIGBIG")


def plugin_source() -> Path:
    """The shipped C++ source of the pair style."""
    return Path(str(importlib.resources.files("clayflow.engine") / SOURCE_NAME))


def default_cache_dir() -> Path:
    """``$CLAYFLOW_PLUGIN_CACHE``, else ``$XDG_CACHE_HOME/clayflow/plugins``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "clayflow" / "plugins"


def _one_line(text) -> str:
    return " ".join(str(text).split())


def _dist_file(dist: str, suffix: str) -> Path | None:
    """The first installed file of distribution ``dist`` whose path ends with ``suffix``."""
    try:
        files = importlib.metadata.files(dist) or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for entry in files:
        if str(entry).replace("\\", "/").endswith(suffix):
            path = Path(entry.locate()).resolve()
            if path.exists():
                return path
    return None


def lammps_headers() -> dict:
    """Version, release date, header folder and integer-size define of the LAMMPS wheel.

    The wheel ships ``include/lammps/*.h`` (not ``lammpsplugin.h`` nor
    ``fix_neigh_history.h``: the source declares what it needs of them) and names its define
    in ``liblammps.pc``.
    """
    try:
        version = importlib.metadata.version("lammps")
    except importlib.metadata.PackageNotFoundError:
        raise PluginBuildError("the lammps Python package is not installed") from None
    pair_h = _dist_file("lammps", "include/lammps/pair.h")
    if pair_h is None:
        raise PluginBuildError(f"the lammps wheel {version} ships no C++ headers "
                               "(include/lammps/pair.h)")
    define = "LAMMPS_SMALLBIG"
    pc = _dist_file("lammps", "pkgconfig/liblammps.pc")
    if pc is not None:
        for word in pc.read_text(errors="replace").split():
            if word.startswith("-D") and word[2:] in _INT_DEFINES:
                define = word[2:]
    parts = version.split(".")
    date = None
    if len(parts) >= 3 and all(p.isdigit() for p in parts[:3]) and 1 <= int(parts[1]) <= 12:
        date = f"{int(parts[2])} {_MONTHS[int(parts[1]) - 1]} {parts[0]}"
    return {"version": version, "date": date, "include": pair_h.parent, "int_define": define}


def find_compiler() -> str:
    """Path of the C++ compiler (``$CLAYFLOW_CXX`` alone when set); one-line error if none."""
    forced = os.environ.get(CXX_ENV)
    if forced:
        found = shutil.which(forced)
        if not found:
            raise PluginBuildError(f"no C++ compiler found (${CXX_ENV}={forced} is not an "
                                   "executable)")
        return found
    for name in (os.environ.get("CXX"), "g++", "c++", "clang++"):
        if name and shutil.which(name):
            return shutil.which(name)
    raise PluginBuildError("no C++ compiler found (looked for $CXX, g++, c++, clang++)")


def _toolchain() -> tuple[list[str], dict, str]:
    """(compiler command, environment, the compiler's identity for the build record)."""
    cxx = find_compiler()
    env = dict(os.environ)
    mpicxx = _dist_file("mpich", "bin/mpicxx")
    if mpicxx is not None and os.access(mpicxx, os.X_OK):
        env["MPICH_CXX"] = cxx  # the wrapper adds MPICH's include path to the real compiler
        command = [str(mpicxx)]
    else:
        mpi_h = _dist_file("mpich", "include/mpi.h")
        if mpi_h is None:
            raise PluginBuildError("neither the MPICH wheel's mpicxx nor its mpi.h was found")
        command = [cxx, f"-I{mpi_h.parent}"]
    try:
        ident = subprocess.run([cxx, "--version"], capture_output=True, text=True,
                               timeout=60).stdout.splitlines()[0]
    except (OSError, subprocess.SubprocessError, IndexError):
        ident = cxx
    return command, env, ident


def build_plugin(cache_dir=None, force: bool = False, source=None) -> Path:
    """Path of the compiled plugin: built on first use, then taken from the cache.

    A cached build is used without looking for a compiler. No link step: the symbols come from
    the liblammps already loaded when LAMMPS runs ``plugin load``. A JSON file beside the
    library records the command and compile time.
    Raises :class:`PluginBuildError` (one line) when it cannot be built here.
    """
    source = Path(source) if source is not None else plugin_source()
    info = lammps_headers()
    if not source.is_file():
        raise PluginBuildError(f"plugin source {source} is missing")
    flags = ["-std=c++17", "-O2", "-fPIC", "-shared", f"-D{info['int_define']}"]
    key = hashlib.sha256(b"\0".join([source.read_bytes(), info["version"].encode(),
                                     " ".join(flags).encode()])).hexdigest()[:16]
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    target = cache / f"clayflow_table-lammps{info['version']}-{key}.so"
    if target.is_file() and not force:
        return target
    command, env, compiler = _toolchain()
    defines = [f"-I{info['include']}", f'-DCLAYFLOW_PLUGIN_TAG="{key}"']
    if info["date"]:
        defines.append(f'-DCLAYFLOW_LAMMPS_VERSION="{info["date"]}"')
    try:
        cache.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=".tmp", dir=cache)
    except OSError as exc:
        raise PluginBuildError(f"cannot write the plugin cache {cache}: {exc.strerror}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    argv = [*command, *flags, *defines, "-o", str(tmp), str(source)]
    started = time.perf_counter()
    try:
        proc = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=600)
    except (OSError, subprocess.SubprocessError) as exc:
        tmp.unlink(missing_ok=True)
        raise PluginBuildError(f"the compiler could not run: {_one_line(exc)}") from None
    seconds = time.perf_counter() - started
    if proc.returncode != 0 or tmp.stat().st_size == 0:
        tmp.unlink(missing_ok=True)
        errors = [line for line in proc.stderr.splitlines() if "error" in line.lower()]
        first = errors[0] if errors else (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise PluginBuildError(f"compiling {source.name} failed: {_one_line(first)}")
    os.chmod(tmp, 0o755)
    os.replace(tmp, target)  # atomic: a concurrent identical build is simply replaced
    meta = {"lammps": info["version"], "compiler": compiler, "key": key,
            "int_define": info["int_define"], "compile_seconds": round(seconds, 3),
            "command": [*argv[:-3], "-o", str(target), str(source)]}
    # a temporary name per process: two processes may build the same plugin at once
    meta_tmp = target.with_name(f"{target.stem}.json.{os.getpid()}.tmp")
    meta_tmp.write_text(json.dumps(meta, indent=1) + "\n")
    os.replace(meta_tmp, target.with_suffix(".json"))
    return target


def build_record(path: Path) -> dict:
    """What was recorded when the plugin at ``path`` was built (command, compile time)."""
    meta = Path(path).with_suffix(".json")
    try:
        return json.loads(meta.read_text())
    except (OSError, ValueError):
        return {}


_outcomes: dict = {}


def available_plugin() -> Path:
    """The plugin for this LAMMPS, built once per process and settings (compiler, cache).

    The outcome, a path or the :class:`PluginBuildError`, is remembered, so a machine without
    a compiler is probed once per process, not once per run.
    """
    key = (str(default_cache_dir()), os.environ.get(CXX_ENV), os.environ.get("CXX"))
    if key not in _outcomes:
        try:
            _outcomes[key] = build_plugin()
        except PluginBuildError as exc:
            _outcomes[key] = exc
    outcome = _outcomes[key]
    if isinstance(outcome, PluginBuildError):
        raise outcome
    return outcome


_BUILD_SH = """\
#!/bin/sh
# Rebuild the clayflow/table pair style for another LAMMPS (built with its PLUGIN package):
#   LAMMPS_INCLUDE=/path/to/lammps/src sh build.sh     (the folder that holds pair.h)
# then, from the deck folder:  lmp -in in.<kind>.lmp -var plugin plugin/clayflow_table.so
# (MPICXX: your MPI's C++ wrapper; LAMMPS_INT: the integer sizes LAMMPS was built with)
cd "$(dirname "$0")" && ${{MPICXX:-mpicxx}} -std=c++17 -O2 -fPIC -shared -D${{LAMMPS_INT:-{define}}} -I"${{LAMMPS_INCLUDE:?set LAMMPS_INCLUDE to the folder with pair.h}}" -o clayflow_table.so {source}
"""


def install_plugin(deck_dir, plugin: Path) -> str:
    """Copy the plugin, its source, ``build.sh`` and its build record into ``deck/plugin/``.

    The deck then runs on its own (``lmp -in``, ``mpirun -np N lmp -in``) with the LAMMPS
    that built it, and ``build.sh`` rebuilds it for another. Returns the library's file name.
    """
    folder = Path(deck_dir) / DECK_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    plugin = Path(plugin)
    with atomic_path(folder / plugin.name) as tmp:
        shutil.copyfile(plugin, tmp)
        os.chmod(tmp, 0o755)
    with atomic_path(folder / SOURCE_NAME) as tmp:
        shutil.copyfile(plugin_source(), tmp)
    record = build_record(plugin)
    write_text(folder / "build.sh", _BUILD_SH.format(
        define=record.get("int_define", "LAMMPS_SMALLBIG"), source=SOURCE_NAME))
    write_text(folder / "build.json", json.dumps(record, indent=1) + "\n")
    return plugin.name
