"""The in-process engine: resumed runs (``run N upto``) are chunked like plain runs, a run that
ends early is not continued, and the LAMMPS failures of rigid bodies are translated."""

import pytest

from clayflow import engine
from clayflow.errors import SimulationError

DECK = """units lj
atom_style atomic
lattice fcc 0.8442
region box block 0 3 0 3 0 3
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 87287 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0 2.5
fix 1 all nve
variable e equal elaplong
run 30
fix rec all print 10 "$(step) $(elaplong)" file {out} screen no
{extra}
"""


@pytest.mark.lammps
@pytest.mark.parametrize("extra,expected", [
    ("run 100 upto start 0", "100 100"),  # a resumed run: up to step 100, counted from 0
    ("run 100 upto", "100 70"),
    ("fix stop all halt 10 v_e > 45 error continue\nrun 200", "80 50"),  # ended early
])
def test_chunked_runs_end_where_lmp_would(tmp_path, extra, expected):
    deck = tmp_path / "in.lmp"
    deck.write_text(DECK.format(extra=extra, out=tmp_path / "end.txt"))
    chunks = []
    engine.run_deck(deck, {}, tmp_path / "log.lammps", chunk_steps=20,
                    on_chunk=lambda p: chunks.append(p.step))
    assert (tmp_path / "end.txt").read_text().strip().splitlines()[-1] == expected
    assert len(chunks) >= 3  # it was chunked


def test_lammps_failures_of_rigid_bodies_are_translated():
    for message, words in [
        ("ERROR on proc 0: Rigid body atoms 586 592 missing on proc 0 at step 0", "ghost cutoff"),
        ("ERROR: Non-numeric atom coords - simulation unstable", "blew up"),
        ("ERROR: Particle on or inside fix wall surface", "wall_stiffness"),
        ("ERROR: Rigid fixes must come before any box changing fix", "order"),
    ]:
        error = engine.translate_error(message)
        assert isinstance(error, SimulationError) and words in str(error), message
