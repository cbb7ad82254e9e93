"""The ``clayflow`` command line: :func:`clayflow.cli.main.main` (one module per command group)."""
