"""Assembly protocols on tiny assemblies in real LAMMPS: rigid bodies, conservation, decks,
restarts, 1 vs 2 ranks, every protocol end to end, bad input before LAMMPS starts."""

import json
import os
import signal
import subprocess
import sys
import time
import zlib

import numpy as np
import pytest

from clayflow.analysis.assembly import read_record
from clayflow.errors import ParameterError, RunFolderError
from clayflow.protocols.assembly.base import read_data_state
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import IsotropicCompression, OedometricCompression
from clayflow.protocols.assembly.nve import FreeDynamics
from clayflow.protocols.assembly.checkpoints import checkpoints
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.assembly.shear import SampleShear
from clayflow.scenes.assembly import AssemblySpec
from helpers import load_deck
from clayflow.protocols.runner import run as run_protocol

pytestmark = pytest.mark.lammps
QUIET = dict(progress=lambda text: None)
TINY = dict(n_platelets=12, diameters_um=(0.2, 0.25), seed=9)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A built periodic assembly (12 platelets, 1092 spheres)."""
    run = tmp_path_factory.mktemp("assembly") / "build"
    run_protocol(BuildAssembly(source=AssemblySpec(solids_fraction=0.04, **TINY)), run, **QUIET)
    return run


@pytest.fixture(scope="module")
def dense(built, tmp_path_factory):
    """The same assembly compressed isotropically to a solids fraction of about 0.29."""
    run = tmp_path_factory.mktemp("assembly") / "dense"
    run_protocol(IsotropicCompression(source=str(built), n_steps=2000, strain_rate_per_us=-1.0), run, **QUIET)
    return run


@pytest.fixture(scope="module")
def settled(tmp_path_factory):
    """A walled (floor and lid) assembly, built and settled."""
    root = tmp_path_factory.mktemp("assembly")
    spec = AssemblySpec(solids_fraction=0.04, boundary="z-walls", box_aspect=(1, 1, 2), **TINY)
    run_protocol(BuildAssembly(source=spec), root / "build", **QUIET)
    run_protocol(SettleProtocol(source=str(root / "build"), n_steps=3000), root / "settle", **QUIET)
    return root / "settle"


def test_an_oedometer_cell_records_its_side_walls(tmp_path):
    """Walls on all six faces: settle, then 1-D compression with the lateral stress from the
    side walls as well as from the virial."""
    spec = AssemblySpec(solids_fraction=0.025, boundary="walls", box_aspect=(1, 1, 2), **TINY)
    run_protocol(BuildAssembly(source=spec), tmp_path / "build", **QUIET)
    run_protocol(SettleProtocol(source=str(tmp_path / "build"), n_steps=2000), tmp_path / "settle", **QUIET)
    result = run_protocol(OedometricCompression(source=str(tmp_path / "settle"), n_steps=1200,
                                   strain_rate_per_us=-0.5), tmp_path / "oedo", **QUIET)
    rec = read_record(tmp_path / "oedo" / "raw" / "record.dat")
    assert rec["lid_stress_kPa"].max() > 0
    side = np.concatenate([rec["x_wall_stress_kPa"], rec["y_wall_stress_kPa"]])
    assert np.isfinite(side).all() and side.min() >= 0.0  # pushes in, never pulls
    assert np.ptp(rec["lx_um"]) == 0 and np.ptp(rec["ly_um"]) == 0  # zero lateral strain
    assert "lateral_stress_ratio_walls" in result.analysis.results
    deck = (tmp_path / "oedo" / "deck" / "in.assembly-compress-1d.lmp").read_text()
    assert "boundary        f f f" in deck and "remap none" in deck


def test_build_starts_with_zero_pair_energy_and_whole_bodies(built):
    rec = read_record(built / "raw" / "record.dat")
    assert rec["pe_fJ"][0] == 0.0  # no two platelets within the law's cutoff
    log = (built / "raw" / "log.lammps").read_text()
    assert "12 rigid bodies with 1092 atoms" in log
    summary = json.loads((built / "summary.json").read_text())
    assert summary["final_contacts"]["n_contacts"] == 0


@pytest.mark.lammps
def test_a_stress_servo_far_from_its_target_moves_the_box_at_its_cap(built, tmp_path):
    """fix deform/pressure moves the box by dt x its rate once every 2 steps: the deck gives it
    twice the gain and the cap, so a gas servoed to 4 kPa shrinks at the cap per unit time."""
    protocol = IsotropicCompression(source=str(built), control="stress", n_steps=200,
                                    stress_start_kPa=4.0, stress_max_kPa=4.0, max_rate_per_us=0.1,
                                    record_every=20, dump_every=0)
    run_protocol(protocol, tmp_path / "iso", **QUIET)
    rec = read_record(tmp_path / "iso" / "raw" / "record.dat")
    rate = np.diff(np.log(rec["lx_um"])) / np.diff(rec["time_us"])
    assert rate[1:] == pytest.approx(-0.1, rel=0.03)


def test_deck_command_order_and_ghost_cutoff(built, tmp_path):
    protocol = IsotropicCompression(source=str(built), control="stress", n_steps=200)
    protocol.write_deck(tmp_path)
    lines = [line.split() for line in (tmp_path / "in.assembly-compress-iso.lmp").read_text().splitlines()
             if line.strip() and not line.startswith("#")]
    where = {(w[0], w[1]): k for k, w in enumerate(lines) if len(w) > 1}
    first = lambda cmd, name: next(k for k, w in enumerate(lines) if w[:2] == [cmd, name])  # noqa: E731
    # force fixes, then rigid/small, then every compute pressure, then the box-changing fix
    assert first("fix", "drag") < first("fix", "bodies") < first("compute", "pvir") < first("fix", "load")
    assert lines[first("compute", "pvir")][3:] == ["pressure", "NULL", "virial"]
    # the servo's target is given on x, y and z separately (LAMMPS 22Jul2025 double free)
    load = lines[first("fix", "load")]
    assert load.count("v_ptarget") == 3 and load[4] == "2"  # and the box changes every 2 steps
    comm = lines[where[("comm_modify", "mode")]]
    plan = protocol.plan
    assert float(comm[-1]) == plan.ghost_cutoff_um >= plan.body_extent_um + plan.pair_cutoff_um
    assert "{{" not in (tmp_path / "in.assembly-compress-iso.lmp").read_text()


def test_platelets_stay_rigid_and_momentum_is_conserved_without_walls(dense, tmp_path):
    protocol = FreeDynamics(source=str(dense), n_steps=500, temperature_K=30000.0)
    protocol.write_deck(tmp_path / "deck")
    lmp = load_deck(tmp_path / "deck" / "in.assembly-nve.lmp", tmp_path / "deck", tmp_path / "raw")

    def state():
        n = lmp.get_natoms()
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        x = lmp.numpy.extract_atom("x")[:n][order].copy()
        image = lmp.numpy.extract_atom("image")[:n][order]
        ix = (image & 1023) - 512
        iy = ((image >> 10) & 1023) - 512
        iz = (image >> 20) - 512
        box = lmp.extract_box()
        lengths = np.array(box[1]) - np.array(box[0])
        unwrapped = x + np.column_stack([ix, iy, iz]) * lengths
        v = lmp.numpy.extract_atom("v")[:n][order]
        m = lmp.numpy.extract_atom("rmass")[:n][order]
        mol = lmp.numpy.extract_atom("molecule")[:n][order]
        return unwrapped, (m[:, None] * v).sum(axis=0), mol, m, v

    try:
        lmp.command("run 0")
        x0, p0, mol, m, v0 = state()
        lmp.command("run 500")
        x1, p1, _, _, _ = state()
        pe = lmp.get_thermo("pe")
    finally:
        lmp.close()
    rng = np.random.default_rng(0)
    pairs = np.vstack([rng.choice(np.flatnonzero(mol == k), size=(60, 2)) for k in np.unique(mol)])
    d0 = np.linalg.norm(x0[pairs[:, 0]] - x0[pairs[:, 1]], axis=1)
    d1 = np.linalg.norm(x1[pairs[:, 0]] - x1[pairs[:, 1]], axis=1)
    assert np.abs(x1 - x0).max() > 1e-3  # the platelets did move (the check is not vacuous)
    assert pe != 0.0  # and they interact
    assert np.abs(d1 - d0).max() < 1e-12  # intra-platelet distances: round-off only (um)
    body_momentum = np.abs(np.bincount(mol, weights=m * v0[:, 0])).max()
    assert np.abs(p1 - p0).max() < 1e-10 * body_momentum


@pytest.mark.parametrize("backend,style", [("granular", "granular"), ("plugin", "clayflow/table")])
def test_a_tangential_law_keeps_the_masses_and_runs(dense, tmp_path, backend, style):
    from clayflow.laws import TangentialLaw

    protocol = IsotropicCompression(source=str(dense), n_steps=100, strain_rate_per_us=-0.2,
                                    tangential=TangentialLaw("coulomb", 20.0, 0.3),
                                    tangential_backend=backend)
    protocol.write_deck(tmp_path / "deck")
    deck = tmp_path / "deck" / "in.assembly-compress-iso.lmp"
    assert f"pair_style      {'hybrid/overlay table linear' if style == 'granular' else style}" \
        in deck.read_text()
    lmp = load_deck(deck, tmp_path / "deck", tmp_path / "raw")
    try:
        n = lmp.get_natoms()
        mass = lmp.numpy.extract_atom("rmass")[:n].sum()
        radius = lmp.numpy.extract_atom("radius")[:n].copy()
        lmp.command("run 100")
    finally:
        lmp.close()
    # granular contact starts at the law's contact distance (set diameter); the plugin keeps the
    # data file's spheres; the masses stay either way
    expected = 0.022 if backend == "granular" else 0.5 * protocol.start.summary["thickness_um"]
    assert np.allclose(radius, expected)
    assert protocol.plan.timestep["tangential_pairs_per_sphere"] >= 1
    assert mass == pytest.approx(protocol.start.summary["total_mass_pg"], rel=1e-12)


def _deck_masses(protocol, folder):
    """(sphere masses, body masses) as LAMMPS holds them after the deck's set-up (pg): the
    spheres' rmass, and each rigid body's mass from compute rigid/local after a run 0."""
    protocol.write_deck(folder / "deck")
    lmp = load_deck(folder / "deck" / f"in.{protocol.kind}.lmp", folder / "deck", folder / "raw")
    try:
        n = lmp.get_natoms()
        ids = lmp.numpy.extract_atom("id")[:n].copy()
        spheres = lmp.numpy.extract_atom("rmass")[:n].copy()[np.argsort(ids)]
        lmp.command("compute bodymass all rigid/local bodies mass")
        lmp.command("run 0 post no")
        from lammps import LMP_STYLE_LOCAL, LMP_TYPE_VECTOR
        bodies = np.sort(np.array(lmp.numpy.extract_compute("bodymass", LMP_STYLE_LOCAL,
                                                             LMP_TYPE_VECTOR), float))
    finally:
        lmp.close()
    return spheres, bodies


def test_density_scale_multiplies_every_mass_and_sets_the_plan_from_them(dense, tmp_path):
    """S = 10: every sphere and every body 10 x heavier in LAMMPS, the timestep sqrt(10) x,
    the drag 10 x (the same damping time), S in the statepoint; the run's final.data holds
    the masses it ran with, and a later stage rescales them to its own S (never compounds)."""
    kw = dict(source=str(dense), n_steps=100, strain_rate_per_us=-0.2, dump_every=0)
    true, scaled = IsotropicCompression(**kw), IsotropicCompression(**kw, density_scale=10.0)
    m1, b1 = _deck_masses(true, tmp_path / "one")
    m10, b10 = _deck_masses(scaled, tmp_path / "ten")
    assert b1.size == true.start.summary["n_platelets"] and b1.sum() == pytest.approx(
        true.start.summary["total_mass_pg"], rel=1e-12)
    np.testing.assert_allclose(m10, 10.0 * m1, rtol=1e-14)
    np.testing.assert_allclose(b10, 10.0 * b1, rtol=1e-12)
    assert scaled.plan.timestep_us == pytest.approx(np.sqrt(10.0) * true.plan.timestep_us, rel=1e-12)
    assert scaled.plan.viscous_gamma_pg_per_us == pytest.approx(
        10.0 * true.plan.viscous_gamma_pg_per_us, rel=1e-12)
    assert "set             group all mass" not in (
        tmp_path / "one" / "deck" / "in.assembly-compress-iso.lmp").read_text()  # S = 1: as before
    result = run_protocol(scaled, tmp_path / "run10", **QUIET)
    assert result.folder.statepoint["inputs"]["density_scale"] == 10.0
    # from the S = 10 run: S = 1 gets the true masses back, S = 10 keeps them (not 100 x)
    again_true = IsotropicCompression(**{**kw, "source": str(tmp_path / "run10")})
    again_ten = IsotropicCompression(**{**kw, "source": str(tmp_path / "run10")}, density_scale=10.0)
    assert again_true.start.density_scale == 10.0
    np.testing.assert_allclose(_deck_masses(again_true, tmp_path / "back")[0], m1, rtol=1e-14)
    np.testing.assert_allclose(_deck_masses(again_ten, tmp_path / "kept")[0], m10, rtol=1e-14)
    assert again_ten.plan.timestep_us == pytest.approx(scaled.plan.timestep_us, rel=1e-9)


def test_every_protocol_runs_and_is_analysed(built, dense, settled, tmp_path):
    runs = {
        "iso-stress": IsotropicCompression(source=str(dense), control="stress", n_steps=400,
                                           stress_start_kPa=2.0, stage_steps=200),
        "oedo-strain": OedometricCompression(source=str(settled), n_steps=600,
                                             strain_rate_per_us=-0.5, stop_stress_kPa=50.0),
        "oedo-stress": OedometricCompression(source=str(settled), control="stress", n_steps=400,
                                             stage_steps=200, max_rate_per_us=1.0),
        "shear-volume": SampleShear(source=str(dense), n_steps=400),
        "shear-normal": SampleShear(source=str(dense), n_steps=400, control="normal-stress"),
    }
    for name, protocol in runs.items():
        result = run_protocol(protocol, tmp_path / name, **QUIET)
        s = result.analysis.summary()
        assert s["final_record"]["step"] == protocol.n_steps, name
        assert (tmp_path / name / "figures" / "assembly.png").exists()
        assert (tmp_path / name / "fabric.csv").read_text().count("\n") >= 2
        assert sum(s["final_contacts"]["contacts"].values()) == s["final_contacts"]["n_contacts"]
        assert abs(sum(s["final_orientation"]["eigenvalues"]) - 1.0) < 1e-9
    settle = json.loads((settled / "summary.json").read_text())["settle"]
    assert 0 < settle["floor_force_nN"] < 1.5 * settle["total_weight_nN"]
    shear = read_record(tmp_path / "shear-volume" / "raw" / "record.dat")
    # the record prints before fix deform acts on the same step: the box of step 398 (and the
    # stresses of that configuration)
    assert shear["shear_strain"][-1] == pytest.approx(0.1 * 398 * runs["shear-volume"].plan.timestep_us,
                                                      rel=1e-9)
    assert np.ptp(shear["sample_volume_um3"]) < 1e-9  # constant volume


def test_mdanalysis_opens_the_snapshots_with_molecule_ids(dense):
    from clayflow.analysis.dump import open_dump

    u = open_dump(dense / "raw" / "dump.lammpstrj.gz", 3e-4)
    assert u.trajectory.n_frames >= 2
    u.trajectory[-1]
    mol = u.trajectory.ts.data["mol"].astype(int)
    assert np.unique(mol).size == 12 and mol.size == 1092


def _interrupt_at(step_text):
    def say(text):
        if step_text in text:
            raise KeyboardInterrupt

    return say


def test_an_interrupted_run_resumes_from_its_last_checkpoint(dense, tmp_path):
    kw = dict(source=str(dense), n_steps=1600, strain_rate_per_us=-0.2, checkpoint_every=400,
              record_every=20)
    run_protocol(IsotropicCompression(**kw), tmp_path / "whole", chunk_steps=200, **QUIET)
    protocol = IsotropicCompression(**kw)
    with pytest.raises(KeyboardInterrupt):
        run_protocol(protocol, tmp_path / "cut", chunk_steps=200, progress=_interrupt_at("step 1000/"))
    status = json.loads((tmp_path / "cut" / "status.json").read_text())
    assert status["state"] == "interrupted"
    assert [s for s, _ in checkpoints(tmp_path / "cut" / "raw")] == [401, 801]
    run_protocol(protocol, tmp_path / "cut", chunk_steps=200, **QUIET)  # the same command again
    status = json.loads((tmp_path / "cut" / "status.json").read_text())
    assert status["state"] == "complete" and status["message"] == "resumed from ckpt.801.restart"
    a = read_record(tmp_path / "whole" / "raw" / "record.dat")
    b = read_record(tmp_path / "cut" / "raw" / "record.dat")
    np.testing.assert_array_equal(a["step"], b["step"])
    # what is exact after a restart: the state in the checkpoint and the box history
    # (fix deform's initial box is in the restart file); what is not: the trajectory, at
    # round-off (another neighbour-list and sorting history)
    np.testing.assert_array_equal(a["lx_um"], b["lx_um"])
    before = a["step"] <= 801
    np.testing.assert_array_equal(a["pressure_kPa"][before], b["pressure_kPa"][before])
    np.testing.assert_allclose(b["pressure_kPa"], a["pressure_kPa"], rtol=1e-4, atol=1e-6)
    xa = read_data_state(tmp_path / "whole" / "raw" / "final.data")["xyz"]
    xb = read_data_state(tmp_path / "cut" / "raw" / "final.data")["xyz"]
    assert np.abs(xa - xb).max() < 1e-6


def _sphere_torques(lmp) -> np.ndarray:
    """Per-sphere torques (nN um), in atom-id order. In an assembly deck with the plugin only its
    tangential springs make them: the normal law is central and fix viscous adds forces only."""
    n = lmp.get_natoms()
    order = np.argsort(lmp.numpy.extract_atom("id")[:n])
    return lmp.numpy.extract_atom("torque")[:n][order].copy()


def test_the_plugins_tangential_springs_survive_a_restart(dense, tmp_path):
    """The clayflow/table plugin's springs (fix NEIGH_HISTORY_CLAYFLOW) come back from a
    checkpoint: LAMMPS hands the restart file's per-atom history to the fix the re-issued
    pair style creates (same ID and style).

    Two checks, Coulomb k_t = 20 nN/um, mu_s = 0.3 (plugin), isotropic compression of the
    dense fixture (1600 steps at -0.2 /us, checkpoints at steps 401 and 801):
    - exact, at the checkpoint: the torques of the resumed deck's set-up (the springs as read
      back; the set-up does not advance them) against those of step 801 of an uninterrupted
      LAMMPS instance: measured 4e-19 of max |torque| 1.75e-3 nN um (round-off). With the
      springs dropped (as below) they are zero: 1.75e-3 off.
    - the run: interrupted at step 1000 and resumed from ckpt.801 against the uninterrupted
      run, as test_an_interrupted_run_resumes_from_its_last_checkpoint: measured 1.0e-5 kPa in
      pressure (7e-7 of its 14.4 kPa maximum), 1.2e-6 kPa in pxy and 1.6e-8 um in the final
      positions, the round-off growth every restart has. Measured once by hand, the same resume
      with the springs dropped at the checkpoint (a ``run 0`` with every pair_coeff ``none``
      inserted before the resumed run, so the history is discarded, then the Coulomb
      pair_coeffs again; the same insertion with the Coulomb pair_coeffs kept gives the
      resumed run's numbers): 0.72 kPa in pressure (0.35 kPa at the first record row after the
      checkpoint), 0.29 kPa in pxy, 0.48 kPa in pyz and 1.1e-3 um in positions: 500, 200,
      300 and 1000 times the tolerances below.
    """
    from clayflow.engine import open_deck, plugin
    from clayflow.errors import PluginBuildError
    from clayflow.laws import TangentialLaw

    try:
        plugin.build_plugin()
    except PluginBuildError as exc:
        pytest.skip(f"the clayflow/table plugin cannot be built here: {exc}")
    kw = dict(source=str(dense), n_steps=1600, strain_rate_per_us=-0.2, checkpoint_every=400,
              record_every=20, tangential=TangentialLaw("coulomb", 20.0, 0.3),
              tangential_backend="plugin")
    protocol = IsotropicCompression(**kw)
    assert protocol.backend.backend == "plugin"

    # exact: the springs at the checkpoint, as written and as read back
    deck = tmp_path / "deck"
    protocol.write_deck(deck)
    lmp = open_deck(deck / "in.assembly-compress-iso.lmp", {"deck": deck, "out": tmp_path / "a"})
    try:
        lmp.command("run 801")
        written = _sphere_torques(lmp)
    finally:
        lmp.close()
    lmp = open_deck(deck / "in.assembly-compress-iso.resume.lmp",
                    {"deck": deck, "out": tmp_path / "b", "ckpt": tmp_path / "a" / "ckpt.801.restart"})
    try:
        lmp.command("run 0 post no")
        read_back = _sphere_torques(lmp)
    finally:
        lmp.close()
    scale = np.abs(written).max()
    assert scale > 1e-4  # the springs are loaded (max |torque| 1.75e-3 nN um)
    np.testing.assert_allclose(read_back, written, rtol=0, atol=1e-12 * scale)

    # the run: uninterrupted, and interrupted then resumed by the runner
    run_protocol(IsotropicCompression(**kw), tmp_path / "whole", chunk_steps=200, **QUIET)
    with pytest.raises(KeyboardInterrupt):
        run_protocol(IsotropicCompression(**kw), tmp_path / "cut", chunk_steps=200,
                     progress=_interrupt_at("step 1000/"))
    run_protocol(IsotropicCompression(**kw), tmp_path / "cut", chunk_steps=200, **QUIET)
    status = json.loads((tmp_path / "cut" / "status.json").read_text())
    assert status["message"] == "resumed from ckpt.801.restart"
    log = (tmp_path / "cut" / "raw" / "log.resume-801.lammps").read_text()
    assert ("Resetting peratom fix info from restart file:\n"
            "  fix style: NEIGH_HISTORY, fix ID: NEIGH_HISTORY_CLAYFLOW") in log
    assert "All restart file peratom fix info was re-assigned" in log
    a = read_record(tmp_path / "whole" / "raw" / "record.dat")
    b = read_record(tmp_path / "cut" / "raw" / "record.dat")
    np.testing.assert_array_equal(a["step"], b["step"])
    before = a["step"] <= 801
    tolerance = 1e-4 * np.abs(a["pressure_kPa"]).max()  # 1.4e-3 kPa
    for column in ("pressure_kPa", "pxy_kPa", "pxz_kPa", "pyz_kPa"):
        np.testing.assert_array_equal(a[column][before], b[column][before])
        np.testing.assert_allclose(b[column], a[column], rtol=0, atol=tolerance)
    xa = read_data_state(tmp_path / "whole" / "raw" / "final.data")["xyz"]
    xb = read_data_state(tmp_path / "cut" / "raw" / "final.data")["xyz"]
    assert np.abs(xa - xb).max() < 1e-6


def _kill_after_two_checkpoints(kw: dict, run, nprocs: int = 1) -> None:
    """Run an isotropic compression in another process and kill -9 it (no clean-up of any
    kind) once two checkpoints exist."""
    code = ("import sys; from clayflow.protocols.assembly.compress import IsotropicCompression as I;"
            "from clayflow.protocols.runner import run; "
            f"run(I(**{kw!r}), sys.argv[1], progress=lambda s: None, nprocs={nprocs})")
    proc = subprocess.Popen([sys.executable, "-c", code, str(run)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while len(checkpoints(run / "raw")) < 2 and time.monotonic() < deadline:
            assert proc.poll() is None, "the run ended before it could be killed"
            time.sleep(0.01)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()


def test_a_killed_run_resumes_when_the_command_is_rerun(dense, tmp_path):
    run = tmp_path / "killed"
    kw = dict(source=str(dense), n_steps=4000, strain_rate_per_us=-0.02, checkpoint_every=200,
              record_every=20, dump_every=1000)
    _kill_after_two_checkpoints(kw, run)
    assert json.loads((run / "status.json").read_text())["state"] == "running"  # as it was left
    assert not (run / "raw" / "final.data").exists()
    run_protocol(IsotropicCompression(**kw), run, **QUIET)  # the same command again
    status = json.loads((run / "status.json").read_text())
    assert status["state"] == "complete" and status["message"].startswith("resumed from ckpt.")
    rec = read_record(run / "raw" / "record.dat")  # cut lines and steps written twice: gone
    np.testing.assert_array_equal(rec["step"], np.arange(0, 4001, 20))
    assert (run / "raw" / "final.data").exists()
    # the snapshots: one gzip stream (what OVITO reads), one frame per step, all of them
    data = (run / "raw" / "dump.lammpstrj.gz").read_bytes()
    inflater = zlib.decompressobj(wbits=31)
    text = inflater.decompress(data)
    assert inflater.eof and not inflater.unused_data
    steps = [int(chunk.split(b"\n", 1)[0]) for chunk in text.split(b"ITEM: TIMESTEP\n")[1:]]
    # at the start, then on odd steps (the box changes on even ones); 4001 is the closing step
    assert steps == [0, 1001, 2001, 3001, 4001]


def test_a_snapshot_file_cut_by_a_kill_is_cut_back_to_whole_frames(dense, tmp_path):
    import gzip

    from clayflow.analysis.dump import open_dump
    from clayflow.protocols.assembly.checkpoints import repair_dump

    whole = (dense / "raw" / "dump.lammpstrj.gz").read_bytes()
    frames = gzip.decompress(whole).count(b"ITEM: TIMESTEP")
    assert repair_dump(dense / "raw" / "dump.lammpstrj.gz") == frames  # intact: untouched
    cut = tmp_path / "dump.lammpstrj.gz"
    cut.write_bytes(whole[: int(0.7 * len(whole))] + gzip.compress(b"ITEM: TIMESTEP\n99\n"))
    kept = repair_dump(cut)
    assert 0 < kept < frames
    assert open_dump(cut, 3e-4).trajectory.n_frames == kept


def test_the_same_deck_on_one_and_two_ranks(dense, tmp_path):
    protocol = FreeDynamics(source=str(dense), n_steps=60, temperature_K=3000.0, dump_every=0,
                            record_every=10)
    one = run_protocol(protocol, tmp_path / "one", **QUIET)
    two = run_protocol(protocol, tmp_path / "two", nprocs=2, **QUIET)
    assert "on 2 procs" in (tmp_path / "two" / "raw" / "log.lammps").read_text()
    a = read_data_state(tmp_path / "one" / "raw" / "final.data")
    b = read_data_state(tmp_path / "two" / "raw" / "final.data")
    assert np.abs(a["xyz"] - b["xyz"]).max() < 1e-9  # 60 steps: the same trajectory
    ra, rb = (read_record(t / "raw" / "record.dat") for t in (tmp_path / "one", tmp_path / "two"))
    np.testing.assert_allclose(rb["pressure_kPa"], ra["pressure_kPa"], rtol=1e-6, atol=1e-9)
    assert one.analysis.costs["procs"] == 1 and two.analysis.costs["procs"] == 2


@pytest.mark.parametrize("make,name", [
    (lambda b, s: SampleShear(source=s), "source"),  # a walled sample cannot be sheared
    (lambda b, s: SettleProtocol(source=b), "source"),  # a periodic one cannot settle
    (lambda b, s: IsotropicCompression(source=b, strain_rate_per_us=0.1), "strain_rate_per_us"),
    (lambda b, s: IsotropicCompression(source=b, control="stress", stress_ratio=0.5), "stress_ratio"),
    (lambda b, s: OedometricCompression(source=s, control="servo"), "control"),
    (lambda b, s: SampleShear(source=b, n_steps=10 ** 7), "n_steps"),  # beyond the tilt limit
    (lambda b, s: IsotropicCompression(source=b, checkpoint_every=301), "checkpoint_every"),
    (lambda b, s: IsotropicCompression(source=b, timestep_us=0.01), "timestep_us"),
    (lambda b, s: BuildAssembly(source=b), "source"),
    # the weight would scale with the mass; free dynamics has no loading to speed up
    (lambda b, s: SettleProtocol(source=s, density_scale=10.0), "density_scale.*weight"),
    (lambda b, s: FreeDynamics(source=b, density_scale=10.0), "density_scale"),
    (lambda b, s: IsotropicCompression(source=b, density_scale=0.0), "density_scale"),
])
def test_bad_protocol_input_is_refused_before_lammps_and_before_a_run_folder(built, settled,
                                                                            tmp_path, make, name):
    with pytest.raises(ParameterError, match=name):
        run_protocol(make(str(built), str(settled)), tmp_path / "run", **QUIET)
    assert not (tmp_path / "run").exists()


def test_an_unfinished_source_folder_is_refused(built, tmp_path):
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "statepoint.json").write_text(
        (built / "statepoint.json").read_text())
    with pytest.raises(RunFolderError, match="not a completed assembly run"):
        IsotropicCompression(source=str(tmp_path / "half")).check()


def _processes_running(marker: str) -> list[int]:
    """Live (not zombie) processes whose command line holds ``marker``."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as handle:
                cmdline = handle.read().decode(errors="replace")
            with open(f"/proc/{entry}/stat") as handle:
                state = handle.read().split(")")[-1].split()[0]
        except OSError:
            continue
        if marker in cmdline and state != "Z":
            found.append(int(entry))
    return found


def test_a_killed_mpirun_run_leaves_no_orphan_and_resumes(dense, tmp_path):
    """kill -9 of the clayflow process during an --np 2 run: mpirun and its ranks end (they
    ran on under init and wrote the folder the rerun 'resumed'), and the rerun completes with
    a record of whole rows."""
    run = tmp_path / "killed-mpi"
    kw = dict(source=str(dense), n_steps=6000, strain_rate_per_us=-0.02, checkpoint_every=200,
              record_every=20, dump_every=0)
    _kill_after_two_checkpoints(kw, run, nprocs=2)
    marker = str((run / "deck" / "in.assembly-compress-iso.lmp").resolve())
    deadline = time.monotonic() + 15
    while _processes_running(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _processes_running(marker), "mpirun or a rank outlived the killed clayflow"
    run_protocol(IsotropicCompression(**kw), run, nprocs=2, **QUIET)  # the same command again
    status = json.loads((run / "status.json").read_text())
    assert status["state"] == "complete" and status["message"].startswith("resumed from ckpt.")
    lines = (run / "raw" / "record.dat").read_text().splitlines()
    width = len(next(line for line in lines if line.startswith("# step")).split()) - 1
    rows = [line.split() for line in lines if line and not line.startswith("#")]
    assert all(len(row) <= width for row in rows)  # no row of two writers run together
    assert sum(len(row) < width for row in rows) <= 1  # at most the one the kill cut
    np.testing.assert_array_equal(read_record(run / "raw" / "record.dat")["step"],
                                  np.arange(0, 6001, 20))


def test_the_setup_row_is_flagged_and_left_out_of_stress_results(dense, tmp_path):
    """The record row printed at a run's setup holds rigid/small's set-up estimate of the
    virial (here pxz 0.46 kPa against 0.18 at the source's last step and 0.11 at step 20):
    curves.csv keeps it with setup_row = 1, and stress results leave it out."""
    import csv

    from clayflow.analysis.assembly import compression_curve, protocol_results

    result = run_protocol(SampleShear(source=str(dense), n_steps=200, record_every=20,
                                      dump_every=0), tmp_path / "shear", **QUIET)
    with open(tmp_path / "shear" / "curves.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["setup_row"]) for r in rows] == [1.0] + [0.0] * (len(rows) - 1)
    assert float(rows[0]["step"]) == 0.0
    curves = {k: v.copy() for k, v in result.analysis.curves.items()}
    curves["shear_stress_kPa"][0] = curves["pressure_kPa"][0] = 1e6  # a setup row far off
    shear = protocol_results("assembly-shear", curves, result.analysis.inputs,
                             result.analysis.start)["shear"]
    assert shear["peak_shear_stress_kPa"] < 1e3
    assert compression_curve(curves, "pressure_kPa", {})["stress_max_kPa"] < 1e3


def test_the_planned_skin_lasts_its_planned_steps_and_can_be_given(built, dense, tmp_path):
    """The plan sizes the skin for a list rebuilt about every 15 steps (protocols/assembly/skin.py):
    a compression from rest (the box corners' speed) and nve from a compressed state (the kinetic
    bound) rebuild it no more often than every 10 steps and no less often than every 40, against
    every 2-3 steps at main's 0.005 um in nve; a given skin is what the deck uses."""
    runs = {"compress": IsotropicCompression(source=str(built), n_steps=600, strain_rate_per_us=-1.0,
                                             dump_every=0),
            "nve": FreeDynamics(source=str(dense), n_steps=600, dump_every=0)}
    for name, protocol in runs.items():
        skin = protocol.plan.skin
        assert protocol.plan.reasons["skin"] == skin["reason"] and skin["list_speed_um_per_us"] > 0
        run_protocol(protocol, tmp_path / name, **QUIET)
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        every = summary["costs"]["breakdown"]["steps_per_list_build"]
        assert 10 <= every <= 40, (name, protocol.plan.skin_um, every, skin)
    given = FreeDynamics(source=str(dense), n_steps=10, skin_um=0.004)
    given.write_deck(tmp_path / "given")
    assert "neighbor        0.004 bin" in (tmp_path / "given" / "in.assembly-nve.lmp").read_text()
    assert given.plan.skin_um == 0.004 and given.plan.skin["planned_um"] == runs["nve"].plan.skin_um
    assert given.to_dict()["plan"]["skin"]["reason"].startswith("given")


def test_the_batch_script_beside_the_deck_runs_it_unchanged_on_two_ranks(dense, tmp_path):
    """deck/batch.sh as sbatch runs it (a copy of the script in a spool folder, SLURM_SUBMIT_DIR
    and SLURM_NTASKS = 2 set): mpirun -np 2 lmp -in the deck in its folder, outputs in the run
    folder's raw/, which then analyses like a run of clayflow's own (docs/assembly.md)."""
    from clayflow.protocols.runner import analyse, write_deck_only

    protocol = FreeDynamics(source=str(dense), n_steps=200, dump_every=0)
    folder = write_deck_only(protocol, tmp_path / "nve")
    spool = tmp_path / "spool"
    spool.mkdir()
    script = spool / "batch.sh"
    script.write_text((folder.deck / "batch.sh").read_text())
    bin_dir = os.path.dirname(sys.executable)
    env = {**os.environ, "SLURM_SUBMIT_DIR": str(folder.deck), "SLURM_NTASKS": "2",
           "LMP": os.path.join(bin_dir, "lmp"), "MPIRUN": os.path.join(bin_dir, "mpirun")}
    done = subprocess.run(["bash", str(script)], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    logs = list((folder.raw).glob("log*.lammps"))
    assert len(logs) == 1 and "on 2 procs for 200 steps" in logs[0].read_text()
    assert protocol.case_finished(folder.raw)
    summary = analyse(tmp_path / "nve").summary()
    assert summary["costs"]["procs"] == 2
    assert summary["costs"]["atoms_per_rank"]["min"] > 0.25 * summary["costs"]["atoms_per_rank"]["max"]
