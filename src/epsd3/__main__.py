"""``python -m epsd3``: the same as the ``epsd3`` console command."""

import sys

from epsd3.cli import main

sys.exit(main())
