"""The deck-writing commands of README.md and docs/, and a manifest of the decks they write.

Each README/docs command that runs LAMMPS is written here in its deck-only form (``clayflow
deck ...`` or ``--deck-only``) with the same options, so the decks it would run can be compared
byte for byte with ``decks.json`` (the manifest written by ``python deck_commands.py``).
The compiled plugin (``deck/plugin/``: the library and its build record) is left out: it is a
build product of this machine.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import sys
from pathlib import Path

MANIFEST = Path(__file__).with_name("decks.json")

#: name -> command-line arguments (run from a scratch folder with ``runs/`` inside it)
COMMANDS = {
    "approach-default": ["deck", "approach", "--out", "runs/approach-default"],
    "approach-jit": ["deck", "approach", "--rotations", "0,30,60", "--out", "runs/jit"],
    "approach-library": ["deck", "approach", "--arrangement", "poisson-disk", "--law",
                         "fig5b-face-face", "--out", "runs/library"],
    "approach-edge-face": ["deck", "approach", "--interaction", "edge-face", "--offsets",
                           "0,0.006", "--rotations", "0,90", "--out", "runs/edge-face"],
    "approach-edge-edge": ["deck", "approach", "--interaction", "edge-edge", "--rotations",
                           "0,90", "--out", "runs/edge-edge"],
    "approach-dynamic": ["deck", "approach", "--method", "dynamic", "--out", "runs/dyn"],
    "approach-load": ["deck", "approach", "--lattice", "--control", "load", "--load", "0,40",
                      "--out", "runs/lat"],
    "approach-csv-law": ["deck", "approach", "--law", "deeper-well.csv", "--out",
                         "runs/csvlaw"],
    "approach-cluster": ["deck", "approach", "--out", "runs/cluster"],
    "shear-coulomb": ["deck", "shear", "--tangential", "coulomb", "--kt", "20", "--mu-s", "0.2",
                      "--loads=-10,0,10,20,40", "--direction", "30", "--out", "runs/shear"],
    "shear-granular": ["deck", "shear", "--tangential", "coulomb", "--mu-s", "0.2",
                       "--tangential-backend", "granular", "--out", "runs/shear-granular"],
    "shear-cluster": ["deck", "shear", "--out", "runs/shear-cluster"],
    "assembly-bed": ["assembly", "build", "--platelets", "200", "--box", "z-walls", "--aspect",
                     "1,1,2", "--name", "bed"],
    "assembly-bed-docs": ["assembly", "build", "--platelets", "200", "--box", "z-walls",
                          "--aspect", "1,1,2", "--solids-fraction", "0.05", "--name", "bed-docs",
                          "--deck-only"],
    "assembly-cube": ["assembly", "build", "--platelets", "200", "--box", "periodic", "--name",
                      "cube"],
    "assembly-settle": ["assembly", "run", "settle", "--from", "bed", "--name", "settled",
                        "--deck-only"],
    "assembly-compress-1d": ["assembly", "run", "compress-1d", "--from", "bed", "--strain-rate",
                             "-0.035", "--stop-stress", "30", "--name", "oedo", "--deck-only"],
    "assembly-compress-iso": ["assembly", "run", "compress-iso", "--from", "cube", "--control",
                              "stress", "--stress-start", "0.5", "--name", "iso", "--deck-only"],
    "assembly-shear": ["assembly", "run", "shear", "--from", "cube", "--name", "sample-shear",
                       "--deck-only"],
    "assembly-nve": ["assembly", "run", "nve", "--from", "cube", "--name", "nve", "--deck-only"],
    "assembly-oedometer": ["assembly", "run", "oedometer", "--from", "bed", "--stresses",
                           "1,2,5,10,5,2,5,10,20", "--name", "oedometer", "--deck-only"],
}


def deck_folder(scratch: Path, args: list[str]) -> Path:
    """The run folder a command of COMMANDS writes."""
    if "--out" in args:
        return scratch / args[args.index("--out") + 1]
    return scratch / "runs" / args[args.index("--name") + 1]


def manifest(deck: Path) -> dict:
    """SHA-256 of every file under a deck folder (relative path -> hex), deck/plugin/ left out."""
    return {str(p.relative_to(deck)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(deck.rglob("*"))
            if p.is_file() and p.relative_to(deck).parts[0] != "plugin"}


def write_decks(scratch: Path, names=None) -> dict:
    """Run the commands (all, or ``names``) in ``scratch``; return name -> deck manifest."""
    import os

    from clayflow.cli.main import main

    import shutil

    examples = Path(__file__).resolve().parents[2] / "runs" / "examples"
    scratch = Path(scratch)
    (scratch / "runs").mkdir(parents=True, exist_ok=True)
    shutil.copy(examples / "deeper-well.csv", scratch)  # the law's path is in its table header
    out = {}
    old = Path.cwd()
    os.chdir(scratch)
    try:
        for name, args in COMMANDS.items():
            if names is not None and name not in names:
                continue
            with contextlib.redirect_stdout(io.StringIO()):
                code = main(args)
            if code != 0:
                raise RuntimeError(f"{name}: clayflow {' '.join(args)} exited {code}")
            out[name] = manifest(deck_folder(scratch, args) / "deck")
    finally:
        os.chdir(old)
    return out


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        decks = write_decks(Path(tmp))
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else MANIFEST
    target.write_text(json.dumps(decks, indent=1, sort_keys=True) + "\n")
    print(f"{target}: {sum(len(v) for v in decks.values())} files in {len(decks)} decks")
