"""Placeholder: ``export-lammps``/``compare-lammps`` subcommands (issue 7)."""

from __future__ import annotations

import argparse


def add_cli(sub: argparse._SubParsersAction) -> None:
    """Register the LAMMPS subcommands (none yet)."""
