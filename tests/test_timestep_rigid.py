"""The sphere-pair bound of the assembly timestep on rigid platelets (issue 14): a single pair
moves a platelet's effective mass, M / 5, not one sphere's. Plans only (no LAMMPS)."""

import math

import numpy as np
import pytest

from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.geometry.platelet import lattice_face_density
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.timestep import rigid_pair_mass_ratio
from clayflow.scenes.assembly import AssemblySpec


@pytest.mark.parametrize("spacing", [0.025, 0.03875])
@pytest.mark.parametrize("diameter", [0.15, 0.3])
@pytest.mark.parametrize("arrangement", ["jitter", "poisson-disk"])
def test_the_mass_ratio_never_exceeds_a_built_platelets_spheres_over_five(spacing, diameter,
                                                                           arrangement):
    spec = PlateletSpec(diameter_um=diameter, spacing_um=spacing, arrangement=arrangement, seed=3)
    n = build_platelet(spec).n_spheres
    ratio = rigid_pair_mass_ratio(diameter, lattice_face_density(spacing))
    assert 0.25 * n / 5 < ratio <= n / 5  # a lower bound on M / 5 (the rim left out)


def test_the_default_law_keeps_its_sheet_step_and_its_record():
    protocol = SettleProtocol(source=AssemblySpec(n_platelets=12, distribution="fixed",
                                                  diameters_um=(0.2,), solids_fraction=0.02),
                              n_steps=100)
    record = protocol.plan.timestep
    assert record["set_by"].startswith("sheet")
    assert "pair_mass_ratio" not in record  # kept run folders keep their statepoint ids
