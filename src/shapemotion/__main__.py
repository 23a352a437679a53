"""``python -m shapemotion`` runs the command-line interface."""

import sys

from shapemotion.cli import main

sys.exit(main())
