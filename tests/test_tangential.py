"""Tangential laws on both backends: two spheres against the analytic law, region by region.

The reference is the paper's law on the displacement the spring accumulates along the slide
(TwoSphereCheck.compare). Measured deviations (docs/tangential.md): plugin 5e-9 nN or less
everywhere, granular the same in contact; the tolerances below sit 10-100x above them and far
below any physical effect (the forces are 1e-3..1e-1 nN).
"""

import numpy as np
import pytest

from clayflow.errors import LawError, ParameterError
from clayflow.laws import (BarrierWellLaw, LinearSpringLaw, TabulatedLaw, TangentialLaw,
                           WithoutContactSpring, contact_spring, granular_fit, pair_laws,
                           pair_tangential_laws)
from clayflow.protocols.backend import choose_backend
from clayflow.protocols.pair.two_spheres import TwoSphereCheck
from clayflow.protocols.runner import run as run_protocol

CONTACT, TENSILE, BARRIER = (0.040, 0.042, 0.0435), (0.046, 0.050), (0.060,)
K_T, MU_S, F_S0 = 50.0, 0.3, 0.005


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


def by_distance(check, folder):
    return {r["distance_um"]: r for r in check.compare_all(run_protocol(check, folder, progress=lambda s: None).analysis).values()}


@pytest.mark.lammps
def test_plugin_is_the_paper_law_in_every_region_with_and_without_offset(tmp_path):
    for offset in (0.0, F_S0):
        law = TangentialLaw("coulomb", K_T, MU_S, offset_nN=offset)
        check = TwoSphereCheck(tangential=law, tangential_backend="plugin",
                               distances_um=CONTACT + TENSILE + BARRIER)
        results = by_distance(check, tmp_path / f"offset-{offset}")
        for r, res in results.items():
            assert res["backend"] == "plugin"
            assert res["max_deviation_nN"] < 1e-7, (offset, r, res["max_deviation_nN"])
            assert res["normal_deviation_nN"] < 1e-7  # the table, linearly interpolated
            assert res["out_of_plane_nN"] < 1e-15
            f_n = res["paper_normal_force_nN"]
            expected = offset + MU_S * max(f_n, 0.0)  # each slide ends in slip
            assert res["measured_final_tangential_nN"] == pytest.approx(expected, rel=1e-5, abs=1e-15)
        # where the normal force is tensile: no friction, or exactly F_s0
        for r in TENSILE:
            assert results[r]["paper_normal_force_nN"] < 0
        # the barrier (repulsive, not in contact): mu_s F_N (+ F_s0), granular's blind spot
        assert results[BARRIER[0]]["measured_final_tangential_nN"] > 1e-3


@pytest.mark.lammps
def test_tension_that_lowers_the_limit_is_the_papers_formula_read_literally(tmp_path):
    """tension 'lowers': |F_s| <= max(F_s0 + mu_s F_N, 0). In tension the limit falls below
    F_s0 (and vanishes where mu_s |F_N| > F_s0); in compression both conventions agree."""
    law = TangentialLaw("coulomb", K_T, MU_S, offset_nN=F_S0, tension="lowers")
    check = TwoSphereCheck(tangential=law, tangential_backend="plugin",
                           distances_um=CONTACT + TENSILE + BARRIER)
    results = by_distance(check, tmp_path / "lowers")
    lowered = 0
    for r, res in results.items():
        assert res["max_deviation_nN"] < 1e-7, (r, res["max_deviation_nN"])
        f_n = res["paper_normal_force_nN"]
        expected = max(F_S0 + MU_S * f_n, 0.0)
        assert res["measured_final_tangential_nN"] == pytest.approx(expected, rel=1e-5, abs=1e-15)
        if f_n < 0:
            assert res["measured_final_tangential_nN"] < F_S0  # the 'offset' convention keeps F_s0
            lowered += 1
    assert lowered == len(TENSILE)
    deck = next((tmp_path / "lowers" / "deck").glob("*.lmp")).read_text()
    assert "coulomb-lowers" in deck
    with pytest.raises(ParameterError, match="tension"):
        TangentialLaw("spring", K_T, tension="lowers")
    with pytest.raises(ParameterError, match="tension"):
        TangentialLaw("coulomb", K_T, MU_S, tension="clamp")


@pytest.mark.lammps
def test_plugin_spring_acts_over_the_whole_range_and_none_gives_nothing(tmp_path):
    spring = by_distance(TwoSphereCheck(tangential=TangentialLaw("spring", K_T),
                                        tangential_backend="plugin",
                                        distances_um=(0.042, 0.050, 0.060)), tmp_path / "s")
    for res in spring.values():
        curve = res["curve"]
        np.testing.assert_allclose(curve["tangential_force_nN"], curve["paper_nN"], rtol=0, atol=1e-7)
        assert res["measured_final_tangential_nN"] > 0.099  # k_t * 0.002 um, no limit
        assert res["normal_deviation_nN"] < 1e-7  # no leak into the normal force
    none = by_distance(TwoSphereCheck(tangential=TangentialLaw(), tangential_backend="plugin",
                                      distances_um=(0.041, 0.060)), tmp_path / "n")
    for res in none.values():
        assert abs(res["measured_final_tangential_nN"]) < 1e-15


@pytest.mark.lammps
def test_granular_equals_the_plugin_in_contact_and_misses_the_barrier(tmp_path):
    law = TangentialLaw("coulomb", K_T, MU_S)
    runs = {b: by_distance(TwoSphereCheck(tangential=law, tangential_backend=b,
                                          distances_um=CONTACT + TENSILE + BARRIER), tmp_path / b)
            for b in ("granular", "plugin")}
    for r in CONTACT + TENSILE:
        g, p = runs["granular"][r], runs["plugin"][r]
        assert g["backend"] == "granular"
        deviation = np.abs(np.subtract(g["curve"]["tangential_force_nN"],
                                       p["curve"]["tangential_force_nN"])).max()
        assert deviation < 1e-11, (r, deviation)
        assert abs(g["measured_normal_force_nN"] - p["measured_normal_force_nN"]) < 1e-7
    for r in TENSILE:
        assert abs(runs["granular"][r]["measured_final_tangential_nN"]) < 1e-15
    g, p = runs["granular"][BARRIER[0]], runs["plugin"][BARRIER[0]]
    assert g["measured_final_tangential_nN"] == 0.0
    assert p["measured_final_tangential_nN"] == pytest.approx(MU_S * p["paper_normal_force_nN"], rel=1e-5)


@pytest.mark.lammps
def test_granular_unlimited_spring_acts_only_in_contact(tmp_path):
    results = by_distance(TwoSphereCheck(tangential=TangentialLaw("spring", K_T),
                                         tangential_backend="granular",
                                         distances_um=(0.042, 0.050)), tmp_path)
    inside, outside = results[0.042], results[0.050]
    assert inside["relative_deviation"] < 1e-5
    # granular's mu = 1e7 "spring" leaks slightly into the normal force as the contact turns
    assert 1e-6 < inside["normal_deviation_nN"] < 2e-3 * inside["paper_normal_force_nN"]
    assert outside["measured_final_tangential_nN"] < 1e-15 < outside["paper_final_tangential_nN"]


@pytest.mark.lammps
def test_each_type_pair_gets_its_own_tangential_law(tmp_path):
    laws = {"face-face": TangentialLaw("spring", 30.0),
            "edge-face": TangentialLaw("coulomb", 60.0, 0.2),
            "edge-edge": TangentialLaw("coulomb", 90.0, 0.5, offset_nN=0.01)}
    finals = {}
    for pair in laws:
        check = TwoSphereCheck(tangential=laws["face-face"], edge_face_tangential=laws["edge-face"],
                               edge_edge_tangential=laws["edge-edge"], type_pair=pair,
                               tangential_backend="plugin", distances_um=(0.042,))
        res = next(iter(check.compare_all(run_protocol(check, tmp_path / pair, progress=lambda s: None).analysis).values()))
        assert res["max_deviation_nN"] < 1e-7, pair  # its own law
        finals[pair] = res["measured_final_tangential_nN"]
    assert finals["face-face"] == pytest.approx(30.0 * 0.002, rel=1e-3)
    assert finals["edge-face"] == pytest.approx(0.2 * 0.0458, rel=1e-2)
    assert finals["edge-edge"] == pytest.approx(0.01 + 0.5 * 0.0458, rel=1e-2)
    assert min(abs(a - b) for i, a in enumerate(finals.values())
               for b in list(finals.values())[i + 1:]) > 1e-3  # not one law for all


def test_offset_is_coulomb_only_and_non_negative():
    assert TangentialLaw("coulomb", 10.0, 0.2, offset_nN=0.01).paper_limit(-1.0) == pytest.approx(0.01)
    assert TangentialLaw("coulomb", 10.0, 0.2).paper_limit(-1.0) == 0.0
    with pytest.raises(ParameterError, match="offset_nN"):
        TangentialLaw("spring", 10.0, offset_nN=0.01)
    with pytest.raises(ParameterError, match="offset_nN"):
        TangentialLaw("coulomb", 10.0, 0.2, offset_nN=-0.01)


def test_bad_tangential_laws_are_refused():
    with pytest.raises(ParameterError, match="stiffness"):
        TangentialLaw("spring", -1.0)
    with pytest.raises(ParameterError, match="mu_s"):
        TangentialLaw("coulomb", 10.0, -0.1)
    with pytest.raises(ParameterError, match="kind"):
        TangentialLaw("sticky", 1.0)
    csv_law = TabulatedLaw(r_um=(0.03, 0.04, 0.05, 0.06), force_nN=(1.0, 0.5, -0.1, 0.0))
    with pytest.raises(LawError, match="linear contact spring"):
        contact_spring(csv_law)
    assert contact_spring(LinearSpringLaw(0.045, 7.0)) == (7.0, 0.045)


CSV_LAW = TabulatedLaw(r_um=(0.02, 0.04, 0.05, 0.06, 0.064), force_nN=(1.0, 0.2, -0.1, 0.01, 0.0))


@pytest.mark.parametrize("law,tangential,cannot,misses", [
    (LinearSpringLaw(0.044, 20.0), TangentialLaw("coulomb", 20.0, 0.2), None, 0),
    (BarrierWellLaw(), TangentialLaw("coulomb", 20.0, 0.2), None, 1),  # the barrier's friction
    (BarrierWellLaw(barrier_height_nN=0.0), TangentialLaw("coulomb", 20.0, 0.2), None, 0),
    (BarrierWellLaw(), TangentialLaw("spring", 20.0), None, 2),  # beyond contact; mu = 1e7
    (BarrierWellLaw(), TangentialLaw("coulomb", 20.0, 0.2, offset_nN=0.01), "F_s0", 0),
    (CSV_LAW, TangentialLaw("coulomb", 20.0, 0.2), "linear contact spring", 0),
    (CSV_LAW, TangentialLaw(), None, 0),
])
def test_what_granular_can_express(law, tangential, cannot, misses):
    why, missed = granular_fit(law, tangential)
    assert (why is None) if cannot is None else (cannot in why)
    assert len(missed) == misses, missed


def test_auto_keeps_granular_only_where_it_is_exact():
    exact = choose_backend("auto", pair_laws(LinearSpringLaw(0.044, 20.0)),
                           pair_tangential_laws(TangentialLaw("coulomb", 20.0, 0.2)))
    assert exact.backend == "granular" and "exactly" in exact.reason
    nothing = choose_backend("auto", pair_laws(BarrierWellLaw()), pair_tangential_laws(TangentialLaw()))
    assert nothing.backend == "table"
    barrier = choose_backend("auto", pair_laws(BarrierWellLaw()),
                             pair_tangential_laws(TangentialLaw("coulomb", 20.0, 0.2)))
    assert barrier.backend == "plugin" and "repulsion beyond contact" in barrier.reason
    # only the edge-edge pair has a tangential law that granular misses: the plugin for all
    mixed = choose_backend("auto", pair_laws(LinearSpringLaw(0.044, 20.0)),
                           pair_tangential_laws(TangentialLaw("coulomb", 20.0, 0.2), None,
                                                TangentialLaw("coulomb", 20.0, 0.2, offset_nN=0.01)))
    assert mixed.backend == "plugin" and mixed.reason.startswith("granular cannot express edge-edge")
    with pytest.raises(LawError, match="cannot express"):
        choose_backend("granular", pair_laws(CSV_LAW),
                       pair_tangential_laws(TangentialLaw("coulomb", 20.0, 0.2)))
    with pytest.raises(ParameterError, match="tangential_backend"):
        choose_backend("fast", pair_laws(CSV_LAW), pair_tangential_laws(TangentialLaw()))


@pytest.mark.lammps
def test_plugin_runs_a_csv_law_that_granular_cannot_split(tmp_path):
    law = TangentialLaw("coulomb", K_T, MU_S, offset_nN=F_S0)
    check = TwoSphereCheck(law=CSV_LAW, tangential=law, distances_um=(0.042, 0.055, 0.062))
    assert check.backend.backend == "plugin" and "linear contact spring" in check.backend.reason
    for r, res in by_distance(check, tmp_path).items():
        assert res["max_deviation_nN"] < 1e-7, r
        expected = F_S0 + MU_S * max(res["paper_normal_force_nN"], 0.0)
        assert res["measured_final_tangential_nN"] == pytest.approx(expected, rel=1e-4)
