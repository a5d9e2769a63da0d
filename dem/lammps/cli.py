"""``python -m dem export-lammps`` and ``python -m dem compare-lammps``.

``export-lammps SCENE --out DIR [--set KEY=VALUE ...]`` writes ``DIR/data.disks``,
``DIR/in.scene`` and ``DIR/export.json`` (:func:`dem.lammps.export.export_scene`); run
the result with ``lmp -in in.scene`` or ``mpirun -np N lmp -in in.scene -var bal 1``
from ``DIR``.

``compare-lammps SCENE [--np N] [--threads T] [--out DIR] [--plot PNG] [--json PATH]
[--perturb EPS] [--set ...]`` runs both codes and prints the comparison
(:func:`dem.lammps.compare.compare_lammps`); with ``--ensemble K`` it compares the means of K
perturbed runs per code instead (:func:`dem.lammps.ensemble.compare_ensemble`).

Exit codes: 0 success; 2 bad input (a scene or effect that cannot be exported, a bad
``--set``) **or LAMMPS not installed** (``lmp`` not found and ``ROCKBOOST_LMP`` unset, or a
bonded scene and an ``lmp`` without the BPM package; the message says how to install it);
1 LAMMPS failed.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser(); sub = p.add_subparsers(dest="cmd")
>>> add_cli(sub)
>>> p.parse_args(["compare-lammps", "s1_kink", "--np", "2"]).np
2
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from dem.cli_args import add_set_option, parse_set
from dem.effects.base import SceneError

EXIT_NO_LAMMPS = 2


def _load(args: argparse.Namespace) -> Any:
    import dem

    return dem.load_scene(args.scene, **parse_set(args.set))


def _export(args: argparse.Namespace) -> int:
    from dem.lammps.export import export_scene

    scene = _load(args)
    ex = export_scene(scene, args.out, bond_types=args.bond_types)
    print(f"  files: {ex.data_path}, {ex.input_path}, {ex.manifest_path}")
    print(f"  run: cd {ex.directory} && lmp -in in.scene   "
          f"(MPI: mpirun -np N lmp -in in.scene -var bal 1)")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from dem.lammps.compare import compare_lammps
    from dem.lammps.runner import LammpsError, LammpsNotFound, find_lmp

    scene = _load(args)
    if find_lmp() is None:
        from dem.lammps.runner import INSTALL_HINT

        print(f"error: compare-lammps needs LAMMPS, which is not installed: {INSTALL_HINT}",
              file=sys.stderr)
        return EXIT_NO_LAMMPS
    if args.np < 1:
        raise SceneError(f"--np {args.np}: expected a positive number of MPI ranks")
    if "bonds" in scene.effects:
        from dem.lammps.runner import lammps_packages

        packages, version = lammps_packages(find_lmp())
        if packages and "BPM" not in packages.split():
            print(f"error: bonded scenes need LAMMPS's BPM package, which {find_lmp()} "
                  f"(LAMMPS {version}) lacks: pip install rockboost[lammps]", file=sys.stderr)
            return EXIT_NO_LAMMPS
    if args.ensemble is not None:
        return _compare_ensemble(scene, args)
    try:
        cmp = compare_lammps(scene, out=args.out, nprocs=args.np, threads=args.threads,
                             timeout=args.timeout, quiet=False, perturbation=args.perturb)
    except LammpsNotFound as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_NO_LAMMPS
    except LammpsError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(cmp.report())
    if args.plot:
        print(f"figure: {cmp.plot(args.plot)}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(cmp.to_dict(), fh, indent=2, default=float)
        print(f"summary: {args.json}")
    return 0


def _compare_ensemble(scene: Any, args: argparse.Namespace) -> int:
    from dem.lammps.ensemble import compare_ensemble
    from dem.lammps.runner import LammpsError, LammpsNotFound

    eps = 1e-6 if args.perturb is None else args.perturb
    try:
        res = compare_ensemble(scene, members=args.ensemble, perturbation=eps, nprocs=args.np,
                               threads=args.threads, timeout=args.timeout, out=args.out,
                               progress=lambda line: print(line, flush=True))
    except ValueError as err:
        raise SceneError(f"--ensemble/--perturb: {err}") from err
    except LammpsNotFound as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_NO_LAMMPS
    except LammpsError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(res.report())
    if args.plot:
        print(f"figure: {res.plot(args.plot)}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res.to_dict(), fh, indent=2, default=float)
        print(f"summary: {args.json}")
    return 0


def add_cli(sub: argparse._SubParsersAction) -> None:
    """Register ``export-lammps`` and ``compare-lammps`` on ``python -m dem``'s subparsers.

    Examples
    --------
    >>> from dem.cli import build_parser
    >>> build_parser().parse_args(["export-lammps", "s1_kink", "--out", "x"]).out
    'x'
    """
    e = sub.add_parser("export-lammps", help="write a LAMMPS data file and input for a scene "
                       "(bonded scenes through LAMMPS's BPM package)")
    e.add_argument("scene", help="TOML file or shipped scene name")
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--bond-types", type=int, default=None, metavar="K",
                   help="bonded scenes: at most K BPM bond types (quantile bins); default one "
                        "type per distinct bond")
    add_set_option(e)
    e.set_defaults(func=_export)
    c = sub.add_parser("compare-lammps", help="run a scene in rockboost and LAMMPS and compare")
    c.add_argument("scene", help="TOML file or shipped scene name")
    c.add_argument("--np", type=int, default=1, help="LAMMPS MPI ranks (default 1)")
    c.add_argument("--threads", type=int, default=1, help="rockboost engine threads (default 1)")
    c.add_argument("--out", default=None, help="keep the export, log and compare.json here")
    c.add_argument("--plot", default=None, metavar="PNG", help="write a figure of the histories")
    c.add_argument("--json", default=None, metavar="PATH", help="write the summary as JSON")
    c.add_argument("--perturb", type=float, default=None, metavar="EPS",
                   help="also compare rockboost with itself from positions perturbed by EPS x R "
                        "(the chaos floor), e.g. 1e-12")
    c.add_argument("--ensemble", type=int, default=None, metavar="K",
                   help="compare ensemble means of K runs per code from positions perturbed by "
                        "--perturb x R (default 1e-6), with a rockboost-vs-rockboost control "
                        "(dem.lammps.ensemble)")
    c.add_argument("--timeout", type=float, default=3600.0, help="LAMMPS timeout in s")
    add_set_option(c)
    c.set_defaults(func=_compare)
