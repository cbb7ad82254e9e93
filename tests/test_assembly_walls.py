"""Walled assemblies in real LAMMPS (12 platelets of D = 0.15 um): the 1-D compression's floor
stays fixed in the lab frame and its floor and lid stresses differ only by what the bed's
inertia and drag carry."""

import json

import numpy as np
import pytest

from clayflow.analysis.assembly import read_record
from clayflow.protocols.assembly.compress import OedometricCompression
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.runner import run as run_protocol
from helpers import settled_walled_bed

pytestmark = pytest.mark.lammps
QUIET = dict(progress=lambda text: None)


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    """A settled z-walls bed (floor and lid, periodic sides)."""
    return settled_walled_bed(tmp_path_factory.mktemp("walls"), QUIET)


def test_the_floor_stays_and_floor_and_lid_stresses_differ_only_by_inertia_and_drag(bed, tmp_path):
    protocol = OedometricCompression(source=str(bed), n_steps=600, strain_rate_per_us=-0.5,
                                     record_every=1, dump_every=0)
    result = run_protocol(protocol, tmp_path / "oedo", **QUIET)
    rec = read_record(tmp_path / "oedo" / "raw" / "record.dat")
    assert np.ptp(rec["floor_z_um"]) == 0.0  # the floor is fixed in the lab frame ...
    assert rec["floor_z_um"][0] == json.loads((bed / "deck" / "assembly.json").read_text())["floor_z_um"]
    travel = rec["lid_z_um"][0] - rec["lid_z_um"][-1]
    assert travel == pytest.approx(-protocol.strain_rate_per_us * protocol.lid_height_um
                                   * 598 * protocol.plan.timestep_us, rel=1e-9)  # ... the lid moves
    later = rec["step"] >= 300
    assert rec["lid_stress_kPa"][later].mean() > 0.05  # the lid does press on the bed
    # momentum balance of the bed over the second half (a row every step): floor + lid + drag
    # forces = the change of its z momentum P; the drag of fix viscous is -P / damping time
    t, p = rec["time_us"][later], rec["bed_pz_pg_um_per_us"][later]
    area = rec["lx_um"][0] * rec["ly_um"][0]
    tau = protocol.damping_time_us
    walls = np.trapezoid(rec["floor_force_nN"][later] + rec["lid_force_nN"][later], t)
    inertia_and_drag = p[-1] - p[0] + np.trapezoid(p, t) / tau
    difference = np.trapezoid(rec["floor_stress_kPa"][later] - rec["lid_stress_kPa"][later], t)
    assert abs(difference) > 0.01 * (t[-1] - t[0])  # the drag shows: the check is not vacuous
    assert walls == pytest.approx(inertia_and_drag, rel=0.1)
    assert difference * area == pytest.approx(walls, rel=1e-6)  # stresses = forces / area
    # the floor never pushes the bed up against the drag: the bed's momentum is downwards
    assert p.mean() < 0.0
    # one sample volume in both stages (floor to the top sphere surface while the lid is above
    # it) and one solid volume (the build's union of spheres): the void ratio carries over
    settle = read_record(bed / "raw" / "record.dat")
    assert rec["void_ratio"][0] == pytest.approx(settle["void_ratio"][-1], rel=1e-9)
    start = json.loads((bed / "deck" / "assembly.json").read_text())
    assert rec["sample_volume_um3"][0] * rec["solids_fraction"][0] == pytest.approx(
        start["solid_volume_um3"], rel=1e-9)
    assert start["solid_volume_um3"] > 1.9 * start["nominal_solid_volume_um3"]  # D = 0.15 um
    summary = result.analysis.summary()["compression"]
    assert summary["stress_column"] == "lid_stress_kPa"
    assert summary["floor_stress_final_kPa"] == pytest.approx(rec["floor_stress_kPa"][-1])


def test_two_ranks_split_a_settled_bed_across_gravity(bed, tmp_path):
    """settle --np 2: the processor grid never cuts along z (LAMMPS chose 1 x 1 x 2 for this
    1:1:2 box, and the settled bed sat on the lower rank); the atoms per rank are reported."""
    result = run_protocol(SettleProtocol(source=str(bed), n_steps=400, dump_every=0),
                          tmp_path / "settle-np2", nprocs=2, **QUIET)
    log = (tmp_path / "settle-np2" / "raw" / "log.lammps").read_text()
    assert "2 by 1 by 1 MPI processor grid" in log or "1 by 2 by 1 MPI processor grid" in log
    counts = result.analysis.costs["atoms_per_rank"]
    assert counts["max"] + counts["min"] == 732  # two ranks, every sphere
    assert counts["max"] <= 2 * counts["min"]
    report = (tmp_path / "settle-np2" / "report.md").read_text()
    assert f"most {counts['max']}, fewest {counts['min']}" in report
