"""Helpers shared by the tests."""


def load_deck(deck_file, deck_dir, out_dir, skip_run=True):
    """A LAMMPS instance that has executed a clayflow deck up to (not including) its run.

    Tests use it to look inside a real run (forces, velocities) where files would round.
    """
    from pathlib import Path

    from clayflow import engine

    Path(out_dir).mkdir(parents=True, exist_ok=True)
    lmp = engine.new_lammps(["-log", "none", "-screen", "none", "-var", "deck", str(deck_dir),
                             "-var", "out", str(out_dir)])
    for line in engine.logical_lines(deck_file):
        if skip_run and line.strip().startswith("run "):
            continue
        lmp.command(line)
    return lmp
