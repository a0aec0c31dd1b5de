"""``python -m vdyn_casadi``: the ``vdyn`` command."""

import sys

from .cli import main

sys.exit(main())
