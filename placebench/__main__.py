"""``python -m placebench`` runs the command line."""

import sys

from placebench.cli import main

sys.exit(main())
