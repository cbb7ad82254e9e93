"""Building an assembly: the data file and a standalone deck, checked by LAMMPS with ``run 0``.

The deck reads the assembly with one ``fix rigid/small molecule`` body per platelet and the
per-type-pair tables, evaluates it once (``run 0``): LAMMPS reports the number of bodies and
their extent, the record holds the pair energy (zero when no two platelets start within the
law's cutoff, the default), and ``raw/final.data`` is the state that the other assembly
protocols start from (``source=<this run folder>``).
"""

from __future__ import annotations

from dataclasses import dataclass

from clayflow.errors import ParameterError
from clayflow.scenes.assembly import AssemblySpec
from clayflow.protocols.assembly.base import AssemblyProtocol


@dataclass(frozen=True)
class BuildAssembly(AssemblyProtocol):
    """Build ``source`` (an AssemblySpec) and check it in LAMMPS (lengths um).

    Loop order of ``run``: build the assembly (random sequential addition), write the deck,
    run it in-process (``run 0``), analyse (fabric, contacts) into the run folder.

    >>> BuildAssembly(source=AssemblySpec(n_platelets=3, diameters_um=(0.2,),
    ...                                   distribution="fixed")).kind
    'assembly-build'
    """

    n_steps: int = 0

    kind = "assembly-build"
    drag = "none"
    density_scale_refused = "a build runs no dynamics (run 0); scale the stages after it"

    @property
    def title(self) -> str:
        s = self.start.summary
        return (f"{s['n_platelets']} platelets ({s['n_spheres']} spheres), {s['boundary']} box, "
                f"solids fraction {s['solids_fraction']:.4g}: checked with run 0")

    @property
    def walls(self) -> str:
        return "none"

    def check_parameters(self) -> None:
        if not isinstance(self.source, AssemblySpec):
            raise ParameterError("source", str(self.source), "an AssemblySpec (a build starts "
                                 "from a spec; the other protocols start from run folders)")
        if self.n_steps != 0:
            raise ParameterError("n_steps", self.n_steps, "0 (a build only evaluates the assembly)")
