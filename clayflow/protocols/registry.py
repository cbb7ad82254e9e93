"""Protocol kinds: the one table of what clayflow can run.

Each kind names its protocol class, its command-line name and group (``clayflow <name>`` for
the two-platelet protocols, ``clayflow assembly run <name>`` for assemblies), the analysis that
turns its raw outputs into a results object (``Analysis(run_dir).run()``) and the presenter that
writes that object's curves, summary, figures and report into the run folder. The runner,
``clayflow analyze``, the CLI's subcommands and the campaigns look kinds up here by the
``kind`` their run folders record, so a new protocol is one entry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from clayflow.analysis.approach import ApproachAnalysis
from clayflow.analysis.assembly import AssemblyAnalysis
from clayflow.analysis.oedometer import OedometerAnalysis
from clayflow.analysis.shear import ShearAnalysis
from clayflow.analysis.two_spheres import TwoSphereAnalysis
from clayflow.errors import RunFolderError
from clayflow.present import runs as presenters
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import IsotropicCompression, OedometricCompression
from clayflow.protocols.assembly.nve import FreeDynamics
from clayflow.protocols.assembly.oedometer import OedometerStages
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.assembly.shear import SampleShear
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.protocols.pair.two_spheres import TwoSphereCheck


@dataclass(frozen=True)
class Kind:
    """One protocol kind (see the module docstring)."""

    protocol: type
    cli_name: str
    group: str  # "pair", "assembly" or "check"
    analysis: type
    present: Callable  # present(analysis, folder, figures=True)

    @property
    def name(self) -> str:
        return self.protocol.kind


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind(ApproachProtocol, "approach", "pair", ApproachAnalysis, presenters.present_approach),
    Kind(ShearProtocol, "shear", "pair", ShearAnalysis, presenters.present_shear),
    Kind(TwoSphereCheck, "tangential-check", "check", TwoSphereAnalysis,
         presenters.present_two_spheres),
    Kind(BuildAssembly, "build", "assembly", AssemblyAnalysis, presenters.present_assembly),
    Kind(SettleProtocol, "settle", "assembly", AssemblyAnalysis, presenters.present_assembly),
    Kind(IsotropicCompression, "compress-iso", "assembly", AssemblyAnalysis,
         presenters.present_assembly),
    Kind(OedometricCompression, "compress-1d", "assembly", AssemblyAnalysis,
         presenters.present_assembly),
    Kind(OedometerStages, "oedometer", "assembly", OedometerAnalysis, presenters.present_oedometer),
    Kind(SampleShear, "shear", "assembly", AssemblyAnalysis, presenters.present_assembly),
    Kind(FreeDynamics, "nve", "assembly", AssemblyAnalysis, presenters.present_assembly),
)}


def lookup(kind: str) -> Kind:
    """The registered kind ``kind``; :class:`RunFolderError` for an unknown one."""
    if kind not in KINDS:
        raise RunFolderError(f"unknown protocol kind {kind!r} (known: {', '.join(sorted(KINDS))})")
    return KINDS[kind]


def group(name: str) -> dict[str, Kind]:
    """The kinds of one group by command-line name, in table order."""
    return {k.cli_name: k for k in KINDS.values() if k.group == name}
