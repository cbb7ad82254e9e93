"""Platelet realisations: the same two-platelet protocol with other seeds.

Every platelet of an assembly is a new realisation of its arrangement, so calibrations sample
realisations as well as rotations and offsets. Realisation k of a protocol has both platelets'
seeds moved on by k x :data:`SEED_STRIDE`; realisation 0 is the protocol itself.
"""

from __future__ import annotations

from dataclasses import replace

#: realisation k has the seeds of the base protocol plus k * SEED_STRIDE (both platelets)
SEED_STRIDE = 1000


def realisation(base, index: int):
    """``base`` (any protocol with ``big`` and ``small`` platelet specs) with both platelets'
    seeds moved on by ``index`` x SEED_STRIDE.

    >>> from clayflow.protocols.pair.approach import ApproachProtocol
    >>> p = realisation(ApproachProtocol(), 2)
    >>> p.big.seed, p.small.seed
    (2001, 2002)
    """
    step = index * SEED_STRIDE
    return replace(base, big=replace(base.big, seed=base.big.seed + step),
                   small=replace(base.small, seed=base.small.seed + step))
