"""``python -m flexarm``: the ``flexarm`` command (:func:`flexarm.cli.main`)."""

import sys

from flexarm.cli import main

if __name__ == "__main__":
    sys.exit(main())
