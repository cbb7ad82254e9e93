"""Locate the files clayflow ships: ``templates/`` and ``potentials/``.

Installed, they are the packages ``clayflow.templates`` and ``clayflow.potentials`` inside
the wheel; in a source checkout (``pyproject.toml`` beside ``clayflow/``) they are the
top-level folders beside ``clayflow/``, also when another checkout is installed editable.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path


def _folder(package: str, checkout_name: str) -> Path:
    checkout = Path(__file__).resolve().parent.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / checkout_name).is_dir():
        # a source checkout imported first on the path (a git worktree beside an editable
        # install of another checkout): its own folders, not the ones the install maps
        return checkout / checkout_name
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
