"""Every deck the README and docs commands write is byte-identical to the committed manifest.

``golden/decks.json`` was written by ``golden/deck_commands.py`` from the code before the
restructuring into store/, protocols/pair|assembly/, present/, campaigns/, cli/ (commit
d25fb69): a refactoring that changes a deck fails here. Regenerate it only for a deliberate
change of a deck, and say why in the commit.
"""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "golden"))
from deck_commands import COMMANDS, MANIFEST, write_decks  # noqa: E402


@pytest.mark.lammps
def test_decks_of_the_documented_commands_are_unchanged(tmp_path):
    golden = json.loads(MANIFEST.read_text())
    assert set(golden) == set(COMMANDS)
    written = write_decks(tmp_path)
    for name, files in golden.items():
        changed = sorted(f for f in set(files) | set(written[name])
                         if files.get(f) != written[name].get(f))
        assert not changed, f"{name}: {' '.join(COMMANDS[name])} wrote other decks: {changed}"
