"""Read the ``forces.dat`` files that the decks' ``fix print`` / ``print`` write."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clayflow.errors import AnalysisError


def read_forces_dat(path) -> dict[str, np.ndarray]:
    """Columns of a ``forces.dat`` written by the deck's ``fix print`` (units in the names)."""
    path = Path(path)
    try:
        with path.open() as handle:
            header = handle.readline().lstrip("#").split()
        data = np.loadtxt(path, comments="#", ndmin=2)
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"cannot read {path}: {exc}") from exc
    if data.size == 0:
        raise AnalysisError(f"{path} holds no samples: the rotation did not start")
    return {name: data[:, i] for i, name in enumerate(header)}
