"""The folder of finished study-size runs the full tier reads (the CLI's ``--study DIR``).

Shared by :mod:`paper_figures.dem_data` (which reads the runs) and :mod:`paper_figures.core`
(which writes the command line that regenerates a figure).

Examples
--------
>>> use_study_folder(None); STUDY_FOLDER
[]
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["STUDY_FOLDER", "use_study_folder"]

#: finished study-size runs used by the full tier instead of the cache/sweep (set by
#: :func:`use_study_folder`, the CLI's ``--study DIR``): the folder, or None
STUDY_FOLDER: list[Path] = []


def use_study_folder(folder: str | Path | None) -> None:
    """Read study-size runs from ``folder`` (the layout that ``python -m validation study
    --out folder`` links: ``folder/<scene>/<value>/result.npz``) for the full tier; None:
    stop doing so.

    Runs of the full tier found there are read instead of being taken from the cache or
    computed; runs of a scene that has a folder there but lacks the value are **left out**
    of the figure (and listed as such in its caption) rather than computed — a study run
    takes tens of minutes.  Scenes without a folder there go through the cache as usual.

    Examples
    --------
    >>> use_study_folder(None); STUDY_FOLDER
    []
    """
    STUDY_FOLDER.clear()
    if folder is not None:
        path = Path(folder)
        if not path.is_dir():
            raise FileNotFoundError(f"study folder {str(path)!r} does not exist")
        STUDY_FOLDER.append(path)
