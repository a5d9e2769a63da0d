"""Command line of the DEM: ``python -m dem run|info|resume|scenes``.

Examples
--------
>>> main(["scenes"])  # doctest: +ELLIPSIS
bench_kink...
0
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path

from dem.effects.base import SceneError


def _parse_set(items: list[str]) -> dict[str, object]:
    out: dict[str, object] = {}
    for item in items:
        if "=" not in item:
            raise SceneError(f"--set {item!r}: expected KEY=VALUE (VALUE in TOML syntax)")
        key, val = item.split("=", 1)
        try:
            out[key.strip()] = tomllib.loads(f"v = {val}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = val
    return out


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (subcommands run, info, resume, scenes)."""
    p = argparse.ArgumentParser(prog="python -m dem", description="rockboost 2D disk DEM")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scene")
    r.add_argument("scene", help="TOML file or shipped scene name")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override (a scene shortcut such as slope_deg=70, or a key path "
                        "such as effects__friction__mu=0.3)")
    r.add_argument("--format", default="npz", help="comma list of npz,h5,vtk (default npz)")
    r.add_argument("--checkpoint-every", type=int, default=100,
                   help="checkpoint every N output samples (default 100)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    i = sub.add_parser("info", help="effects, dt, particle count, cost estimate")
    i.add_argument("scene")
    i.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    s = sub.add_parser("resume", help="continue an interrupted run from its checkpoint")
    s.add_argument("dir")
    s.add_argument("--quiet", action="store_true")
    sub.add_parser("scenes", help="list the shipped scenes")
    from dem.lammps.cli import add_cli as _add_lammps

    _add_lammps(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status (2 on bad input, 1 on a stopped run)."""
    import dem

    args = build_parser().parse_args(argv)
    try:
        if args.cmd == "scenes":
            print("\n".join(dem.scene_names()))
            return 0
        if args.cmd == "info":
            print(dem.load_scene(args.scene, **_parse_set(args.set)).info())
            return 0
        if args.cmd == "run":
            scene = dem.load_scene(args.scene, **_parse_set(args.set))
            formats = tuple(f.strip() for f in args.format.split(",") if f.strip())
            res = dem.run(scene, out=args.out, progress=not args.quiet, formats=formats,
                          checkpoint_every=args.checkpoint_every)
            _summary(res)
            return 0
        if args.cmd == "resume":
            d = Path(args.dir)
            if not (d / "run.json").is_file():
                raise SceneError(f"{d}: no run.json (not a rockboost output folder)")
            info = json.loads((d / "run.json").read_text())
            scene = dem.Scene.from_dict(info["scene"], base_dir=info.get("base_dir"))
            res = dem.run(scene, out=d, progress=not args.quiet, resume=True,
                          formats=tuple(info.get("formats", ["npz"])),
                          checkpoint_every=info.get("checkpoint_every"))
            _summary(res)
            return 0
        return args.func(args)
    except SceneError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except dem.SimulationError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    except (FileNotFoundError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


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
