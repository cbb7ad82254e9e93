import math

import numpy as np
import pytest

from clayflow.errors import LawError, ParameterError
from clayflow.geometry import PlateletSpec
from clayflow.laws import (BarrierWellLaw, LinearSpringLaw, TabulatedLaw, check_table,
                           continuum_pressure, make_law, read_table, tabulate, write_table)
from clayflow.protocols.pair.table_check import lammps_table_forces
from clayflow.resources import potentials_dir

LAWS = [BarrierWellLaw(), LinearSpringLaw(),
        TabulatedLaw.from_callable(lambda r: 0.3 * (0.05 - r) * (r < 0.05), 0.02, 0.06)]


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.name)
def test_force_is_minus_the_energy_gradient_and_both_vanish_at_cutoff(law):
    r = np.linspace(0.021, law.cutoff_um - 1e-4, 3001)
    h = 1e-7
    numeric = -(law.energy(r + h) - law.energy(r - h)) / (2 * h)
    scale = np.abs(law.force(r)).max()
    kink = np.zeros_like(r, bool)  # the contact kink: one-sided derivatives differ there
    if hasattr(law, "contact_distance_um"):
        kink = np.abs(r - law.contact_distance_um) < 2 * h
    assert np.abs(numeric - law.force(r))[~kink].max() < 1e-5 * scale
    assert law.energy(law.cutoff_um) == pytest.approx(0.0, abs=1e-15)
    assert law.force(law.cutoff_um + 1e-3) == 0.0


def test_default_law_has_the_paper_shape_and_continuum_zero_at_2nm():
    law = BarrierWellLaw()
    assert law.force(0.041) > 0  # stiff repulsion
    assert law.force(law.well_centre_um) < 0  # attraction at medium range
    assert law.force(law.barrier_centre_um) > 0  # repulsion at large range
    assert law.force(law.cutoff_um + 1e-6) == 0
    # continuum inverse: platelet pressure ~ D*E(D) vanishes at D = t + 0.002
    n = 1.0 / (0.025 ** 2 * math.sqrt(3) / 2)
    d = np.array([0.0419, 0.0420, 0.0421])
    p = continuum_pressure(law, d, n)
    assert p[0] > 0 and abs(p[1]) < 1e-9 and p[2] < 0


def test_table_round_trip_and_checks(tmp_path):
    law = BarrierWellLaw()
    table = tabulate(law, 0.02, 4000)
    check = check_table(law, table, closest_r_um=0.04)
    assert check.consistency_error < 1e-3 and check.interpolation_error < 1e-4
    back = read_table(write_table(table, tmp_path / "t.table"))
    np.testing.assert_allclose(back.force_nN, table.force_nN, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(back.r_um, table.r_um, rtol=1e-11)


def test_check_table_refuses_what_a_run_would_regret():
    law = BarrierWellLaw()
    with pytest.raises(LawError, match="r_min_um"):
        check_table(law, tabulate(law, 0.045), closest_r_um=0.04)
    with pytest.raises(LawError, match="too coarse"):
        check_table(law, tabulate(law, 0.02, 40))
    csv_law = TabulatedLaw(r_um=(0.03, 0.04, 0.05, 0.06), force_nN=(1.0, 0.5, -0.1, 0.0))
    with pytest.raises(LawError, match="NaN"):
        check_table(csv_law, tabulate(csv_law, 0.02, 400))


def test_bad_laws_name_the_parameter(tmp_path):
    with pytest.raises(ParameterError, match="law"):
        make_law("no-such-law")
    with pytest.raises(ParameterError, match="contact_stiffness_nN_per_um"):
        BarrierWellLaw(contact_stiffness_nN_per_um=-1.0)
    with pytest.raises(ParameterError, match="colour"):
        make_law("barrier-well", colour=1.0)
    with pytest.raises(LawError, match="cutoff"):
        TabulatedLaw(r_um=(0.03, 0.04, 0.05, 0.06), force_nN=(1.0, 0.5, -0.1, 0.2))
    bad = tmp_path / "bad.csv"
    bad.write_text("r,f\n0.03,1\n")
    with pytest.raises(LawError, match="r_um and force_nN"):
        TabulatedLaw.from_csv(bad)


def test_csv_law_matches_the_law_it_was_sampled_from(tmp_path):
    law = BarrierWellLaw()
    r = np.linspace(0.02, law.cutoff_um, 2001)
    path = tmp_path / "law.csv"
    path.write_text("r_um,force_nN\n" + "\n".join(f"{a:.15g},{b:.15g}" for a, b in zip(r, law.force(r))))
    csv_law = TabulatedLaw.from_csv(path)
    rr = np.linspace(0.021, 0.063, 97)
    np.testing.assert_allclose(csv_law.force(rr), law.force(rr), atol=2e-4 * 0.56)
    np.testing.assert_allclose(csv_law.energy(rr), law.energy(rr), atol=1e-7)


@pytest.mark.lammps
@pytest.mark.parametrize("law", LAWS[:2], ids=lambda law: law.name)
def test_lammps_pair_write_reproduces_the_analytic_law(tmp_path, law):
    table = tabulate(law, 0.02, 4000)
    path = write_table(table, tmp_path / "law.table")
    r = np.linspace(table.r_min_um, table.cutoff_um, 16001)[1:-1]
    f = lammps_table_forces(table, path, r)
    err = np.abs(f - law.force(r)).max() / np.abs(table.force_nN).max()
    assert err < 2e-4, f"pair_write deviates by {err:.2e} of max |F|"


def test_shipped_default_table_is_the_default_law():
    shipped = read_table(potentials_dir() / "barrier-well-default.table")
    fresh = tabulate(BarrierWellLaw(), 0.5 * PlateletSpec().thickness_um, 4000)
    np.testing.assert_allclose(shipped.force_nN, fresh.force_nN, rtol=1e-10, atol=1e-14)


def test_default_contact_stiffness_keeps_the_zero_energy_distance():
    default = BarrierWellLaw()
    assert float(default.energy(0.042)) == pytest.approx(0.0, abs=1e-15)
    deeper = BarrierWellLaw(well_depth_nN=0.012)  # moves the stiffness, not the zero
    assert float(deeper.energy(0.042)) == pytest.approx(0.0, abs=1e-15)
    assert deeper.contact_stiffness > default.contact_stiffness
    fixed = BarrierWellLaw(contact_stiffness_nN_per_um=30.0)
    assert fixed.contact_stiffness == 30.0 and float(fixed.energy(0.042)) != 0.0
    with pytest.raises(ParameterError, match="zero_energy_distance_um"):
        BarrierWellLaw(barrier_height_nN=0.05)  # the barrier outweighs the well at 0.042 um


def test_a_widened_law_keeps_its_bump_energies_and_commutes_with_scaling():
    from clayflow.laws.scaled import ScaledLaw, widened

    law = BarrierWellLaw()
    wide = widened(law, 2.0)
    assert wide.well_halfwidth_um == pytest.approx(2 * law.well_halfwidth_um)
    # each bump's area (its energy) is kept: energy at the contact distance is unchanged
    rc = law.contact_distance_um
    assert wide.energy(rc) == pytest.approx(law.energy(rc), rel=1e-3)
    r = np.linspace(law.contact_distance_um, wide.cutoff_um, 50)
    scaled = widened(ScaledLaw(law, 0.3), 2.0)
    assert isinstance(scaled, ScaledLaw) and scaled.factor == 0.3
    np.testing.assert_allclose(scaled.force(r), 0.3 * wide.force(r), rtol=1e-12)
    with pytest.raises(ParameterError, match="law_width"):
        widened(LinearSpringLaw(), 2.0)


def test_a_target_csv_reads_spaced_headers_and_refuses_two_meanings(tmp_path):
    from clayflow.errors import LawError
    from clayflow.laws.targets import PlateletTarget

    spaced = tmp_path / "spaced.csv"
    spaced.write_text("h_um, force_nN\n0.0, 1.0\n0.01, -0.5\n0.015, -0.2\n0.02, 0.0\n")
    assert PlateletTarget.from_csv(spaced).force_nN == (1.0, -0.5, -0.2, 0.0)
    both = tmp_path / "both.csv"
    both.write_text("h_um,force_nN,pressure_nN_per_um2\n0.0,1.0,2.0\n0.01,-0.5,-1\n"
                    "0.015,-0.2,-0.4\n0.02,0.0,0.0\n")
    with pytest.raises(LawError, match="both force_nN and pressure_nN_per_um2"):
        PlateletTarget.from_csv(both, area_um2=1.0)


def test_a_csv_target_refuses_target_parameters(tmp_path):
    from clayflow.errors import ParameterError
    from clayflow.laws.targets import target_from_option

    csv = tmp_path / "t.csv"
    csv.write_text("h_um,force_nN\n0.0,1.0\n0.01,-0.5\n0.015,-0.2\n0.02,0.0\n")
    with pytest.raises(ParameterError, match="bogus"):
        target_from_option(str(csv), "face-face", {"bogus": 1.0}, 1.0, 0.04)


def test_a_curve_without_a_barrier_has_no_peak_repulsion():
    """A target without barrier reported target_barrier_nN = -1.78e-16 (the tail's rounding)."""
    from clayflow.laws.curves import curve_metrics

    h = np.linspace(0.02, 0.0, 41)
    f = np.where(h > 0.004, -np.exp(-(h - 0.008) ** 2 / 2e-5) + 1e-16 * (h - 0.02), 5.0)
    m = curve_metrics(h, f)
    assert math.isnan(m["peak_repulsion_nN"]) and m["peak_attraction_nN"] < -0.9
    assert curve_metrics(h, f + np.where(h > 0.015, 0.3, 0.0))["peak_repulsion_nN"] > 0.29


def test_a_dlvo_target_takes_the_named_default_potential_for_a_plate_not_named():
    """One default surface potential: naming one plate's potential leaves the other at the
    default, the same curve as naming neither when the named one is the default too."""
    from clayflow.laws.targets import DEFAULT_SURFACE_POTENTIAL_MV, target_from_option

    def dlvo(params):
        return np.array(target_from_option("dlvo", "face-face", params, 0.1, 0.04).force_nN)

    plain = dlvo({})
    assert np.array_equal(plain, dlvo({"potential_1_mV": DEFAULT_SURFACE_POTENTIAL_MV}))
    assert np.array_equal(plain, dlvo({"potential_mV": DEFAULT_SURFACE_POTENTIAL_MV}))
    assert not np.allclose(plain, dlvo({"potential_2_mV": DEFAULT_SURFACE_POTENTIAL_MV / 2}))
