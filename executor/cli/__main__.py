"""``python -m executor.cli``: the same as the ``bimanual`` command."""

import sys

from executor.cli import main

sys.exit(main())
