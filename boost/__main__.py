"""``python -m boost``: see :mod:`boost.cli`."""

import sys

from boost.cli import main

if __name__ == "__main__":
    sys.exit(main())
