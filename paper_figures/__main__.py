"""Entry point of ``python -m paper_figures`` (see :mod:`paper_figures.cli`)."""

from __future__ import annotations

import sys

from paper_figures.cli import main

if __name__ == "__main__":
    sys.exit(main())
