"""The wheel ships every subpackage and data file the code uses (CI installs it non-editable)."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    on_disk = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "clayflow").rglob("__init__.py")}
    assert on_disk <= listed, sorted(on_disk - listed)


def test_the_library_files_match_the_package_data_patterns():
    import fnmatch
    import json

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = config["package-data"]["clayflow.potentials"]
    library = json.loads((ROOT / "potentials" / "library.json").read_text())
    files = [entry[key] for entry in library.values()
             for key in ("file", "target", "calibration", "curves") if key in entry]
    assert files
    for name in files:
        assert (ROOT / "potentials" / name).exists(), name
        assert any(fnmatch.fnmatch(name, pattern) for pattern in patterns), name
