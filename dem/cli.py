"""Command line of the DEM: ``python -m dem run|info|resume|scenes``.

Examples
--------
>>> main(["scenes"])  # doctest: +ELLIPSIS, +NORMALIZE_WHITESPACE
bench_kink LAMMPS in.kink2d reference benchmark
...
0
"""

from __future__ import annotations

import argparse
import json
import shlex
from collections.abc import Callable
from pathlib import Path

from dem.cli_args import add_set_option, add_version, parse_set
from dem.cli_errors import UsageError, guarded
from dem.effects.base import SceneError
from dem.lammps.cli import add_cli as _add_lammps


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (subcommands run, info, resume, scenes)."""
    p = argparse.ArgumentParser(prog="python -m dem", description="rockboost 2D disk DEM")
    add_version(p)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scene")
    r.add_argument("scene", help="TOML file or shipped scene name")
    r.add_argument("--out", required=True, help="output folder")
    add_set_option(r)
    r.add_argument("--format", default="npz", help="comma list of npz,h5,vtk,nc (default npz)")
    r.add_argument("--checkpoint-every", type=int, default=100,
                   help="checkpoint every N output samples (default 100)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    i = sub.add_parser("info", help="effects, dt, particle count, cost estimate")
    i.add_argument("scene")
    add_set_option(i)
    s = sub.add_parser("resume", help="continue an interrupted run from its checkpoint")
    s.add_argument("dir")
    s.add_argument("--quiet", action="store_true")
    sub.add_parser("scenes", help="list the shipped scenes")
    _add_lammps(sub)
    return p


PROG = "python -m dem"


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status: 0 done, 2 bad input (an option, a scene value),
    1 an error of the run (stopped on a guard, a damaged or unwritable file), 130
    interrupted (Ctrl-C: ``run`` and ``resume`` write a checkpoint first and print the
    command that resumes).  Every error is one line on stderr (:mod:`dem.cli_errors`)."""
    args = build_parser().parse_args(argv)
    return guarded(PROG, lambda: _main(args), _interrupt_text(args))


def _interrupt_text(args: argparse.Namespace) -> Callable[[KeyboardInterrupt], str]:
    def text(err: KeyboardInterrupt) -> str:
        folder = getattr(args, "out", None) or getattr(args, "dir", None)
        if getattr(err, "checkpoint", None) is not None and folder is not None:
            return (f"interrupted; checkpoint written to {err.checkpoint}; resume with: "  # type: ignore[attr-defined]
                    f"{PROG} resume {shlex.quote(str(folder))}")
        return "interrupted (no checkpoint written)"
    return text


def _formats(text: str) -> tuple[str, ...]:
    from dem import io

    formats = tuple(f.strip() for f in text.split(",") if f.strip())
    if not formats:
        raise UsageError(f"--format {text!r}: give a comma list of {', '.join(io.FORMATS)}")
    return io.check_formats(formats)


def _main(args: argparse.Namespace) -> int:
    import dem
    from dem import io

    if args.cmd == "scenes":
        print(scenes_text())
        return 0
    if args.cmd == "info":
        print(dem.load_scene(args.scene, **parse_set(args.set)).info())
        return 0
    if args.cmd == "run":
        # the options first: nothing is computed before they are known to be usable
        formats = _formats(args.format)
        if args.checkpoint_every < 1:
            raise UsageError(f"--checkpoint-every {args.checkpoint_every}: valid range [1, inf)")
        io.check_out_dir(args.out)
        scene = dem.load_scene(args.scene, **parse_set(args.set))
        res = dem.run(scene, out=args.out, progress=not args.quiet, formats=formats,
                      checkpoint_every=args.checkpoint_every)
        _summary(res)
        return 0
    if args.cmd == "resume":
        d = Path(args.dir)
        run_json = d / "run.json"
        if not run_json.is_file():
            raise io.OutputError(f"{run_json}: not found (not a rockboost run folder)")
        try:
            info = json.loads(run_json.read_text())
            table, base_dir = info["scene"], info.get("base_dir")
            formats = tuple(info.get("formats", ["npz"]))
            every = info.get("checkpoint_every")
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
            raise io.OutputError(f"{run_json}: damaged ({type(err).__name__}: "
                                 f"{' '.join(str(err).split())})") from None
        try:
            scene = dem.Scene.from_dict(table, base_dir=base_dir)
        except SceneError as err:
            raise io.OutputError(f"{run_json}: its scene is invalid: {err}") from None
        res = dem.run(scene, out=d, progress=not args.quiet, resume=True,
                      formats=formats, checkpoint_every=every)
        _summary(res)
        return 0
    return args.func(args)


def scenes_text() -> str:
    """The shipped scenes, one a line: name and its ``[scene] description``.

    Examples
    --------
    >>> print(scenes_text().splitlines()[0])  # doctest: +NORMALIZE_WHITESPACE
    bench_kink  LAMMPS in.kink2d reference benchmark
    """
    import tomllib
    from importlib import resources

    import dem

    names = dem.scene_names()
    folder = resources.files("dem.scenes")
    w = max(map(len, names), default=0)
    lines = []
    for name in names:
        table = tomllib.loads((folder / f"{name}.toml").read_text(encoding="utf-8"))
        desc = table.get("scene", {}).get("description", "")
        lines.append(f"{name:<{w}}  {desc}".rstrip())
    return "\n".join(lines)


def _summary(res: object) -> None:
    meta = res.meta  # type: ignore[attr-defined]
    tim = meta["timing"]
    print(f"{meta['scene_name']}: {meta['steps']} steps, {meta['n_particles']} disks, "
          f"{tim['run_s']:.3g} s ({tim['particle_steps_per_s']:.3g} particle-steps/s)")
    ev = meta.get("first_floor_contact")
    if ev:
        print(f"  first floor contact at t = {ev['t']:.6g} s, p_x = {ev['px']:.6g} kg m/s")
        print(f"  momentum boost (p_peak - p_h0)/p_h0 = {res.momentum_boost():.6g}")  # type: ignore[attr-defined]
    sp = meta.get("stress_proxy_peak")
    if sp:
        print(f"  stress proxy peak {sp['sigma']:.4g} Pa at x = {sp['x']:.4g} m, t = {sp['t']:.4g} s")
