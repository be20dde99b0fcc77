"""``python -m jsblin``: the same as the ``jsblin`` command."""

import sys

from jsblin.cli import main

sys.exit(main())
