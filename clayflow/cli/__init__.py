"""The ``clayflow`` command line (see :mod:`clayflow.cli.main`)."""

from clayflow.cli.main import main

__all__ = ["main"]
