"""Locate the files clayflow ships: ``templates/`` and ``potentials/``.

Installed, they are the packages ``clayflow.templates`` and ``clayflow.potentials`` inside
the wheel; in a plain checkout they are the top-level folders beside ``clayflow/``.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path


def _folder(package: str, checkout_name: str) -> Path:
    # a source checkout (pyproject.toml beside clayflow/) uses its own folders: an editable
    # install of another checkout maps the package names to that one's (a git worktree run
    # with PYTHONPATH would otherwise render the main checkout's templates)
    root = Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and (root / checkout_name).is_dir():
        return root / checkout_name
    try:
        found = Path(str(importlib.resources.files(package)))
        if found.is_dir():
            return found
    except ModuleNotFoundError:
        pass
    return Path(__file__).resolve().parent.parent / checkout_name


def templates_dir() -> Path:
    """Folder of the LAMMPS input templates."""
    return _folder("clayflow.templates", "templates")


def potentials_dir() -> Path:
    """Folder of the shipped pair tables."""
    return _folder("clayflow.potentials", "potentials")
