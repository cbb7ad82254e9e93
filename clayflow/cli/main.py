"""The ``clayflow`` command line: a thin layer over the Python API.

Exit codes: 0 done; 2 bad input or an unusable run folder (nothing run, one-line error);
3 LAMMPS or the simulation failed (what was measured is kept); 4 a calibration ran but did
not reach its target (every iterate is kept); 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys

from clayflow.errors import CalibrationError, ClayflowError, SimulationError

EXIT_BAD_INPUT, EXIT_SIMULATION, EXIT_CALIBRATION, EXIT_INTERRUPTED = 2, 3, 4, 130


def build_parser() -> argparse.ArgumentParser:
    """The ``clayflow`` parser: one module per command group."""
    from clayflow.cli import assembly, calibrate, laws, methods, options, pair, pictures, runs

    parser = options.Parser(prog="clayflow", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for group in (laws, pair, calibrate, methods, assembly, pictures, runs):
        group.add_commands(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except SimulationError as exc:
        print(f"clayflow: simulation failed: {exc}", file=sys.stderr)
        return EXIT_SIMULATION
    except CalibrationError as exc:
        print(f"clayflow: calibration did not reach its target: {exc}", file=sys.stderr)
        return EXIT_CALIBRATION
    except ClayflowError as exc:
        print(f"clayflow: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("clayflow: interrupted; what was measured is kept, rerun the same command to resume",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


if __name__ == "__main__":
    sys.exit(main())
