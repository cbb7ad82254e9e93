"""Oedometer stages in real LAMMPS (12 platelets of D = 0.15 um, settled, then compressed at a
fixed rate to a void ratio of about 2): the lid servo, the per-stage rate caps planned from an
inertial-number bound, the per-stage table, the equilibrium flag, the rate check, and the
refusals before LAMMPS starts."""

import csv
import json
import math
import re

import numpy as np
import pytest

from clayflow.analysis.assembly import read_record
from clayflow.analysis.oedometer import STAGE_COLUMNS, branches, read_stages
from clayflow.campaigns.rate_check import rate_check
from clayflow.engine.failures import INTERPENETRATION, LOST_ATOMS
from clayflow.errors import AnalysisError, ParameterError, RunFolderError, SimulationError
from clayflow.store import RunFolder
from clayflow.protocols.assembly.compress import OedometricCompression
from clayflow.laws import BarrierWellLaw
from clayflow.protocols.assembly.oedometer import (EDGE_PAIRS_REFUSED, INERTIAL_NUMBER_MAX,
                                                   OedometerStages)
from clayflow.protocols.runner import run as run_protocol
from helpers import settled_walled_bed

pytestmark = pytest.mark.lammps
QUIET = dict(progress=lambda text: None)
#: the servo settings these beds need (the defaults suit denser, larger beds): an inertial
#: number of 0.03 caps the lid at 0.09 /us at 0.5 kPa and 0.13 /us at 1 kPa
SERVO = dict(inertial_max=0.03, gain_per_us=2.0, stress_tolerance=0.05, kinetic_ratio_max=1e-3)


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    """A z-walls bed settled and then compressed at -0.5 /us to e of about 2."""
    root = tmp_path_factory.mktemp("oedometer")
    settled = settled_walled_bed(root, QUIET)
    run_protocol(OedometricCompression(source=str(settled), n_steps=5600,
                                       strain_rate_per_us=-0.5, dump_every=0), root / "pre", **QUIET)
    return root / "pre"


@pytest.fixture(scope="module")
def stages(bed):
    """Loading 0.5 -> 1 kPa, unloading to 0.5 kPa, at most 8000 steps a stage."""
    protocol = OedometerStages(source=str(bed), stresses_kPa=(0.5, 1.0, 0.5),
                               stage_max_steps=8000, **SERVO)
    return protocol, run_protocol(protocol, bed.parent / "oedo", **QUIET)


def test_the_lid_moves_at_its_servo_rate_and_never_faster_than_its_cap(stages, bed, tmp_path):
    """The lid's position is the integral of the servo's rate (1/us of the stage's start height):
    a lid far from its target moves at the cap (a running-mean sample count once halved it), and
    no stage's rate exceeds its cap."""
    protocol, result = stages
    rec = read_record(result.analysis.run_dir / "raw" / "record.dat")
    for k, cap in enumerate(protocol.stage_rate_caps()):
        assert np.abs(rec["lid_rate_per_us"][rec["stage"] == k]).max() <= cap * (1 + 1e-9)
    # the lid 0.05 um above the bed, out of the reach of any sphere: the servo at its cap
    slow = OedometerStages(source=str(bed), stresses_kPa=(0.5,), max_rate_per_us=0.005,
                           lid_gap_um=0.05, stage_max_steps=600, dump_every=0)
    run_protocol(slow, tmp_path / "slow", figures=False, **QUIET)  # no stress to plot
    rec = read_record(tmp_path / "slow" / "raw" / "record.dat")
    assert rec["lid_rate_per_us"][1:] == pytest.approx(-0.005, rel=1e-9)  # at the cap throughout
    speed = (rec["lid_z_um"][-1] - rec["lid_z_um"][1]) / (rec["time_us"][-1] - rec["time_us"][1])
    assert speed / slow.lid_height_um == pytest.approx(-0.005, rel=0.01)


def test_each_stage_is_held_to_its_criterion_or_flagged(stages):
    protocol, result = stages
    table = result.analysis.stages
    assert [s["target_kPa"] for s in table] == [0.5, 1.0, 0.5]
    assert [s["branch"] for s in table] == ["loading", "loading", "unloading"]
    for s in table:
        if s["equilibrium"]:  # the flag is honest: the criterion holds at the stage's end
            assert abs(s["lid_stress_kPa"] - s["target_kPa"]) < 0.05 * s["target_kPa"]
            assert abs(s["floor_stress_kPa"] - s["target_kPa"]) < 0.05 * s["target_kPa"]
            assert s["kinetic_ratio"] < 1e-3
            assert s["steps"] < protocol.stage_max_steps
        else:  # never silently: a stage without equilibrium ran its step limit
            assert s["steps"] == protocol.stage_max_steps
    # the servo reaches every target of this schedule well before the step limit
    assert all(s["equilibrium"] for s in table)
    # unloading lowers the lid stress, and the void ratio does not fall
    assert table[2]["lid_stress_kPa"] < table[1]["lid_stress_kPa"]
    assert table[2]["void_ratio"] >= table[1]["void_ratio"]
    # the side stress of a z-walls box comes from the virial only
    assert all(s["K0_walls"] is None and s["K0_virial"] is not None for s in table)


def test_each_stage_runs_at_its_planned_rate_cap(stages):
    protocol, result = stages
    caps = protocol.stage_rate_caps()
    listed = read_stages(result.analysis.run_dir / "raw" / "stages.dat")
    assert [s["max_rate_per_us"] for s in listed] == pytest.approx(caps, rel=1e-6)
    # the cap grows as the square root of the target: the same inertial number at each
    assert caps[1] / caps[0] == pytest.approx(math.sqrt(2.0), rel=1e-9)
    for s in result.analysis.stages:
        assert s["peak_rate_per_us"] <= s["max_rate_per_us"] * (1 + 1e-9)
        assert s["inertial_number"] <= protocol.inertial_max * (1 + 1e-9)
    # the loose bed's first stage travels at its cap for a while: the bound is what binds
    assert result.analysis.stages[0]["inertial_number"] == pytest.approx(protocol.inertial_max,
                                                                          rel=1e-6)


def test_the_stage_table_summary_and_figure_are_written(stages):
    protocol, result = stages
    folder = result.analysis.run_dir
    with open(folder / "stages.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == STAGE_COLUMNS and len(rows) == 3
    # the fabric of each stage is that of its end state
    for s in result.analysis.stages:
        assert s["fabric_step"] == s["last_step"] and s["coordination"] > 0
    oedo = result.analysis.results["oedometer"]
    assert oedo["Cc"]["stages"] == [0, 1] and oedo["Cs"]["stages"] == [1, 2]
    assert oedo["Cc_over_Cs"] == pytest.approx(oedo["Cc"]["index"] / oedo["Cs"]["index"])
    assert (folder / "figures" / "oedometer.png").stat().st_size > 0
    assert "| stage | branch |" in (folder / "report.md").read_text()


def test_a_stage_given_too_few_steps_is_flagged_not_in_equilibrium(bed, tmp_path):
    protocol = OedometerStages(source=str(bed), stresses_kPa=(2.0, 4.0), stage_max_steps=600,
                               dump_every=0, **SERVO)
    table = run_protocol(protocol, tmp_path / "short", **QUIET).analysis.stages
    assert [s["equilibrium"] for s in table] == [False, False]
    assert [s["steps"] for s in table] == [600, 600]


def test_a_stage_ends_only_once_its_lid_has_stopped(stages, bed, tmp_path):
    protocol, result = stages
    # the creep bound is the lid rate at I = creep_inertial_max, the caps' law at another I
    assert protocol.stage_still_rates() == pytest.approx(
        [c * protocol.creep_inertial_max / protocol.inertial_max
         for c in protocol.stage_rate_caps()], rel=1e-9)
    first = result.analysis.stages[0]
    # a lid that must be stiller than the bed's noise never passes: the stage is flagged
    never = OedometerStages(source=str(bed), stresses_kPa=(0.5,), stage_max_steps=first["steps"],
                            creep_inertial_max=1e-9, dump_every=0, **SERVO)
    flagged = run_protocol(never, tmp_path / "never", **QUIET).analysis.stages[0]
    assert not flagged["equilibrium"] and flagged["steps"] == first["steps"]
    # without the bound (I of 1: any lid rate) the same stage ends no later
    free = OedometerStages(source=str(bed), stresses_kPa=(0.5,), stage_max_steps=8000,
                           creep_inertial_max=1.0, dump_every=0, **SERVO)
    ended = run_protocol(free, tmp_path / "free", **QUIET).analysis.stages[0]
    assert ended["equilibrium"] and ended["steps"] <= first["steps"]


@pytest.mark.parametrize("changes, name", [
    (dict(stresses_kPa=()), "stresses_kPa"),
    (dict(stresses_kPa=(1.0, -2.0)), "stresses_kPa"),
    (dict(stresses_kPa=(1.0, 500.0)), "stresses_kPa"),  # above what the lid wall carries
    (dict(check_every=0), "check_every"),
    (dict(stage_max_steps=250), "stage_max_steps"),
    (dict(checkpoint_every=100), "checkpoint_every"),
    (dict(stress_tolerance=1.5), "stress_tolerance"),
    (dict(creep_inertial_max=0.0), "creep_inertial_max"),
])
def test_bad_input_is_refused_before_lammps_starts(bed, tmp_path, changes, name):
    with pytest.raises(ParameterError, match=name):
        run_protocol(OedometerStages(source=str(bed), **changes), tmp_path / "bad", **QUIET)
    assert not (tmp_path / "bad" / "raw" / "record.dat").exists()


def test_planned_caps_follow_the_inertial_bound_and_a_given_cap_overrides_them(bed):
    planned = OedometerStages(source=str(bed), stresses_kPa=(1.0, 4.0, 16.0))
    caps = planned.stage_rate_caps()
    for cap, target in zip(caps, planned.stresses_kPa):
        assert planned.inertial_number(cap, target) == pytest.approx(planned.inertial_max)
    assert caps[2] / caps[0] == pytest.approx(4.0)
    assert f"inertial number of at most {INERTIAL_NUMBER_MAX:g}" in planned.plan.reasons["lid_rate_caps"]
    half = OedometerStages(source=str(bed), stresses_kPa=(1.0, 4.0, 16.0), rate_scale=0.5)
    assert half.stage_rate_caps() == pytest.approx([0.5 * c for c in caps])
    assert half.deck_values()["gain"] == pytest.approx(0.5 * planned.gain_per_us)
    given = OedometerStages(source=str(bed), stresses_kPa=(1.0, 4.0), max_rate_per_us=0.07)
    assert given.stage_rate_caps() == [0.07, 0.07]
    assert "0.07 /us for every stage (given)" in given.plan.reasons["lid_rate_caps"]
    for bad in (dict(inertial_max=0.0), dict(rate_scale=-1.0), dict(max_rate_per_us=0.0)):
        with pytest.raises(ParameterError):
            OedometerStages(source=str(bed), **bad).check()


def test_density_scaling_keeps_the_physical_rate_and_reports_the_scaled_inertial_number(
        bed, tmp_path):
    """S = 100: the caps keep the physical loading rate (the larger timestep is the gain), the
    stage table reports I with the scaled density (10 x the true one's) beside the true one,
    the stage files hold the masses the run integrated, and a stage restarted from one of
    them at S = 1 gets the true masses back."""
    true = OedometerStages(source=str(bed), stresses_kPa=(0.5, 1.0), stage_max_steps=600,
                           dump_every=0, **SERVO)
    scaled = true.with_(density_scale=100.0)
    assert scaled.stage_rate_caps() == true.stage_rate_caps()
    assert scaled.plan.timestep_us == pytest.approx(10.0 * true.plan.timestep_us, rel=1e-12)
    assert "the caps keep the physical loading rate" in scaled.plan.reasons["lid_rate_caps"]
    result = run_protocol(scaled, tmp_path / "s100", **QUIET)
    stages = result.analysis.stages
    assert len(stages) == 2 and all(s["peak_rate_per_us"] > 0 for s in stages)
    for s in stages:
        assert s["inertial_number_scaled"] == pytest.approx(10.0 * s["inertial_number"], rel=1e-12)
        assert s["peak_rate_per_us"] <= s["max_rate_per_us"] * (1 + 1e-9)
    assert "| I scaled |" in (tmp_path / "s100" / "report.md").read_text()
    # the stage file's masses are the run's (100 x): restarted at S = 1 the deck divides them
    again = OedometerStages(source=str(tmp_path / "s100"), start_stage=0, stresses_kPa=(1.0,),
                            stage_max_steps=600, dump_every=0, **SERVO)
    assert again.start.density_scale == 100.0
    again.write_deck(tmp_path / "again")
    deck = (tmp_path / "again" / "in.assembly-oedometer.lmp").read_text()
    assert "variable        mass_scaled atom mass*0.01\n" in deck
    assert deck.index("set             group all mass v_mass_scaled") < deck.index("\nfix ")


def test_the_rate_check_reruns_each_stage_at_half_the_rate_from_the_same_state(bed, tmp_path):
    protocol = OedometerStages(source=str(bed), stresses_kPa=(0.5, 1.0), stage_max_steps=8000,
                               dump_every=0, **SERVO)
    # the planned stages on 2 MPI ranks (mpirun), the half-rate stages in one-rank workers
    summary = rate_check(protocol, tmp_path / "rc", tolerance=0.02, progress=lambda text: None,
                         nprocs=2)
    costs = [json.loads((tmp_path / "rc" / name / "summary.json").read_text())["costs"]["procs"]
             for name in ("rate-1", "rate-0.5/stage-0")]
    assert costs == [2, 1]
    full = read_stages(tmp_path / "rc" / "rate-1" / "raw" / "stages.dat")
    half = [read_stages(tmp_path / "rc" / "rate-0.5" / f"stage-{k}" / "raw" / "stages.dat")[0]
            for k in range(2)]
    assert [s["max_rate_per_us"] for s in half] == pytest.approx(
        [0.5 * s["max_rate_per_us"] for s in full], rel=1e-6)
    # stage 1 at half the rate started where stage 0 of the planned run ended
    second = OedometerStages(source=str(tmp_path / "rc" / "rate-1"), start_stage=0,
                             stresses_kPa=(1.0,), **SERVO)
    assert second.lid_start_um == pytest.approx(
        float((tmp_path / "rc" / "rate-1" / "raw" / "stage0.lid").read_text()))
    # the control: the same stage alone at 0.98 x the rates, from the same state
    near = [read_stages(tmp_path / "rc" / "rate-0.98" / f"stage-{k}" / "raw" / "stages.dat")[0]
            for k in range(2)]
    assert [s["max_rate_per_us"] for s in near] == pytest.approx(
        [0.98 * s["max_rate_per_us"] for s in full], rel=1e-6)

    def table(name):
        with open(tmp_path / "rc" / name / "stages.csv") as f:
            return list(csv.DictReader(f))

    full_rows = table("rate-1")
    half_rows = [table(f"rate-0.5/stage-{k}")[0] for k in range(2)]
    near_rows = [table(f"rate-0.98/stage-{k}")[0] for k in range(2)]
    for row, a, h, n in zip(summary["rows"], full_rows, half_rows, near_rows):
        e, e_half, e_near = (float(x["void_ratio"]) for x in (a, h, n))
        assert row["rate_effect"] == pytest.approx(abs(e_half - e_near) / (1 + e_near), rel=1e-9)
        assert row["near_rate_difference"] == pytest.approx(abs(e_near - e) / (1 + e), rel=1e-9)
        settled = a["equilibrium"] == h["equilibrium"] == n["equilibrium"] == "True"
        assert row["passed"] == (settled and row["rate_effect"] <= 0.02)
    # from the same loose bed both lids start at their caps: the half-rate stage's peak I is half
    assert float(half_rows[0]["inertial_number"]) == pytest.approx(
        0.5 * float(full_rows[0]["inertial_number"]), rel=0.02)
    assert summary["passed"] == all(r["passed"] for r in summary["rows"])
    report = (tmp_path / "rc" / "report.md").read_text()
    assert "| stage | branch |" in report and "near-rate difference" in report
    assert (tmp_path / "rc" / "figures" / "rate_check.png").stat().st_size > 0


def test_a_stage_started_from_the_stage_before_ends_where_the_whole_run_did(stages, tmp_path):
    # the state a stage ends in (data file and lid) is enough to go on from: stage 1 rerun at
    # the same rates from stage 0's end state ends in the same state as the whole run's, to
    # round-off (the rate check's reruns rest on it: they differ from the planned stage by
    # their rate only)
    protocol, result = stages
    again = OedometerStages(source=str(result.analysis.run_dir), start_stage=0,
                            stresses_kPa=(protocol.stresses_kPa[1],), stage_max_steps=8000,
                            dump_every=0, **SERVO)
    replay = run_protocol(again, tmp_path / "replay", **QUIET).analysis.stages[0]
    whole = result.analysis.stages[1]
    assert replay["equilibrium"] and whole["equilibrium"]
    assert replay["steps"] == whole["steps"]
    for name in ("void_ratio", "K0_virial", "lid_stress_kPa", "floor_stress_kPa"):
        assert replay[name] == pytest.approx(whole[name], rel=1e-9)
    with pytest.raises(RunFolderError, match="stage7.data"):
        OedometerStages(source=str(result.analysis.run_dir), start_stage=7).check()


@pytest.mark.parametrize("backend", ["granular", "plugin"])
def test_a_frictional_stage_started_from_the_stage_before_keeps_its_springs(bed, tmp_path,
                                                                            backend):
    """With a tangential law each stage also writes ``stage<k>.restart`` (the springs, which a
    data file cannot hold), and a stage started from stage k - 1 reads it: the replay ends
    where the whole run did. Measured (Coulomb k_t 20 nN/um, mu_s 0.3, 3000-step stages):
    equal to the last digit written, both backends. The same replay from the data file alone
    (the springs dropped; granular) ends 3.4e-4 apart in e, 9e-3 in the lid stress, 0.16 in the
    floor stress and 0.44 in K0 (relative), so the check can fail."""
    if backend == "plugin":
        from clayflow.engine import plugin
        from clayflow.errors import PluginBuildError
        try:
            plugin.build_plugin()
        except PluginBuildError as exc:
            pytest.skip(f"the clayflow/table plugin cannot be built here: {exc}")
    from clayflow.laws import TangentialLaw
    import shutil

    kw = dict(stage_max_steps=3000, dump_every=0, tangential=TangentialLaw("coulomb", 20.0, 0.3),
              tangential_backend=backend, **SERVO)
    whole = run_protocol(OedometerStages(source=str(bed), stresses_kPa=(0.5, 1.0), **kw),
                         tmp_path / "whole", **QUIET).analysis.stages
    raw = tmp_path / "whole" / "raw"
    assert sorted(p.name for p in raw.glob("*.restart")) == ["final.restart", "stage0.restart",
                                                             "stage1.restart"]
    again = OedometerStages(source=str(tmp_path / "whole"), start_stage=0, stresses_kPa=(1.0,), **kw)
    assert again.start.restart_file == raw / "stage0.restart"
    assert "restart_sha256" in again.start.reference
    replay = run_protocol(again, tmp_path / "replay", **QUIET).analysis.stages[0]
    names = ("void_ratio", "K0_virial", "lid_stress_kPa", "floor_stress_kPa")
    assert replay["steps"] == whole[1]["steps"]
    for name in names:
        assert replay[name] == pytest.approx(whole[1][name], rel=1e-9)
    if backend == "plugin":
        return
    # the same replay without the restart file: the springs start from zero
    shutil.copytree(tmp_path / "whole", tmp_path / "data-only")
    for path in (tmp_path / "data-only" / "raw").glob("*.restart"):
        path.unlink()
    dropped = OedometerStages(source=str(tmp_path / "data-only"), start_stage=0,
                              stresses_kPa=(1.0,), **kw)
    assert dropped.start.restart_file is None
    lost = run_protocol(dropped, tmp_path / "dropped", **QUIET).analysis.stages[0]
    assert max(abs(lost[n] - whole[1][n]) / abs(whole[1][n]) for n in names) > 1e-4


def test_platelets_pushed_through_each_other_get_the_assembly_hint(bed, tmp_path):
    # a table that starts just inside contact: the compressed bed's first deep overlap fails
    protocol = OedometricCompression(source=str(bed), n_steps=4000, strain_rate_per_us=-0.5,
                                     table_r_min_um=0.0395, dump_every=0)
    with pytest.raises(SimulationError, match="load more slowly") as caught:
        run_protocol(protocol, tmp_path / "through", nprocs=2, **QUIET)  # under mpirun
    assert "stop the approach earlier" not in str(caught.value)
    # the run folder, not the deck folder mpirun ran in
    assert f"run folder: {(tmp_path / 'through').resolve()} (" in str(caught.value) or \
        f"run folder: {tmp_path / 'through'} (" in str(caught.value)
    status = RunFolder(tmp_path / "through").status
    assert status["state"] == "failed" and "load more slowly" in status["message"]


def test_atoms_lost_from_a_walled_box_get_the_wall_hint(bed):
    # a sphere that crosses a side wall at the box face in one step is lost before the wall's
    # own check sees it (200 platelets at 100 kPa, epsilon 50: benchmarks/oedometer_large.py)
    fix = OedometerStages(source=str(bed), stresses_kPa=(1.0,)).failure_fix(LOST_ATOMS)
    assert "through a wall" in fix and "epsilon 50 fJ/um^2" in fix and "--wall-epsilon" in fix
    assert "--inertial-max" in OedometerStages(source=str(bed)).failure_fix(INTERPENETRATION)
    assert OedometerStages(source=str(bed)).failure_fix("something else") is None


def test_edge_contacts_past_their_capacity_are_refused_and_near_it_warned(bed, caplog):
    # D = 0.15 um: mean face area 0.6495 D^2 = 0.0146 um^2; one default edge pair carries
    # 23.47 nN/um x (0.044 - 0.02) um = 0.563 nN at the table's inner end
    walls = dict(wall_epsilon_fJ_per_um2=2000.0)
    default = OedometerStages(source=str(bed), stresses_kPa=(1.0, 400.0), **walls)
    edge = default.edge_capacity()
    assert edge["pair_capacity_nN"]["edge-edge"] == pytest.approx(0.5632, abs=2e-4)
    assert edge["mean_face_area_um2"] == pytest.approx(3 * math.sqrt(3) / 8 * 0.15 ** 2, rel=0.02)
    assert edge["refused_kPa"] == pytest.approx(
        EDGE_PAIRS_REFUSED * 0.5632 / edge["mean_face_area_um2"], rel=1e-3)
    with pytest.raises(ParameterError, match="edge contacts about") as refused:
        default.check()
    assert "--edge-edge-param contact_stiffness_nN_per_um=" in str(refused.value)
    stiff_core = BarrierWellLaw(contact_stiffness_nN_per_um=4 * 23.4667)
    stiff = OedometerStages(source=str(bed), stresses_kPa=(1.0, 400.0), edge_face_law=stiff_core,
                            edge_edge_law=stiff_core, **walls)
    assert stiff.edge_capacity()["pair_capacity_nN"]["edge-face"] == pytest.approx(
        4 * 0.5632, rel=1e-3)
    with caplog.at_level("WARNING", logger="clayflow"):
        checked = stiff.check()  # 400 kPa is 2.6 pairs' worth: warned, not refused
    assert checked["edge_contacts"]["warning"] and "edge contacts: at 400 kPa" in caplog.text
    assert "stiffen the edge laws' contact core" in stiff.failure_fix(INTERPENETRATION)
    assert OedometerStages(source=str(bed), stresses_kPa=(1.0, 10.0)).edge_warning() is None


def test_a_stronger_wall_carries_a_higher_stress(bed):
    weak = OedometerStages(source=str(bed), stresses_kPa=(200.0,))
    with pytest.raises(ParameterError, match="wall_epsilon"):
        weak.check()
    strong = OedometerStages(source=str(bed), stresses_kPa=(200.0,), wall_epsilon_fJ_per_um2=200.0)
    assert strong.stress_capacity_kPa()["wall_kPa"] == pytest.approx(
        4 * weak.stress_capacity_kPa()["wall_kPa"])
    strong.check()


def test_the_rate_checks_verdict_weighs_the_rate_effect_against_a_near_rate():
    from clayflow.analysis.oedometer import rate_check_rows

    def stage(k, e, **more):
        return {"stage": k, "branch": "loading", "target_kPa": 2.0, "void_ratio": e,
                "equilibrium": True, "K0_walls": 0.5, "K0_virial": 0.6, "steps": 100,
                "inertial_number": 0.005, **more}

    failed = {**stage(4, math.nan), "equilibrium": False,
              "failure": "two spheres came closer than the start of the pair table"}
    # planned, half rate, near rate: the rate effect half against near, the near-rate
    # difference near against planned (1 + e = 2)
    full = [stage(k, 1.0) for k in range(5)]
    half = [stage(0, 1.008), stage(1, 1.03), stage(2, 1.03), stage(3, 1.0), failed]
    near = [stage(0, 1.0), stage(1, 1.002), stage(2, 0.96), stage(3, 1.0, equilibrium=False),
            stage(4, 1.0)]
    rows = rate_check_rows(full, half, near, 0.005)
    assert [r["verdict"] for r in rows] == ["passed", "failed", "unresolved", "failed", "failed"]
    assert [r["rate_effect"] for r in rows[:3]] == pytest.approx(
        [0.008 / 2, 0.028 / 2.002, 0.07 / 1.96])
    assert [r["near_rate_difference"] for r in rows[:3]] == pytest.approx([0.0, 0.001, 0.02])
    assert [r["stable"] for r in rows] == [True, True, False, True, True]
    # reruns that agree pass however far both are from the planned stage (a path that a 2 %
    # change of rate already moves), and say the stage is not stable
    apart = rate_check_rows(full[:1], [stage(0, 1.052)], [stage(0, 1.05)], 0.005)[0]
    assert apart["passed"] and not apart["stable"]
    assert not rows[4]["passed"] and "pair table" in rows[4]["failure_half_rate"]
    assert math.isnan(rows[4]["rate_effect"]) and rows[0]["failure_half_rate"] == ""


def test_branches_name_loading_unloading_and_reloading():
    assert branches([1, 2, 4, 2, 1, 2, 4, 8]) == ["loading", "loading", "loading", "unloading",
                                                  "unloading", "reloading", "reloading", "loading"]


def test_stage_lists_without_caps_are_read_and_broken_ones_refused(tmp_path):
    listed = tmp_path / "stages.dat"
    listed.write_text("# stage target_kPa first_step last_step equilibrium\n0 1 0 100 1\n")
    (stage,) = read_stages(listed)  # a run from before the stages had caps of their own
    assert math.isnan(stage["max_rate_per_us"]) and stage["equilibrium"] and stage["last_step"] == 100
    listed.write_text("0 1 2\n")
    with pytest.raises(AnalysisError, match="stage line"):
        read_stages(listed)


def test_the_normal_laws_and_walls_carry_the_lid_stress_of_a_frictionless_stage(stages,
                                                                                tmp_path):
    """Love-Weber on a stage's end state (clayflow.analysis.contact_stress): the walls' mean
    traction from the wall law is the lid stress LAMMPS measured, and without friction the
    normal laws and the walls (branch vectors from the platelets' centres) carry all of it,
    vertically and horizontally."""
    from clayflow.analysis.contact_stress import deck_tables, law_stress, oedometer_walls
    from clayflow.scenes.datafile import read_data_state

    protocol, result = stages
    run = result.analysis.run_dir
    start = json.loads((run / "summary.json").read_text())["start"]
    tables = deck_tables(run / "deck" / "in.assembly-oedometer.lmp")
    for row in result.analysis.stages:
        k = row["stage"]
        state = read_data_state(run / "raw" / f"stage{k}.data")
        lo, hi = np.array(state["box_lo"]), np.array(state["box_hi"])
        lid = float((run / "raw" / f"stage{k}.lid").read_text())
        walls = oedometer_walls(lo, hi, start["floor_z_um"], lid, False,
                                protocol.wall_epsilon_fJ_per_um2, 0.5 * start["thickness_um"])
        volume = start["solid_volume_um3"] / row["solids_fraction"]
        found = law_stress(state["xyz"], [*(hi - lo), 90, 90, 90], state["mol"], state["types"],
                           start["periodic"], tables, volume, walls)
        boundary, carried = np.array(found["boundary_kPa"]), np.array(found["bodies_kPa"])
        # measured: 3.6e-4, 2.4e-4 and 1e-5 relative; carried 4e-3, 8e-5 and 2e-4 short
        assert boundary[2, 2] == pytest.approx(row["lid_stress_kPa"], rel=2e-3)
        assert carried[2, 2] == pytest.approx(boundary[2, 2], rel=1e-2)
        shares = [np.array(found[law]["stress_kPa"])[2, 2] for law in ("FF", "EF", "EE")]
        walls_share = np.array(found["walls_kPa"])[2, 2]
        assert sum(shares) + walls_share == pytest.approx(carried[2, 2], rel=1e-12)
        assert walls_share > 0.0 and found["EF"]["repulsive_pairs"] > 0
    # per stage, as the benchmark reads it: with periodic sides the horizontal reference is
    # the virial (over the bed's volume; the z walls push no x or y), which the normal laws
    # carry too (measured 4e-4, 1.5e-2 and 1.2e-2)
    from clayflow.analysis.contact_stress import oedometer_law_stresses

    rows = oedometer_law_stresses(run)
    assert [r["normal_v"] for r in rows] == pytest.approx([1.0] * len(rows), abs=1e-2)
    assert [r["normal_h"] for r in rows] == pytest.approx([1.0] * len(rows), abs=3e-2)
    # the granular backend splits the normal law between two pair styles: refused
    deck = (run / "deck" / "in.assembly-oedometer.lmp").read_text()
    granular = tmp_path / "granular.lmp"
    granular.write_text(re.sub(r"pair_style\s+table linear (\d+)",
                               r"pair_style      hybrid/overlay table linear \1 granular", deck))
    with pytest.raises(AnalysisError, match="granular backend"):
        deck_tables(granular)
