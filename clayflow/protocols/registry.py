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

    kinds = {"approach": ProtocolKind(ApproachProtocol, analyse_approach),
             "shear": ProtocolKind(ShearProtocol, analyse_shear)}
    kinds.update(assembly_kinds())
    return kinds


def assembly_kinds() -> dict[str, ProtocolKind]:
    """The many-platelet assembly protocols (one analysis for all of them)."""
    from ..analysis.assembly import analyse_assembly
    from .assembly_build import BuildAssembly
    from .assembly_compress import IsotropicCompression, OedometricCompression
    from .assembly_nve import FreeDynamics
    from .assembly_settle import SettleProtocol
    from .assembly_shear import SampleShear

    return {cls.kind: ProtocolKind(cls, analyse_assembly)
            for cls in (BuildAssembly, SettleProtocol, IsotropicCompression,
                        OedometricCompression, SampleShear, FreeDynamics)}


def lookup(kind: str) -> ProtocolKind:
    """The registered protocol kind ``kind``; :class:`RunFolderError` for an unknown one."""
    kinds = protocol_kinds()
    if kind not in kinds:
        raise RunFolderError(f"unknown protocol kind {kind!r} (known: {', '.join(sorted(kinds))})")
    return kinds[kind]
