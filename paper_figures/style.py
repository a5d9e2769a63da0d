"""One style for every paper figure: fonts, sizes, colour cycle, saving and captions.

All figures are drawn inside :func:`figure_style` (a ``matplotlib.rc_context``) with the Agg
backend, saved by :func:`save` as PNG (300 dpi) and PDF (vector), and described by a caption
file written by :func:`write_caption`.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures import style
>>> with style.figure_style():
...     fig, ax = style.subplots(1, 1)
...     _ = ax.plot([0.0, 1.0], [0.0, 1.0])
...     paths = style.save(fig, Path(tempfile.mkdtemp()), "demo")
>>> [p.suffix for p in paths]
['.png', '.pdf']
"""

from __future__ import annotations

import contextlib
import math
import textwrap
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from cycler import cycler  # noqa: E402

__all__ = [
    "COLORS",
    "LINESTYLES",
    "SINGLE_COLUMN",
    "DOUBLE_COLUMN",
    "RC",
    "figure_style",
    "subplots",
    "figure",
    "save",
    "write_caption",
    "si_scale",
    "panel_label",
]

#: Okabe-Ito colour-blind-safe palette (black last, for references/models).
COLORS: tuple[str, ...] = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
                           "#F0E442", "#000000")
LINESTYLES: tuple[str, ...] = ("-", "--", ":", "-.")
SINGLE_COLUMN = 3.5  # in, figure width of one journal column
DOUBLE_COLUMN = 7.2  # in, two columns

RC: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 8.0,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.0,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "axes.prop_cycle": cycler(color=list(COLORS)),
    "axes.grid": True,
    "grid.color": "0.88",
    "grid.linewidth": 0.5,
    "axes.linewidth": 0.7,
    "lines.linewidth": 1.3,
    "lines.markersize": 4.0,
    "legend.frameon": False,
    "figure.dpi": 100,
    "savefig.dpi": 300,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.03,
    "pdf.fonttype": 42,
    "axes.formatter.use_mathtext": True,
    "image.cmap": "viridis",
}


@contextlib.contextmanager
def figure_style() -> Iterator[None]:
    """Context manager applying :data:`RC` (restores the previous settings on exit).

    Examples
    --------
    >>> import matplotlib
    >>> with figure_style():
    ...     matplotlib.rcParams["font.size"]
    8.0
    """
    with matplotlib.rc_context(RC):
        yield


def subplots(nrows: int = 1, ncols: int = 1, *, width: float = DOUBLE_COLUMN,
             height: float | None = None, **kw: Any) -> tuple[Any, Any]:
    """``plt.subplots`` with the house size (width in inches; height 0.62 width / nrows default).

    Examples
    --------
    >>> with figure_style():
    ...     fig, axes = subplots(1, 2)
    >>> len(axes), round(float(fig.get_figwidth()), 1)
    (2, 7.2)
    >>> plt.close(fig)
    """
    if height is None:
        height = width * (0.62 if ncols == 1 else 0.42) * (1 if nrows == 1 else 0.75 * nrows)
    kw.setdefault("layout", "constrained")
    return plt.subplots(nrows, ncols, figsize=(width, height), **kw)


def figure(*, width: float = DOUBLE_COLUMN, height: float = 4.0) -> Any:
    """An empty house-style figure (constrained layout) for grid-spec layouts.

    Examples
    --------
    >>> with figure_style():
    ...     fig = figure(height=2.0)
    >>> float(fig.get_figheight())
    2.0
    >>> plt.close(fig)
    """
    return plt.figure(figsize=(width, height), layout="constrained")


def save(fig: Any, out_dir: Path, name: str, formats: Sequence[str] = ("png", "pdf")) -> list[Path]:
    """Save ``fig`` as ``out_dir/name.<fmt>`` for each format and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    out_dir : Path
        Created if missing.
    name : str
        File stem (the figure name).
    formats : sequence of str
        Default PNG (raster, 300 dpi) and PDF (vector).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> with figure_style():
    ...     fig, ax = subplots()
    ...     [p.name for p in save(fig, Path(tempfile.mkdtemp()), "x", formats=("png",))]
    ['x.png']
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        p = out_dir / f"{name}.{fmt}"
        fig.savefig(p)
        paths.append(p)
    plt.close(fig)
    return paths


def write_caption(out_dir: Path, name: str, *, title: str, shows: str, data: str,
                  command: str) -> Path:
    """Write ``out_dir/name.txt``: what the figure shows and the command that produced its data.

    Examples
    --------
    >>> import tempfile
    >>> p = write_caption(Path(tempfile.mkdtemp()), "f", title="T", shows="S.", data="none",
    ...                   command="python -m paper_figures f")
    >>> p.read_text().splitlines()[0]
    'f: T'
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)

    def wrap(s: str) -> str:
        return "\n".join(textwrap.fill(par, 96) for par in s.split("\n"))

    text = (f"{name}: {title}\n\n{wrap(shows)}\n\nData: {wrap(data)}\n\n"
            f"Command (data and figure): {command}\n")
    p = out_dir / f"{name}.txt"
    p.write_text(text)
    return p


_PREFIXES = ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k"), (1.0, ""), (1e-3, "m"),
             (1e-6, "µ"), (1e-9, "n"))


def si_scale(max_abs: float, unit: str) -> tuple[float, str]:
    """Factor and prefixed unit so that ``max_abs / factor`` lies in [1, 1000).

    Examples
    --------
    >>> si_scale(3.2e9, "J")
    (1000000000.0, 'GJ')
    >>> si_scale(0.004, "s")
    (0.001, 'ms')
    >>> si_scale(0.0, "J")
    (1.0, 'J')
    """
    if not (math.isfinite(max_abs) and max_abs > 0):
        return 1.0, unit
    for f, p in _PREFIXES:
        if max_abs >= f:
            return f, p + unit
    return _PREFIXES[-1][0], _PREFIXES[-1][1] + unit


def panel_label(ax: Any, label: str) -> None:
    """Bold panel letter ``(a)`` in the upper-left corner, outside the data area.

    Examples
    --------
    >>> with figure_style():
    ...     fig, ax = subplots()
    ...     panel_label(ax, "a")
    >>> plt.close(fig)
    """
    ax.text(-0.02, 1.02, f"({label})", transform=ax.transAxes, ha="right", va="bottom",
            fontweight="bold", fontsize=8.5)
