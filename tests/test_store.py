"""The store: statepoint ids the same on every machine, edited statepoints refused, folders
without a status, campaign folders locked like run folders, atomic writes."""

import json

import pytest

from clayflow.campaigns.folder import campaign_folder
from clayflow.errors import RunFolderError
from clayflow.store import RunFolder, atomic_path, write_text

INPUTS = {"protocol": "shear", "loads_nN": [0.0, 1.0]}


def test_the_id_hashes_the_inputs_not_what_the_machine_resolved(tmp_path):
    """The backend's reason names the compiler's error where there is none: it must not
    change the id (it did: the reason was hashed with the inputs)."""
    here = {"backend": {"requested": "auto", "backend": "plugin", "reason": "built with g++ 12"}}
    there = {"backend": {"requested": "auto", "backend": "plugin", "reason": "built with g++ 14"}}
    with RunFolder.open(tmp_path / "a", INPUTS, resolved=here) as a:
        first = a.statepoint["id"]
    with RunFolder.open(tmp_path / "b", INPUTS, resolved=there) as b:
        assert b.statepoint["id"] == first
    with RunFolder.open(tmp_path / "a", INPUTS, resolved=there):  # same choice: resumes
        pass
    fallback = {"backend": {"requested": "auto", "backend": "granular", "reason": "no compiler"}}
    with pytest.raises(RunFolderError, match="resolves the same inputs"):
        RunFolder.open(tmp_path / "a", INPUTS, resolved=fallback)


def test_an_edited_statepoint_is_refused_when_read(tmp_path):
    with RunFolder.open(tmp_path / "run", INPUTS):
        pass
    path = tmp_path / "run" / "statepoint.json"
    data = json.loads(path.read_text())
    data["inputs"]["loads_nN"] = [5.0]
    path.write_text(json.dumps(data))
    with pytest.raises(RunFolderError, match="changed after the run was made"):
        RunFolder(tmp_path / "run").statepoint


def test_a_folder_without_a_status_is_created_not_running(tmp_path):
    with RunFolder.open(tmp_path / "run", INPUTS) as folder:
        assert folder.status["state"] == "created"
    (tmp_path / "run" / "status.json").unlink()
    assert RunFolder(tmp_path / "run").status["state"] == "created"


def test_a_campaign_folder_is_locked_and_records_how_it_ended(tmp_path):
    with campaign_folder(tmp_path / "cal", "calibrate-normal", {"tolerance": 0.005}):
        with pytest.raises(RunFolderError, match="in use by another process"):
            with campaign_folder(tmp_path / "cal", "calibrate-normal", {"tolerance": 0.005}):
                pass
        assert RunFolder(tmp_path / "cal").status["state"] == "running"
    assert RunFolder(tmp_path / "cal").status["state"] == "complete"
    assert not (tmp_path / "cal" / "deck").exists()  # a campaign's runs have their own folders
    with pytest.raises(RunFolderError, match="other inputs"):
        with campaign_folder(tmp_path / "cal", "calibrate-normal", {"tolerance": 0.01}):
            pass


def test_an_atomic_write_that_fails_leaves_the_old_file(tmp_path):
    path = write_text(tmp_path / "report.md", "old\n")
    with pytest.raises(RuntimeError):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert path.read_text() == "old\n"
    assert not list(tmp_path.glob("*.tmp"))


def test_figures_pictures_and_target_csvs_replace_their_file_whole(tmp_path):
    """They write a temporary file and rename it over the old one (a new inode), so a kill
    mid-write leaves the old file, not half of a new one; no temporary file is left."""
    from matplotlib.figure import Figure

    from clayflow.laws.targets import shape_target
    from clayflow.present.figures import save_figure
    from clayflow.present.pictures import save_picture

    def written(path, write):
        path.write_text("old")
        before = path.stat().st_ino
        write(path)
        assert path.stat().st_ino != before and path.read_bytes() != b"old", path.name

    def figure():
        fig = Figure()
        fig.add_subplot().plot([0.0, 1.0], [0.0, 1.0])
        return fig

    written(tmp_path / "curve.png", lambda p: save_figure(figure(), p))
    (tmp_path / "scene.png").write_text("old")
    written(tmp_path / "scene.svg", lambda p: save_picture(figure(), p))
    assert (tmp_path / "scene.png").read_bytes()[:4] == b"\x89PNG"
    written(tmp_path / "target.csv", shape_target().write_csv)
    assert (tmp_path / "target.csv").read_text().startswith("h_um,force_nN")
    assert not list(tmp_path.glob("*.tmp"))
