"""``python -m granpde.bench [--quick] [--out DIR]``."""

import sys

from . import main

sys.exit(main())
