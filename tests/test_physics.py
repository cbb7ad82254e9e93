"""Forces and constraints measured inside real LAMMPS runs of clayflow decks."""

import math

import numpy as np
import pytest

from clayflow.store import rotation_tag
from helpers import load_deck
from clayflow.protocols.runner import run as run_protocol

pytestmark = pytest.mark.lammps


def _deck(protocol, tmp_path, angle):
    deck = tmp_path / "deck"
    protocol.write_deck(deck)
    return deck / f"{rotation_tag(angle)}.lmp", deck


def _cross_pair_forces(xyz_small, xyz_big, force_of_r):
    """Direct numpy sum of the pair forces on the small platelet from every big sphere."""
    diff = xyz_small[:, None, :] - xyz_big[None, :, :]
    r = np.linalg.norm(diff, axis=-1)
    f = force_of_r(r)  # positive repulsive: along +diff
    return (f[..., None] * diff / r[..., None]).sum(axis=(0, 1))


@pytest.mark.parametrize("separation_um", [0.002, 0.006, 0.015])
def test_two_platelet_force_matches_a_direct_sum_over_sphere_pairs(small_protocol, tmp_path,
                                                                     separation_um):
    protocol = small_protocol(rotations=(15.0,))
    deck_file, deck = _deck(protocol, tmp_path, 15.0)
    lmp = load_deck(deck_file, deck, tmp_path / "raw")
    try:
        shift = separation_um - protocol.start_separation
        lmp.command(f"displace_atoms small move {shift:.15g} 0 0 units box")
        lmp.command("run 0")
        n = lmp.get_natoms()
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        x = lmp.numpy.extract_atom("x")[:n][order]
        f = lmp.numpy.extract_atom("f")[:n][order]
        mol = lmp.numpy.extract_atom("molecule")[:n][order]
        sep = lmp.extract_variable("sep")
        fn = lmp.extract_variable("fn")
    finally:
        lmp.close()
    small, big = mol == 2, mol == 1
    analytic = _cross_pair_forces(x[small], x[big], protocol.law.force)
    gross = _cross_pair_forces(x[small], x[big], lambda r: np.abs(protocol.law.force(r)))
    scale = np.abs(gross).max()  # sum of |pair force|: the net force may nearly cancel
    total_small, total_big = f[small].sum(axis=0), f[big].sum(axis=0)
    assert sep == pytest.approx(separation_um, abs=1e-12)
    assert scale > 0.01, "no pairs in range: the test would prove nothing"
    # LAMMPS (linear table, re-gridded internally) against the analytic law
    np.testing.assert_allclose(total_small, analytic, atol=2e-4 * scale)
    # momentum balance: the pair forces on the two platelets cancel
    np.testing.assert_allclose(total_big, -total_small, atol=1e-10 * scale)
    assert fn == pytest.approx(total_small[0], abs=1e-10 * scale)


def test_strain_control_keeps_velocity_exact_platelets_parallel_and_in_plane_motion_free(
        small_protocol, tmp_path):
    # jittered platelets: random in-plane forces and torques act on the small one
    protocol = small_protocol(jitter=0.4, rotations=(5.0,), n_steps=3000, end_separation_um=0.001)
    deck_file, deck = _deck(protocol, tmp_path, 5.0)
    lmp = load_deck(deck_file, deck, tmp_path / "raw")
    try:
        n = lmp.get_natoms()
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        mol = lmp.numpy.extract_atom("molecule")[:n][order]
        small, big = mol == 2, mol == 1
        x0 = lmp.numpy.extract_atom("x")[:n][order].copy()
        v_target = -protocol.plan.drive_velocity_um_per_us
        worst_v, worst_tilt = 0.0, 0.0
        for _ in range(6):
            lmp.command("run 500")
            order = np.argsort(lmp.numpy.extract_atom("id")[:n])  # LAMMPS re-sorts atoms
            x = lmp.numpy.extract_atom("x")[:n][order]
            v = lmp.numpy.extract_atom("v")[:n][order]
            worst_v = max(worst_v, np.abs(v[small, 0] - v_target).max() / abs(v_target))
            # tilt of the small platelet's plane from the yz plane, rad
            spread = x[small, 0].max() - x[small, 0].min()
            worst_tilt = max(worst_tilt, spread / protocol.small.diameter_um)
        x = lmp.numpy.extract_atom("x")[:n][order].copy()
        twist_moment = lmp.extract_variable("fn")
    finally:
        lmp.close()
    assert worst_v < 1e-12, "normal velocity not exact"
    assert worst_tilt < 1e-9, f"platelets not parallel: tilt {worst_tilt:.2e} rad"
    # the large platelet never moves (its atoms are re-placed from the body: round-off only)
    np.testing.assert_allclose(x[big], x0[big], rtol=0, atol=1e-15)
    yz0 = x0[small, 1:] - x0[small, 1:].mean(axis=0)
    yz = x[small, 1:] - x[small, 1:].mean(axis=0)
    twist = math.degrees(math.atan2(np.sum(yz0[:, 0] * yz[:, 1] - yz0[:, 1] * yz[:, 0]),
                                    np.sum(yz0 * yz)))
    drift = np.linalg.norm(x[small, 1:].mean(axis=0) - x0[small, 1:].mean(axis=0))
    assert abs(twist) > 1e-3, "the platelet could not twist about the normal"
    assert drift > 1e-7, "the platelet could not translate in the plane"
    assert math.isfinite(twist_moment)


def test_load_control_reaches_the_balance_of_load_and_interaction(small_protocol, tmp_path):
    """Quasi-static load control: interaction force follows the applied load."""
    # 3 nN is more than the barrier and the attraction of these small platelets can hold:
    # the platelet comes through to the contact branch
    protocol = small_protocol(rotations=(0.0,), control="load", load_start_nN=3.0,
                              load_end_nN=3.0, n_steps=1, damping_time_us=0.002)
    deck_file, deck = _deck(protocol, tmp_path, 0.0)
    lmp = load_deck(deck_file, deck, tmp_path / "raw")
    try:
        lmp.command("run 30000")
        fn, load = lmp.extract_variable("fn"), lmp.extract_variable("load")
        sep = lmp.extract_variable("sep")
    finally:
        lmp.close()
    # constant compressive load: equilibrium where the repulsion carries it
    assert load == pytest.approx(3.0)
    assert fn == pytest.approx(3.0, rel=0.02), f"interaction {fn} nN at h = {sep} um"
    assert 0.0 < sep < 0.002  # inside the zero-force separation, on the contact branch


def test_run_0_runs_in_process_as_under_lmp(tmp_path):
    """A static evaluation (run 0) is executed, not dropped, by the in-process driver."""
    from clayflow import engine

    deck = tmp_path / "static.lmp"
    deck.write_text("units micro\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\nmass 1 1.0\n"
                    "variable n equal step\nrun 0\nprint \"ran $(v_n) steps\" file "
                    f"{tmp_path / 'printed.txt'}\n")
    engine.run_deck(deck, {}, tmp_path / "log.lammps")
    assert (tmp_path / "printed.txt").read_text().strip() == "ran 0 steps"
    assert "Loop time of" in (tmp_path / "log.lammps").read_text()  # the run happened


def test_a_load_ramp_in_chunks_is_the_ramp_lmp_runs(small_protocol, tmp_path):
    """In-process runs are chunked; the load ramp must still span the whole run (run start/stop)."""
    from clayflow import engine
    from clayflow.analysis import read_forces_dat

    protocol = small_protocol(rotations=(0.0,), control="load", load_start_nN=0.0,
                              load_end_nN=2.0, n_steps=1200, sample_every=20)
    run_protocol(protocol, tmp_path / "run", chunk_steps=300, progress=lambda s: None, analyse=False)
    ours = read_forces_dat(tmp_path / "run/raw/rot_000.0/forces.dat")
    expected = 2.0 * ours["step"] / 1200
    np.testing.assert_allclose(ours["applied_force_nN"], expected, atol=1e-9)
    engine.run_lmp(tmp_path / "run/deck/rot_000.0.lmp", cwd=tmp_path / "run/deck",
                   variables={"out": tmp_path / "lmp"}, log_file=tmp_path / "log.lammps")
    theirs = read_forces_dat(tmp_path / "lmp/rot_000.0/forces.dat")
    np.testing.assert_allclose(theirs["separation_um"], ours["separation_um"], atol=1e-12)
