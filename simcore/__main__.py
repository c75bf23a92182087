"""Entry point of ``python -m simcore``; see :mod:`simcore.cli`."""

import sys

from simcore.cli import main

if __name__ == "__main__":
    sys.exit(main())
