"""``clayflow runs``: the run folders under a runs folder, and what differs between two."""

from __future__ import annotations

from pathlib import Path

from clayflow.errors import ParameterError
from clayflow.present.index import diff_lines, index_lines
from clayflow.store import STATES
from clayflow.store.index import diff_inputs, list_runs, read_entry


def cmd_runs(args) -> None:
    entries = [e for e in list_runs(args.runs_dir, args.depth)
               if (args.kind is None or e.kind == args.kind)
               and (args.state is None or e.state == args.state)]
    print("\n".join(index_lines(entries)))


def cmd_runs_diff(args) -> None:
    a, b = (read_entry(_folder(args.runs_dir, name), args.runs_dir) for name in (args.a, args.b))
    print("\n".join(diff_lines(a, b, diff_inputs(a, b))))


def _folder(runs_dir, name: str) -> Path:
    path = Path(name) if Path(name).is_dir() else Path(runs_dir) / name
    if not (path / "statepoint.json").is_file():
        raise ParameterError("run", name, f"a run folder (a path, or a name in {runs_dir})")
    return path


def add_commands(sub) -> None:
    """``clayflow runs`` and ``clayflow runs diff A B``."""
    p = sub.add_parser("runs", help="list the run folders (kind, state, inputs, results, cost)")
    p.add_argument("--runs-dir", default="runs", help="folder holding the run folders")
    p.add_argument("--kind", default=None,
                   help="only this protocol or campaign kind (e.g. approach, assembly-settle, "
                        "calibrate-normal)")
    p.add_argument("--state", choices=(*STATES, "stale"), default=None,
                   help="only folders in this state (stale: said running, nobody holds it)")
    p.add_argument("--depth", type=int, default=1,
                   help="folder levels to look into (2: also the runs inside a study or a "
                        "calibration)")
    p.set_defaults(func=cmd_runs)
    runs_sub = p.add_subparsers(dest="runs_command")
    q = runs_sub.add_parser("diff", help="what differs between two runs' inputs")
    q.add_argument("a", help="a run folder (path, or name in --runs-dir)")
    q.add_argument("b", help="another run folder")
    q.set_defaults(func=cmd_runs_diff)
