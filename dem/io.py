"""Run outputs: the result file, JSON metadata, HDF5 trajectory, VTK series.

Every output records the scene table, its content hash, the seed and the versions
(``meta.json`` and inside each file).  HDF5 needs ``h5py`` and VTK needs ``meshio``
(extra ``rockboost[io]``); asking for a format whose library is missing raises an
error naming the extra instead of silently writing nothing.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from dem.observe import Result, _jsonable

FORMATS = ("npz", "h5", "vtk")


def write_outputs(result: Result, outdir: str | Path, formats: tuple[str, ...] = ("npz",)) -> None:
    """Write ``result`` into ``outdir`` in the given ``formats`` (subset of npz, h5, vtk).

    Examples
    --------
    >>> import dem, tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> write_outputs(dem.run(dem.load_scene("free_fall"), progress=False), d)
    >>> sorted(os.listdir(d))
    ['meta.json', 'result.npz', 'scene.json']
    """
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise ValueError(f"formats = {bad[0]!r} is not an output format; valid: {', '.join(FORMATS)}")
    (outdir / "scene.json").write_text(json.dumps(result.scene, indent=2, default=_jsonable))
    (outdir / "meta.json").write_text(json.dumps(result.meta, indent=2, default=_jsonable))
    if "npz" in formats:
        result.save(outdir / "result.npz")
    if "h5" in formats:
        write_hdf5(result, outdir / "trajectory.h5")
    if "vtk" in formats:
        write_vtk_series(result, outdir / "vtk")


def write_hdf5(result: Result, path: str | Path) -> Path:
    """Series under ``/series``, snapshots under ``/snapshots/NNNNNN``, scene and meta
    as JSON attributes of the root group."""
    try:
        import h5py
    except ImportError:  # pragma: no cover - depends on the install
        raise ImportError("HDF5 output needs h5py: pip install 'rockboost[io]'") from None
    path = Path(path)
    with h5py.File(path, "w") as f:
        f.attrs["scene_json"] = json.dumps(result.scene, default=_jsonable)
        f.attrs["meta_json"] = json.dumps(result.meta, default=_jsonable)
        g = f.create_group("series")
        for k, v in result.series.items():
            g.create_dataset(k, data=np.asarray(v))
        s = f.create_group("snapshots")
        for i, snap in enumerate(result.snapshots):
            h = s.create_group(f"{i:06d}")
            for k, v in snap.items():
                h.create_dataset(k, data=np.asarray(v))
    return path


def write_vtk_series(result: Result, folder: str | Path) -> Path:
    """One ``.vtu`` point-data file per snapshot plus ``series.pvd`` for ParaView."""
    try:
        import meshio
    except ImportError:  # pragma: no cover
        raise ImportError("VTK output needs meshio: pip install 'rockboost[io]'") from None
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    entries = []
    for i, snap in enumerate(result.snapshots):
        n = snap["x"].shape[0]
        pts = np.column_stack([snap["x"], snap["y"], np.zeros(n)])
        data: dict[str, Any] = {k: np.asarray(v, dtype=float) for k, v in snap.items()
                                if k not in ("x", "y", "t") and np.ndim(v) == 1}
        data["velocity"] = np.column_stack([snap["vx"], snap["vy"], np.zeros(n)])
        mesh = meshio.Mesh(pts, [("vertex", np.arange(n).reshape(-1, 1))], point_data=data)
        name = f"snap_{i:06d}.vtu"
        mesh.write(folder / name)
        entries.append(f'    <DataSet timestep="{float(snap["t"]):.9g}" file="{name}"/>')
    pvd = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
           + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    (folder / "series.pvd").write_text(pvd)
    return folder / "series.pvd"
