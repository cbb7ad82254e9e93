"""Method choices and where methods fail: static vs dynamic, cropping, timesteps, detectors."""

import math
from dataclasses import replace

import numpy as np
import pytest

from clayflow import engine
from clayflow.analysis import read_forces_dat
from clayflow.errors import ParameterError, SimulationError
from clayflow.geometry import PlateletSpec
from clayflow.laws import LinearSpringLaw
from clayflow.protocols.timestep import critical_timestep_us
from clayflow.campaigns.tradeoff import run_sweep
from clayflow.protocols.runner import run as run_protocol

pytestmark = pytest.mark.lammps


def _curve(run_dir, tag):
    data = read_forces_dat(run_dir / "raw" / tag / "forces.dat")
    return data["separation_um"], data["normal_force_nN"], data


def test_static_scan_equals_the_dynamic_curve_where_nothing_moves_in_plane(small_protocol, tmp_path):
    # regular lattices, centred and aligned: every in-plane force and twist torque cancels by
    # symmetry, so the free platelet has nothing to follow
    base = small_protocol(jitter=0.0, rotations=(0.0,), n_steps=None)
    run_protocol(base.with_(method="dynamic"), tmp_path / "dyn", progress=lambda s: None, figures=False)
    h_d, f_d, dyn = _curve(tmp_path / "dyn", "rot_000.0")
    moved = np.hypot(dyn["drift_y_um"], dyn["drift_z_um"]).max()
    assert moved < 1e-9 and np.abs(dyn["twist_deg"]).max() < 1e-6, "the platelet moved in-plane"
    # a static scan at the separations the dynamic run sampled gives the same forces
    static = base.with_(method="static", separations_um=tuple(h_d))
    run_protocol(static, tmp_path / "sta", progress=lambda s: None, figures=False)
    h_s, f_s, _ = _curve(tmp_path / "sta", "rot_000.0")
    np.testing.assert_allclose(h_s, h_d, atol=1e-12)
    scale = np.abs(f_d).max()
    assert scale > 1.0
    np.testing.assert_allclose(f_s, f_d, atol=1e-9 * scale)


def test_cropping_never_changes_the_force_on_the_driven_platelet(small_protocol, tmp_path):
    base = small_protocol(rotations=(15.0,), method="static", big=PlateletSpec(0.8, seed=11))
    run_protocol(base, tmp_path / "crop", progress=lambda s: None, figures=False)
    run_protocol(base.with_(crop=False), tmp_path / "full", progress=lambda s: None, figures=False)
    h_c, f_c, cropped = _curve(tmp_path / "crop", "rot_015.0")
    h_f, f_f, full = _curve(tmp_path / "full", "rot_015.0")
    np.testing.assert_allclose(h_c, h_f, atol=1e-12)
    scale = np.abs(f_f).max()
    assert scale > 1.0, "no interaction: the test would prove nothing"
    np.testing.assert_allclose(f_c, f_f, atol=1e-10 * scale)
    for axis in ("inplane_force_y_nN", "inplane_force_z_nN", "torque_x_nN_um"):
        np.testing.assert_allclose(cropped[axis], full[axis], atol=1e-10 * scale)
    atoms = [int((tmp_path / d / "deck/data/rot_015.0.data").read_text().splitlines()[2].split()[0])
             for d in ("crop", "full")]
    assert atoms[0] < 0.7 * atoms[1], "cropping kept almost everything"


def _two_body_deck(path, table, mass, dt, steps, out):
    """Two free spheres bound by the law in ``table``, started 0.005 um compressed."""
    path.write_text(f"""units micro
atom_style sphere
boundary f f f
atom_modify map array
region box block -1 1 -1 1 -1 1
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single 0.045 0 0 units box
set atom * mass {mass}
pair_style table linear 4000
pair_coeff 1 1 {table} CLAYFLOW 0.08
neighbor 0.01 bin
fix move all nve
timestep {dt}
variable r equal x[2]-x[1]
fix rec all print 1 "$(step) $(v_r:%.14g)" file {out} screen no
run {steps}
""")


def test_the_critical_timestep_matches_a_two_body_oscillation(tmp_path):
    """Two free spheres on a two-sided linear spring of stiffness k: omega = sqrt(k / mu) with
    the reduced mass mu = m/2; velocity Verlet is stable for omega dt < 2 only."""
    from clayflow.laws import TabulatedLaw, tabulate, write_table

    k, m, r0 = 20.0, 1e-4, 0.05
    # harmonic about r0 out to 0.06 um, then back to zero force at the 0.08 um cutoff
    law = TabulatedLaw.from_callable(
        lambda r: k * (r0 - r) if r < 0.06 else k * (r0 - 0.06) * (0.08 - r) / 0.02, 0.02, 0.08)
    table = write_table(tabulate(law, 0.02, 4000), tmp_path / "spring.table")
    critical = critical_timestep_us(k, m / 2)
    omega = 2.0 / critical
    deck = tmp_path / "osc.lmp"
    _two_body_deck(deck, table, m, 0.02 * critical, 800, tmp_path / "r.dat")
    engine.run_deck(deck, {}, tmp_path / "log.lammps")
    step, r = np.loadtxt(tmp_path / "r.dat", comments="#", unpack=True)
    t, y = step * 0.02 * critical, r - r0
    ups = t[1:][(y[:-1] < 0) & (y[1:] >= 0)]
    assert ups.size >= 3
    assert np.diff(ups).mean() == pytest.approx(2 * math.pi / omega, rel=2e-3)
    amplitude = {}
    for f in (0.95, 1.05):
        _two_body_deck(deck, table, m, f * critical, 200, tmp_path / f"r{f}.dat")
        try:
            engine.run_deck(deck, {}, tmp_path / f"log{f}.lammps")
            _, rf = np.loadtxt(tmp_path / f"r{f}.dat", comments="#", unpack=True)
            amplitude[f] = np.abs(rf - r0).max() / 0.005
        except SimulationError:  # the oscillation grew until the spheres left the table
            amplitude[f] = math.inf
    assert amplitude[0.95] < 1.5 and amplitude[1.05] > 2.0, amplitude


def test_a_timestep_above_the_limit_is_refused_and_one_far_above_blows_up(small_protocol, tmp_path):
    base = small_protocol(rotations=(0.0,), control="load", load_start_nN=0.0, load_end_nN=3.0,
                          n_steps=None)
    critical = base.plan.timestep["critical_timestep_us"]
    with pytest.raises(ParameterError, match="critical timestep"):
        base.with_(timestep_us=0.8 * critical).check()
    with pytest.raises(SimulationError) as info:
        run_protocol(base.with_(timestep_us=3.0 * critical, timestep_limit=math.inf, n_steps=2000), 
            tmp_path / "boom", progress=lambda s: None)
    assert "fix:" in str(info.value)
    # the same run at the planned timestep completes, every sample finite
    run_protocol(base, tmp_path / "fine", progress=lambda s: None, figures=False)
    _, f, data = _curve(tmp_path / "fine", "rot_000.0")
    assert np.isfinite(f).all() and data["step"][-1] >= 0.9 * base.plan.n_steps


def test_static_scan_of_aligned_lattices_is_flagged_not_of_jittered_ones(small_protocol, tmp_path):
    lattice = small_protocol(jitter=0.0, rotations=(0.0,), method="static", offsets_um=(0.004,))
    flags = run_protocol(lattice, tmp_path / "lat", progress=lambda s: None, figures=False).analysis.flags
    assert [f.kind for f in flags] == ["static-misses-registry"]
    assert "relax" in flags[0].fix
    jittered = small_protocol(jitter=0.8, rotations=(30.0,), method="static")
    assert not run_protocol(jittered, tmp_path / "jit", progress=lambda s: None, figures=False).analysis.flags


def test_load_control_jump_is_flagged_and_a_monotonic_law_is_not(small_protocol, tmp_path):
    through = small_protocol(rotations=(0.0,), control="load", load_start_nN=0.0, load_end_nN=3.0,
                             n_steps=None)
    kinds = [f.kind for f in run_protocol(through, tmp_path / "snap", progress=lambda s: None,
                                         figures=False).analysis.flags]
    assert "load-control-jump" in kinds
    spring = through.with_(law=LinearSpringLaw(contact_distance_um=0.05, stiffness_nN_per_um=20.0))
    assert not run_protocol(spring, tmp_path / "smooth", progress=lambda s: None, figures=False).analysis.flags


def test_interpenetration_is_flagged(small_protocol, tmp_path):
    deep = small_protocol(rotations=(30.0,), method="static", end_separation_um=-0.004)
    kinds = [f.kind for f in run_protocol(deep, tmp_path / "deep", progress=lambda s: None,
                                      figures=False).analysis.flags]
    assert "interpenetration" in kinds
    kinds = [f.kind for f in run_protocol(deep.with_(end_separation_um=0.0), 
        tmp_path / "fine", progress=lambda s: None, figures=False).analysis.flags]
    assert "interpenetration" not in kinds


def test_a_platelet_drifting_out_of_the_cropped_region_stops_the_run(small_protocol, tmp_path):
    tight = small_protocol(jitter=0.0, rotations=(0.0,), offsets_um=(0.004,), crop_margin_um=1e-4)
    with pytest.raises(SimulationError, match="drift margin"):
        run_protocol(tight, tmp_path / "drift", progress=lambda s: None)


def test_a_sweep_measures_cost_and_error_against_its_reference(small_protocol, tmp_path):
    base = small_protocol(jitter=0.8, rotations=(30.0,), n_steps=None)
    ref, points = run_sweep(base, [{"method": "static"}, {"method": "static", "scan_points": 8}],
                            tmp_path / "sweep", reference={"method": "static", "scan_points": 400})
    assert ref.curve_error == 0.0 and ref.steps == 0
    fine, coarse = points
    assert fine.spheres > 0 and fine.sphere_pairs > 0 and math.isfinite(fine.wall_s)  # cost recorded
    assert 0 < fine.curve_error < 0.02 < coarse.curve_error, (fine.curve_error, coarse.curve_error)
    assert replace(base, method="static").plan.cases[0].method == "static"


def test_the_repeatability_map_spreads_less_without_lattice_order(small_protocol, tmp_path):
    from clayflow.campaigns.tradeoff.charts import repeatability_map

    base = small_protocol(rotations=(0.0, 30.0), method="static", n_steps=None)
    summary = repeatability_map(base, tmp_path / "map", arrangements=(("jitter", 0.0), ("jitter", 0.8)),
                                widths=(1.0,))
    lattice, jittered = summary["points"]
    assert not lattice["failed"] and not jittered["failed"]
    assert 0 <= jittered["spread_attraction"] < lattice["spread_attraction"], summary["points"]
    assert (tmp_path / "map" / "points.csv").exists() and (tmp_path / "map" / "report.md").exists()


def test_a_repeatability_map_of_bad_settings_fails_loudly(small_protocol, tmp_path):
    from clayflow.campaigns.tradeoff.charts import repeatability_map

    base = small_protocol(rotations=(0.0,), method="static", n_steps=None)
    with pytest.raises(SimulationError, match="every point"):
        repeatability_map(base, tmp_path / "bad", arrangements=(("lattice", 0.0),), widths=(1.0,))


def test_a_sweep_point_records_how_far_the_free_platelet_moved(small_protocol, tmp_path):
    base = small_protocol(jitter=0.4, rotations=(0.0,), n_steps=None)
    ref, (static, dynamic) = run_sweep(base, [{"method": "static"}, {"method": "dynamic"}],
                                       tmp_path / "sweep", reference={"method": "static"})
    assert static.max_drift_um < 1e-12 and static.max_twist_deg < 1e-6  # held in place
    assert dynamic.max_drift_um > 1e3 * static.max_drift_um and math.isfinite(dynamic.max_twist_deg)


def test_a_slower_load_ramp_lags_less_and_the_jump_stays(tmp_path):
    from clayflow.campaigns.tradeoff.stability import load_rate_map, small_load_scene

    fast, slow = load_rate_map(small_load_scene(), (0.25, 4.0), tmp_path / "rate")
    assert slow["n_steps"] > 10 * fast["n_steps"]
    assert slow["median_lag"] < 0.1 * fast["median_lag"], (fast, slow)
    assert slow["end_lag"] < 1e-3
    # the jump over the barrier is not a lag a slower ramp removes
    assert slow["max_lag"] > 0.1 and "load-control-jump" in slow["flags"]
    # the map again over the same folder keeps its finished runs: the same rows, no run again
    logs = sorted((tmp_path / "rate").glob("*/raw/**/log*.lammps"))
    stamps = [p.stat().st_mtime_ns for p in logs]
    assert logs and load_rate_map(small_load_scene(), (0.25, 4.0), tmp_path / "rate") == [fast, slow]
    assert [p.stat().st_mtime_ns for p in logs] == stamps
