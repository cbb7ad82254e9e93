"""A campaign's own run folder: statepoint (what the campaign was asked), status and lock.

A campaign (calibration, sweep, map, the study) writes its iterates as run folders inside its
folder; its own folder is opened like a run's, so two campaigns cannot write one folder at
once, the same campaign rerun resumes (its iterates keep what they ran), and other inputs in
an existing folder are refused rather than mixed.
"""

from __future__ import annotations

import contextlib

from clayflow.errors import CalibrationError, SimulationError
from clayflow.store import RunFolder


@contextlib.contextmanager
def campaign_folder(out_dir, campaign: str, inputs: dict, overwrite: bool = False):
    """Open and lock ``out_dir`` for ``campaign``; the status follows what the block does."""
    with RunFolder.open(out_dir, {"campaign": campaign, **inputs}, overwrite=overwrite,
                        subfolders=False) as folder:
        folder.set_status("running", [])
        try:
            yield folder
        except KeyboardInterrupt:
            folder.set_status("interrupted", [], "interrupted by the user; rerun the same "
                              "command to resume (finished iterates are kept)")
            raise
        except (SimulationError, CalibrationError) as exc:
            folder.set_status("failed", [], str(exc))
            raise
        folder.set_status("complete", [])

