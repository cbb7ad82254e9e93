"""Every platelet stays a rigid body through every assembly stage kind (the periodic oedometer
too): intra-platelet distances of the snapshots and of ``final.data`` against the build, within 1e-8 relative
(real LAMMPS, 12 platelets of D = 0.15 um). Before the fix, a box-changing stage left them
off by 2 |rate| dt (3e-4 at -0.5 /us) and every later stage kept it."""

import numpy as np
import pytest

from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import IsotropicCompression, OedometricCompression
from clayflow.protocols.assembly.nve import FreeDynamics
from clayflow.protocols.assembly.oedometer import OedometerStages
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.assembly.shear import SampleShear
from clayflow.protocols.runner import run as run_protocol
from clayflow.scenes.assembly import AssemblySpec
from clayflow.scenes.datafile import read_data_state
from helpers import dump_frames, rigidity_error

pytestmark = pytest.mark.lammps
QUIET = dict(progress=lambda text: None)
#: the review's assembly: 12 platelets of D = 0.15 um (732 spheres)
SMALL = dict(n_platelets=12, distribution="fixed", diameters_um=(0.15,), seed=5)
#: snapshots keep 12 significant digits (dump format %.12g): about 1e-10 relative in a distance
TOLERANCE = 1e-8


@pytest.fixture(scope="module")
def stages(tmp_path_factory):
    """Build -> compress-iso -> shear (at a normal stress: the servo) and nve; build (z-walls)
    -> settle -> compress-1d. Returns the run folders and each one's reference build."""
    root = tmp_path_factory.mktemp("rigid")
    run_protocol(BuildAssembly(source=AssemblySpec(solids_fraction=0.04, **SMALL)),
                 root / "cube", **QUIET)
    run_protocol(BuildAssembly(source=AssemblySpec(solids_fraction=0.04, boundary="z-walls",
                                                   box_aspect=(1, 1, 2), **SMALL)),
                 root / "bed", **QUIET)
    chain = {
        "compress-iso": IsotropicCompression(source=str(root / "cube"), n_steps=1000,
                                             strain_rate_per_us=-0.5, dump_every=200),
        "shear": SampleShear(source=str(root / "compress-iso"), n_steps=600, dump_every=200,
                             control="normal-stress", shear_rate_per_us=0.5),
        "nve": FreeDynamics(source=str(root / "compress-iso"), n_steps=400, dump_every=100,
                            temperature_K=3000.0),
        "settle": SettleProtocol(source=str(root / "bed"), n_steps=1000, dump_every=200),
        "compress-1d": OedometricCompression(source=str(root / "settle"), n_steps=600,
                                             strain_rate_per_us=-0.5, dump_every=200),
        "oedometer": OedometerStages(source=str(root / "compress-1d"), stresses_kPa=(0.2, 0.1),
                                     stage_max_steps=600, max_rate_per_us=0.5, dump_every=200),
        # periodic: the z edge servoed on the virial (fix deform/pressure every 2 steps)
        "oedometer-periodic": OedometerStages(source=str(root / "compress-iso"),
                                              stresses_kPa=(0.2, 0.1), stage_max_steps=600,
                                              max_rate_per_us=0.5, dump_every=200),
    }
    for name, protocol in chain.items():
        run_protocol(protocol, root / name, **QUIET)
    reference = {name: root / ("bed" if name in ("settle", "compress-1d", "oedometer") else "cube")
                 for name in chain}
    return root, reference


@pytest.mark.parametrize("stage", ["settle", "compress-1d", "oedometer", "compress-iso", "shear",
                                   "nve", "oedometer-periodic"])
def test_platelets_stay_rigid_in_snapshots_and_final_data(stages, stage):
    root, reference = stages
    ref = read_data_state(reference[stage] / "raw" / "final.data")
    final = read_data_state(root / stage / "raw" / "final.data")
    assert np.abs(final["xyz"] - ref["xyz"]).max() > 1e-3  # the platelets moved: not vacuous
    assert rigidity_error(ref["xyz"], final["xyz"], final["mol"]) < TOLERANCE
    frames = dump_frames(root / stage / "raw" / "dump.lammpstrj.gz")
    assert len(frames) >= 3
    for step, xyz, mol in frames:
        assert rigidity_error(ref["xyz"], xyz, mol) < TOLERANCE, f"snapshot of step {step}"
