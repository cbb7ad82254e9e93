"""Protocol kinds: the class that writes and runs the deck, and the analysis of its outputs.

The runner, ``clayflow analyze`` and the study look protocols up here by the ``kind`` their
run folders record, so a new protocol is one entry (see :mod:`clayflow.protocols.base` for
the contract it meets).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..errors import RunFolderError


@dataclass(frozen=True)
class ProtocolKind:
    """One protocol kind: its class and ``analyse(run_dir, figures=True)``."""

    protocol: type
    analyse: Callable


def protocol_kinds() -> dict[str, ProtocolKind]:
    """Every registered protocol kind by name."""
    from ..analysis import analyse_approach, analyse_shear
    from .approach import ApproachProtocol
    from .shear import ShearProtocol

    return {"approach": ProtocolKind(ApproachProtocol, analyse_approach),
            "shear": ProtocolKind(ShearProtocol, analyse_shear)}


def lookup(kind: str) -> ProtocolKind:
    """The registered protocol kind ``kind``; :class:`RunFolderError` for an unknown one."""
    kinds = protocol_kinds()
    if kind not in kinds:
        raise RunFolderError(f"unknown protocol kind {kind!r} (known: {', '.join(sorted(kinds))})")
    return kinds[kind]
