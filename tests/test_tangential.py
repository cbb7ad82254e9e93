"""Tangential laws through pair granular: two spheres against the analytic law."""

import numpy as np
import pytest

from clayflow.errors import LawError, ParameterError
from clayflow.laws import (BarrierWellLaw, LinearSpringLaw, TabulatedLaw, TangentialLaw,
                           WithoutContactSpring, contact_spring)
from clayflow.protocols.two_spheres import TwoSphereCheck

COMPRESSIVE, TENSILE, LONG_RANGE = (0.040, 0.042, 0.0435), (0.046, 0.050), (0.060,)


def test_table_plus_contact_spring_is_the_law():
    law = BarrierWellLaw()
    k, rc = contact_spring(law)
    r = np.linspace(0.02, 0.064, 1001)
    rest = WithoutContactSpring(law)
    np.testing.assert_allclose(rest.force(r) + k * np.clip(rc - r, 0, None), law.force(r),
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(rest.energy(r) + 0.5 * k * np.clip(rc - r, 0, None) ** 2,
                               law.energy(r), rtol=0, atol=1e-15)
    assert np.all(rest.force(r[r < rc]) == 0.0)  # what is left is zero in contact


@pytest.mark.lammps
def test_coulomb_law_is_exact_in_contact_zero_in_tension_missing_at_long_range(tmp_path):
    tangential = TangentialLaw("coulomb", 50.0, 0.3)
    check = TwoSphereCheck(tangential=tangential, distances_um=COMPRESSIVE + TENSILE + LONG_RANGE)
    results = {r["distance_um"]: r for r in check.run(tmp_path).values()}
    for r in COMPRESSIVE:
        res = results[r]
        # the full limit mu_s * F_N is reached, and the spring k_t * s before it
        limit = 0.3 * res["paper_normal_force_nN"]
        assert res["measured_final_tangential_nN"] == pytest.approx(limit, rel=1e-4)
        assert res["relative_deviation"] < 1e-3
        assert res["normal_deviation_nN"] < 1e-9  # granular + table = the normal law
    for r in TENSILE:
        assert abs(results[r]["measured_final_tangential_nN"]) < 1e-15  # zero in tension
    # in the long-range repulsive region the paper's law would act; granular cannot (no contact)
    res = results[LONG_RANGE[0]]
    assert res["paper_final_tangential_nN"] > 1e-4 and res["measured_final_tangential_nN"] == 0.0


@pytest.mark.lammps
def test_unlimited_spring_follows_k_t_times_displacement(tmp_path):
    check = TwoSphereCheck(tangential=TangentialLaw("spring", 50.0), distances_um=(0.042,),
                           travel_um=0.002)
    res = next(iter(check.run(tmp_path).values()))
    curve = res["curve"]
    np.testing.assert_allclose(curve["tangential_force_nN"],
                               50.0 * np.array(curve["tangential_displacement_um"]), rtol=2e-3, atol=1e-6)
    # an unlimited spring leaks slightly into the normal force as the contact turns
    assert res["normal_deviation_nN"] < 2e-3 * res["paper_normal_force_nN"]


@pytest.mark.lammps
def test_no_tangential_law_gives_no_tangential_force(tmp_path):
    results = TwoSphereCheck(tangential=TangentialLaw(), distances_um=(0.041, 0.05)).run(tmp_path)
    for res in results.values():
        assert abs(res["measured_final_tangential_nN"]) < 1e-15


def test_bad_tangential_laws_are_refused():
    with pytest.raises(ParameterError, match="stiffness"):
        TangentialLaw("spring", -1.0)
    with pytest.raises(ParameterError, match="mu_s"):
        TangentialLaw("coulomb", 10.0, -0.1)
    with pytest.raises(ParameterError, match="offset_nN"):
        TangentialLaw("coulomb", 10.0, 0.2, offset_nN=0.01)
    with pytest.raises(ParameterError, match="kind"):
        TangentialLaw("sticky", 1.0)
    csv_law = TabulatedLaw(r_um=(0.03, 0.04, 0.05, 0.06), force_nN=(1.0, 0.5, -0.1, 0.0))
    with pytest.raises(LawError, match="linear contact spring"):
        contact_spring(csv_law)
    assert contact_spring(LinearSpringLaw(0.045, 7.0)) == (7.0, 0.045)
