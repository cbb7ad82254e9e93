"""Read the CSV files users give for laws and targets: a header row, numeric columns."""

from __future__ import annotations

import csv
from pathlib import Path

from clayflow.errors import LawError


def read_columns(path, required: tuple, what: str, optional: tuple = ()) -> dict[str, list[float]]:
    """The ``required`` columns (and any ``optional`` ones present) of a CSV file as floats.

    Every problem is a :class:`LawError` naming the file: unreadable, no header with the
    required columns, a value that is not a number. Spaces around names and values are
    ignored (``h_um, force_nN`` is the same header as ``h_um,force_nN``).
    """
    path = Path(path)
    try:
        with path.open(newline="") as handle:
            rows = [{(k or "").strip(): v for k, v in row.items()}
                    for row in csv.DictReader(handle, skipinitialspace=True)]
    except OSError as exc:
        raise LawError(f"cannot read {what} CSV {path}: {exc.strerror}") from exc
    if not rows or not set(required) <= set(rows[0]):
        raise LawError(f"{path} needs a header with columns {' and '.join(required)}"
                       + (f" (and optionally {', '.join(optional)})" if optional else ""))
    names = list(required) + [name for name in optional if name in rows[0]]
    try:
        return {name: [float(row[name]) for row in rows] for name in names}
    except ValueError as exc:
        raise LawError(f"{path}: a value is not a number ({exc})") from exc
