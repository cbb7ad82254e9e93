"""The sphere-pair bound of the assembly timestep on rigid platelets (issue 14): a single pair
moves a platelet's effective mass, M / 5, not one sphere's. Plans only (no LAMMPS)."""

import math

import numpy as np
import pytest

from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.geometry.platelet import lattice_face_density
from clayflow.laws import TabulatedLaw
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


def steep_law():
    """A coarse law's shape: a soft core ending in a steep step (3000 nN/um) at 0.044 um."""
    r = np.linspace(0.02, 0.064, 2201)
    force = np.where(r < 0.044, 0.42 + 20 * (0.044 - r), 0.42 - 3000 * (r - 0.044))
    return TabulatedLaw(r_um=tuple(r), force_nN=tuple(np.clip(force, 0, None)))


def test_a_steep_pair_sets_the_step_through_the_platelet_mass_not_the_sphere_mass():
    spacing = 0.0375
    protocol = SettleProtocol(source=AssemblySpec(
        n_platelets=12, distribution="fixed", diameters_um=(0.2,), solids_fraction=0.02,
        boundary="walls", platelet=PlateletSpec(diameter_um=0.2, spacing_um=spacing,
                                                arrangement="poisson-disk")),
        law=steep_law(), n_steps=100, table_points=4000)
    record = protocol.plan.timestep
    ratio = rigid_pair_mass_ratio(0.2, lattice_face_density(spacing))
    assert record["set_by"].startswith("sphere pair")
    assert record["pair_mass_ratio"] == pytest.approx(ratio)
    assert record["pair_stiffness_nN_per_um"] > 2000  # the raw |dF/dr| of the step
    expected = 2 / math.sqrt(2 * record["pair_stiffness_nN_per_um"] / ratio
                             / record["sphere_mass_pg"])
    assert record["critical_timestep_us"] == pytest.approx(expected, rel=1e-9)
    # against the free-sphere bound: sqrt(ratio) longer
    free = 2 / math.sqrt(2 * record["pair_stiffness_nN_per_um"] / record["sphere_mass_pg"])
    assert record["critical_timestep_us"] / free == pytest.approx(math.sqrt(ratio), rel=1e-9)


def test_the_default_law_keeps_its_sheet_step_and_its_record():
    protocol = SettleProtocol(source=AssemblySpec(n_platelets=12, distribution="fixed",
                                                  diameters_um=(0.2,), solids_fraction=0.02),
                              n_steps=100)
    record = protocol.plan.timestep
    assert record["set_by"].startswith("sheet")
    assert "pair_mass_ratio" not in record  # kept run folders keep their statepoint ids
