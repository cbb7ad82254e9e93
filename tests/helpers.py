"""Tolerance helper shared by the tests (written once, tested in test_tolerance_helper)."""

import numpy as np


def assert_close(actual, expected, rel=0.0, abs_=0.0, what="value"):
    """Assert |actual - expected| <= abs_ + rel*|expected| elementwise, with a readable message."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    bound = abs_ + rel * np.abs(expected)
    bad = np.abs(actual - expected) > bound
    assert not bad.any(), (f"{what}: max |diff| {np.abs(actual - expected).max():.3e} exceeds "
                           f"tolerance (rel {rel}, abs {abs_})")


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
