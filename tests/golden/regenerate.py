"""Rewrite the golden decks after a deliberate deck change: python tests/golden/regenerate.py

Read the diff (git diff tests/golden) line by line before committing it: the golden files are
the reviewed form of what the protocol writes for tests/conftest.py's small_protocol (helpers.small_approach).
"""

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from helpers import small_approach  # noqa: E402

HERE = Path(__file__).parent

if __name__ == "__main__":
    for method in ("dynamic", "static"):
        with tempfile.TemporaryDirectory() as tmp:
            small_approach(rotations=(0.0, 30.0), method=method, scan_points=6).write_deck(tmp)
            for name in ("rot_030.0.lmp", "in.approach.lmp"):
                (HERE / method / name).write_text((Path(tmp) / name).read_text())
