"""ParaView files of a run: per snapshot a multiblock of disks, terrain, bonds and
contacts, and a ``.pvd`` time series of them.

Layout of the ``vtk/`` folder::

    series.pvd                  time series (open this in ParaView)
    snap_000000.vtm             multiblock of one snapshot, blocks named:
    snap_000000/disks.vtu         disk centres as points, with point data radius (m),
                                  velocity (m/s, 3-vector), omega (rad/s), mass (kg),
                                  group (particle-set index) and the effects' per-disk
                                  fields (stress_proxy Pa ...)
    snap_000000/terrain.vtu       terrain polylines as lines (cell data ``part``: index of
                                  the terrain part in scene order); moved by u(t) with
                                  base_shaking
    snap_000000/bonds.vtu         intact bonds as lines between disk centres (cell data
                                  ``bond``: index into ``Result.bonds``)
    snap_000000/contacts.vtu      disk-disk contacts as lines between centres, cell data
                                  ``normal_force`` (N) and ``overlap`` (m)

Contacts are found from the snapshot (pairs with overlap δ = r_i + r_j − d > 0) and
``normal_force`` is the elastic part of the contact law only, k_n δ with the scene's
``effects.contact.stiffness`` (the dashpot and friction parts depend on velocities
inside the step and are not recorded).  A block with nothing in it at a snapshot (no
contact, every bond broken) is left out of that snapshot's ``.vtm``.

In ParaView: open ``series.pvd``; show the disks with a Glyph filter (Glyph Type
Sphere, Scale Array ``radius``, Scale Factor 2, as the sphere source has radius 0.5);
colour the contacts block by ``normal_force`` and raise its line width to see the
force chains.  ``meshio`` (extra ``rockboost[io]``) writes the ``.vtu`` files and is
imported only when called.

Examples
--------
>>> import numpy as np
>>> i, j, f, d = contacts({"x": np.array([0.0, 0.15, 1.0]), "y": np.zeros(3),
...                        "radius": np.full(3, 0.1)}, stiffness=1e4)
>>> i.tolist(), j.tolist(), np.round(f, 6).tolist()
([0], [1], [500.0])
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dem.formats import INSTALL_IO

#: names of the blocks of a snapshot's multiblock, in order
BLOCKS = ("disks", "terrain", "bonds", "contacts")


def _meshio() -> Any:
    try:
        import meshio
    except ImportError:
        raise ImportError(f"VTK output needs meshio, which is not installed: {INSTALL_IO}") \
            from None
    return meshio


def contacts(snap: dict[str, np.ndarray], stiffness: float) -> tuple[np.ndarray, ...]:
    """Disk pairs in contact at a snapshot and the elastic normal force of each.

    Parameters
    ----------
    snap : dict
        A snapshot (``x``, ``y``, ``radius`` in m).
    stiffness : float
        Normal contact stiffness k_n (N/m).

    Returns
    -------
    i, j : ndarray of int
        The pairs (i < j) with overlap δ = r_i + r_j − |x_i − x_j| > 0, sorted.
    force : ndarray
        k_n δ (N).
    overlap : ndarray
        δ (m).

    Examples
    --------
    >>> import numpy as np
    >>> snap = {"x": np.array([0.0, 0.3]), "y": np.zeros(2), "radius": np.full(2, 0.1)}
    >>> [a.size for a in contacts(snap, 1e5)]
    [0, 0, 0, 0]
    """
    from scipy.spatial import cKDTree

    pos = np.column_stack([snap["x"], snap["y"]]).astype(float)
    r = np.asarray(snap["radius"], dtype=float)
    if len(r) < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0), np.zeros(0)
    pairs = cKDTree(pos).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs.reshape(0, 2)
    i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    dist = np.hypot(pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1])
    overlap = r[i] + r[j] - dist
    keep = overlap > 0.0
    i, j, overlap = i[keep], j[keep], overlap[keep]
    return i, j, stiffness * overlap, overlap


def _scene(result: Any) -> Any:
    from dem.scene import Scene

    return Scene.from_dict(result.scene)


def terrain_lines(scene: Any, t: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The terrain of ``scene`` at time ``t`` (s) as points (m, z = 0), line cells and the
    part index of each line (parts in scene order; moved by u(t) with base_shaking).

    Examples
    --------
    >>> import dem
    >>> pts, lines, part = terrain_lines(dem.load_scene("burst_kink"))
    >>> pts.shape, lines.tolist(), part.tolist()
    ((4, 3), [[0, 1], [2, 3]], [0, 1])
    """
    ux = uy = 0.0
    shaking = scene.effects.get("base_shaking")
    if shaking is not None:
        from dem.effects.base_shaking import shake_state

        ux, uy, _vx, _vy = shake_state(float(t), shaking.table())
    pts, lines, part = [], [], []
    for k, p in enumerate(scene.terrain):
        first = sum(len(q) for q in pts)
        pts.append(np.asarray(p.points, dtype=float))
        lines.extend([first + a, first + a + 1] for a in range(len(p.points) - 1))
        part.extend([k] * (len(p.points) - 1))
    if not pts:
        return np.zeros((0, 3)), np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    xy = np.concatenate(pts)
    xyz = np.column_stack([xy[:, 0] + ux, xy[:, 1] + uy, np.zeros(len(xy))])
    return xyz, np.array(lines, dtype=np.int64), np.array(part, dtype=np.int64)


def snapshot_blocks(result: Any, snap: dict[str, np.ndarray], scene: Any = None) -> dict[str, Any]:
    """The blocks (name → :class:`meshio.Mesh`) of one snapshot; empty ones left out.

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=1e-3), progress=False)
    >>> sorted(snapshot_blocks(r, r.snapshots[0]))
    ['bonds', 'contacts', 'disks', 'terrain']
    """
    meshio = _meshio()
    scene = _scene(result) if scene is None else scene
    n = len(snap["x"])
    pts = np.column_stack([snap["x"], snap["y"], np.zeros(n)]).astype(float)
    data: dict[str, Any] = {k: np.asarray(v, dtype=float) for k, v in snap.items()
                            if k not in ("x", "y", "vx", "vy", "t") and np.ndim(v) == 1
                            and len(v) == n}
    data["velocity"] = np.column_stack([snap["vx"], snap["vy"], np.zeros(n)]).astype(float)
    blocks: dict[str, Any] = {
        "disks": meshio.Mesh(pts, [("vertex", np.arange(n).reshape(-1, 1))], point_data=data)}
    tp, tl, tpart = terrain_lines(scene, float(snap["t"]))
    if len(tl):
        blocks["terrain"] = meshio.Mesh(tp, [("line", tl)], cell_data={"part": [tpart]})
    if result.bonds and "bond_broken" in snap:
        intact = np.flatnonzero(~np.asarray(snap["bond_broken"], dtype=bool))
        if intact.size:
            lines = np.column_stack([result.bonds["i"][intact], result.bonds["j"][intact]])
            blocks["bonds"] = meshio.Mesh(pts, [("line", lines.astype(np.int64))],
                                          cell_data={"bond": [intact.astype(np.int64)]})
    contact = scene.effects.get("contact")
    if contact is not None:
        i, j, force, overlap = contacts(snap, float(contact.values["stiffness"]))
        if i.size:
            blocks["contacts"] = meshio.Mesh(pts, [("line", np.column_stack([i, j]))],
                                             cell_data={"normal_force": [force],
                                                        "overlap": [overlap]})
    return blocks


def _vtm(files: dict[str, str]) -> str:
    rows = "\n".join(f'    <DataSet index="{k}" name="{name}" file="{f}"/>'
                     for k, (name, f) in enumerate(files.items()))
    return ('<?xml version="1.0"?>\n<VTKFile type="vtkMultiBlockDataSet" version="1.0">\n'
            f"  <vtkMultiBlockDataSet>\n{rows}\n  </vtkMultiBlockDataSet>\n</VTKFile>\n")


def write_vtk_series(result: Any, folder: str | Path, atomic: Any = None) -> Path:
    """Write the snapshots of ``result`` into ``folder`` (layout: module docstring);
    returns the path of ``series.pvd``.

    ``atomic`` is a context manager factory (path → temporary path) through which each
    file is written (:func:`dem.io.atomic_path` in a run); None writes in place.

    Examples
    --------
    >>> import dem, tempfile, os
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=1e-3), progress=False)
    >>> p = write_vtk_series(r, tempfile.mkdtemp())
    >>> sorted(os.listdir(p.parent / "snap_000000"))
    ['bonds.vtu', 'contacts.vtu', 'disks.vtu', 'terrain.vtu']
    """
    import contextlib

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    through = atomic if atomic is not None else contextlib.nullcontext
    scene = _scene(result) if result.snapshots else None
    entries = []
    for k, snap in enumerate(result.snapshots):
        stem = f"snap_{k:06d}"
        (folder / stem).mkdir(exist_ok=True)
        files = {}
        for name, mesh in snapshot_blocks(result, snap, scene).items():
            target = folder / stem / f"{name}.vtu"
            with through(target) as tmp:
                mesh.write(tmp, file_format="vtu")
            files[name] = f"{stem}/{name}.vtu"
        with through(folder / f"{stem}.vtm") as tmp:
            Path(tmp).write_text(_vtm(files))
        entries.append(f'    <DataSet timestep="{float(snap["t"]):.9g}" file="{stem}.vtm"/>')
    pvd = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
           + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    with through(folder / "series.pvd") as tmp:
        Path(tmp).write_text(pvd)
    return folder / "series.pvd"
