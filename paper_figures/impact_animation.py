"""Animation of one S1 impact at the kink coloured by the stress proxy (GIF, PillowWriter).

The run is the one of :mod:`paper_figures.s1_stress_snapshots` (β = 60°, snapshots every
0.05 s), so the two share one cached run.  Frames run from 1 s before the first floor contact
to 4 s after it.  The GIF needs pillow; without it an MP4 is written when ffmpeg exists, else
:class:`~paper_figures.core.FigureUnavailable` is raised.  A PNG (and PDF) of the frame at the
stress peak is written as the still.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> from paper_figures.synthetic import kink_result
>>> paths = make(Path(tempfile.mkdtemp()), data=kink_result(60.0, n=9, n_snapshots=60))
>>> sorted(p.suffix for p in paths)
['.gif', '.pdf', '.png', '.txt']
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from paper_figures import style
from paper_figures.core import FigureUnavailable, RunLog, check_tier, command_line, slope_of
from paper_figures.dem_data import stress_run, stress_spec
from paper_figures.s1_stress_snapshots import disks, stress_norm, terrain, window

NAME = "impact_animation"
BEFORE_S, AFTER_S = 1.0, 4.0
MAX_FRAMES = {"fast": 40, "full": 120}
FPS = 10


def writer_kind() -> str:
    """"gif" (pillow), "mp4" (ffmpeg) or raise :class:`FigureUnavailable`.

    Examples
    --------
    >>> writer_kind() in ("gif", "mp4")
    True
    """
    if importlib.util.find_spec("PIL") is not None:
        return "gif"
    if shutil.which("ffmpeg"):
        return "mp4"
    raise FigureUnavailable("needs pillow (GIF) or ffmpeg (MP4) for the animation")


def frame_indices(result: Any, max_frames: int) -> list[int]:
    """Snapshots from 1 s before the first floor contact to 4 s after, at most ``max_frames``.

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> 0 < len(frame_indices(kink_result(60.0, n=6, n_snapshots=50), 10)) <= 10
    True
    """
    ts = np.array([float(s["t"]) for s in result.snapshots])
    tc = float(result.first_floor_contact()["t"])
    idx = np.flatnonzero((ts >= tc - BEFORE_S) & (ts <= tc + AFTER_S))
    if idx.size == 0:
        idx = np.arange(ts.size)
    step = max(1, int(np.ceil(idx.size / max_frames)))
    return [int(i) for i in idx[::step]]


def make(out_dir: Path, *, tier: str = "fast", cache: Path | None = None,
         data: Any = None) -> list[Path]:
    """Write the animation (GIF or MP4), a still (PNG, PDF) and the caption.

    Parameters
    ----------
    out_dir : Path
    tier : {"fast", "full"}
        "fast": at most 40 frames at 80 dpi; "full": 120 frames at 120 dpi.
    cache : Path, optional
    data : dem.Result, optional
        The run to animate (tests).

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> make(Path(tempfile.mkdtemp()))  # doctest: +SKIP
    """
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    check_tier(tier)
    kind = writer_kind()
    log = RunLog()
    res = stress_run(tier, cache, data, log)
    beta = slope_of(res, 60.0)
    frames = frame_indices(res, MAX_FRAMES[tier])
    norm = stress_norm(res)
    tc = float(res.first_floor_contact()["t"])
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with style.figure_style():
        wx, wy = window(res, frames)
        fig, ax = style.subplots(1, 1, width=style.SINGLE_COLUMN * 1.6,
                                 height=max(2.0, 0.8 + 5.0 * (wy[1] - wy[0]) / (wx[1] - wx[0])))
        terrain(ax, beta, wx[0], wx[1])
        ax.set_xlim(*wx)
        ax.set_ylim(*wy)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        s0 = res.snapshots[frames[0]]
        state: dict[str, Any] = {"col": disks(ax, s0["x"], s0["y"], s0["radius"],
                                              s0["stress_proxy"], norm)}
        cb = fig.colorbar(state["col"], ax=ax, shrink=0.85, extend="min")
        cb.set_label("stress proxy σ (Pa)")
        title = ax.set_title("")

        def draw(i: int) -> list[Any]:
            s = res.snapshots[i]
            state["col"].remove()
            state["col"] = disks(ax, s["x"], s["y"], s["radius"],
                                 s["stress_proxy"], norm)
            title.set_text(f"S1, β = {beta:g}°: t − t$_{{contact}}$ = {float(s['t']) - tc:+.2f} s")
            return [state["col"], title]

        anim = FuncAnimation(fig, draw, frames=frames, blit=False)
        dpi = 80 if tier == "fast" else 120
        if kind == "gif":
            movie = out_dir / f"{NAME}.gif"
            anim.save(movie, writer=PillowWriter(fps=FPS), dpi=dpi)
        else:  # pragma: no cover - only without pillow
            movie = out_dir / f"{NAME}.mp4"
            anim.save(movie, writer=FFMpegWriter(fps=FPS), dpi=dpi)
        t_peak = float(res.stress_peak()["t"])
        ts = np.array([float(res.snapshots[i]["t"]) for i in frames])
        draw(frames[int(np.argmin(np.abs(ts - t_peak)))])
        paths = [movie] + style.save(fig, out_dir, NAME)
    spec = stress_spec(tier)
    paths.append(style.write_caption(
        out_dir, NAME, title="animation of one S1 impact at the kink",
        shows=(f"{movie.name}: {len(frames)} frames ({FPS} frames/s) of DEM S1 (scene s1_kink, "
               f"β = {beta:g}°) from {BEFORE_S:g} s before to {AFTER_S:g} s after the first floor "
               "contact; disks at true size (x, y in m, kink at the origin), coloured by the stress "
               "proxy σ (Pa, log scale, same scale as s1_stress_snapshots). The PNG/PDF still is the "
               "frame closest to the run's stress peak."),
        data=f"run {spec.label()}. " + log.text(),
        command=command_line(NAME, tier, cache, out_dir)))
    return paths
