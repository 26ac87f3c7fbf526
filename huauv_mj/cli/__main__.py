"""``python -m huauv_mj.cli``: the ``huauv`` command."""

import sys

from huauv_mj.cli.parser import main

sys.exit(main())
