"""``python -m flexarm``: the ``flexarm`` command (:func:`flexarm.cli.main`)."""

import sys

from flexarm.cli import main

sys.exit(main())
