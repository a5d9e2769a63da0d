"""Fingerprints of short serial runs of every shipped scene, to show a refactor is bit-identical.

Each scene runs serially for at most ``--budget`` particle-steps (a whole number of output
intervals); every series and snapshot array is hashed (sha256 of its float64 bytes).

Usage::

    python tools/scene_fingerprints.py before.json          # on the old commit
    python tools/scene_fingerprints.py after.json           # on the new one
    python tools/scene_fingerprints.py --compare before.json after.json

A scene whose file changed on purpose differs in its step count (``_steps``) as well.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time

import numpy as np


def _hash(values) -> str:
    a = np.ascontiguousarray(np.asarray(values, dtype=float))
    return hashlib.sha256(a.tobytes()).hexdigest()[:16]


def fingerprints(budget: int) -> dict[str, dict[str, object]]:
    """Hash every series and snapshot array of a short serial run of each shipped scene."""
    import dem

    out: dict[str, dict[str, object]] = {}
    for name in dem.scene_names():
        t0 = time.perf_counter()
        scene = dem.load_scene(name)
        per = max(1, int(round(scene.run.output_interval / scene.dt)))
        steps = max(1, min(scene.n_steps, budget // max(scene.n_particles, 1)))
        steps = min(max(per, steps // per * per), scene.n_steps)
        scene = dem.load_scene(name, n_steps=steps)
        result = dem.run(scene, progress=False)
        rec: dict[str, object] = {f"series:{k}": _hash(v) for k, v in sorted(result.series.items())}
        for i, snap in enumerate(result.snapshots):
            rec.update({f"snap{i}:{k}": _hash(v) for k, v in sorted(snap.items())})
        rec["_steps"] = steps
        out[name] = rec
        print(f"{name}: {scene.n_particles} disks, {steps} steps, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    return out


def compare(a: dict, b: dict) -> int:
    """Print per scene whether the two fingerprint sets agree; return how many differ."""
    bad = 0
    for name in sorted(set(a) | set(b)):
        da, db = a.get(name, {}), b.get(name, {})
        diff = [k for k in sorted(set(da) | set(db)) if da.get(k) != db.get(k)]
        if diff:
            bad += 1
            print(f"{name}: {len(diff)} differ: {', '.join(diff[:12])}")
        else:
            print(f"{name}: identical ({len(da)} arrays)")
    print("all identical" if not bad else f"{bad} scenes differ")
    return bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", help="OUT.json, or two files with --compare")
    ap.add_argument("--compare", action="store_true", help="compare two fingerprint files")
    ap.add_argument("--budget", type=int, default=1_000_000,
                    help="particle-steps per scene (default 1e6)")
    args = ap.parse_args()
    if args.compare:
        if len(args.paths) != 2:
            ap.error("--compare takes two files")
        a, b = (json.loads(open(p).read()) for p in args.paths)
        return 1 if compare(a, b) else 0
    with open(args.paths[0], "w") as f:
        json.dump(fingerprints(args.budget), f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
