"""``python -m clayflow.cli``: the command line."""

import sys

from clayflow.cli.main import main

sys.exit(main())
