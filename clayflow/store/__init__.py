"""Where results live: run folders, the one atomic writer, provenance (standard library only)."""

from .atomic import atomic_path, open_atomic, write_csv, write_gzip, write_json, write_lines, write_text
from .provenance import machine, software_versions
from .runfolder import STATES, RunFolder, check_run_name, load_tag, rotation_tag, statepoint_id

__all__ = ["STATES", "RunFolder", "atomic_path", "check_run_name", "load_tag", "machine",
           "open_atomic", "rotation_tag", "software_versions", "statepoint_id", "write_csv",
           "write_gzip", "write_json", "write_lines", "write_text"]
