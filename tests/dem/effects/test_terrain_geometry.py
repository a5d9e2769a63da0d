"""One terrain contact geometry (:func:`dem.terrain_geometry.wall_contact`) for the force
loop, the elastic energy and the LAMMPS export.

A disk pressed δ into a convex vertex of the terrain has one contact: force k δ and
elastic energy ½ k δ² (not one per segment meeting there); near a concave vertex each
face has its own; and the kernel's terrain force is minus the gradient of its elastic
energy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.kernel.cache import build_kernel
from dem.kernel.layout import ST_FIRST_FLOOR_STEP
from dem.kernel.signature import ENERGY_ARGS, FORCES_ARGS
from dem.tables import BST, KERNEL_BPRM, SEG
from dem.terrain_geometry import wall_contact, wall_offsets

K = 1e6      # terrain stiffness, N/m
R = 0.05     # disk radius, m

#: a ridge (convex vertex at the origin for disks above) and a valley (concave vertex)
CONVEX = [[-1.0, 0.0], [0.0, 0.0], [1.0, -1.0]]
CONCAVE = [[-1.0, 1.0], [0.0, 0.0], [1.0, 0.0]]


def _scene(points):
    return dem.load_scene({
        "scene": {"name": "vertex", "thickness": 0.1},
        "terrain": {"generator": "polyline", "points": points, "tag": "floor"},
        "particles": {"disk": {"generator": "hex_block", "n_particles": 1, "radius": R,
                               "density": 2650.0, "on": "free", "origin": [0.0, 0.5]}},
        "effects": {"terrain": {"stiffness": K, "restitution": 0.5}},
        "run": {"duration": 1e-3, "dt": "auto", "output_interval": 1e-3},
    })


class _Kernel:
    """The kernel's compute_forces and elastic_energy for one resting disk at (x, y),
    every segment in its wall list."""

    def __init__(self, points):
        scene = _scene(points)
        self.mod, lay, _ = build_kernel(scene.effect_list(), scene)
        self.seg = scene.segment_table()
        self.m = scene.mass.copy()
        nseg = self.seg.shape[0]
        self.fixed = {
            "n": 1, "step": 1, "t": 0.0, "dt": 1e-6, "vx": np.zeros(1), "vy": np.zeros(1),
            "w": np.zeros(1), "r": np.array([R]), "m": self.m,
            "pf": np.zeros((1, max(len(lay.pf), 1))), "nl_start": np.zeros(2, dtype=np.int64),
            "nl_j": np.zeros(0, dtype=np.int64), "nl_xi": np.zeros((0, 1)), "seg": self.seg,
            "wl_start": np.array([0, nseg], dtype=np.int64),
            "wl_seg": np.arange(nseg, dtype=np.int64), "prm": np.zeros(max(len(lay.prm), 1)),
            "shake": np.zeros((2, 5)), "max_overlap_frac": 0.5,
            "bnd_i": np.zeros(0, dtype=np.int64), "bnd_j": np.zeros(0, dtype=np.int64),
            "bprm": np.zeros((0, len(KERNEL_BPRM))), "bst": np.zeros((0, len(BST))),
        }
        self.n_acc = len(lay.acc)

    def _args(self, names, x, y, **more):
        vals = {**self.fixed, "x": np.array([x]), "y": np.array([y]),
                "wl_xi": np.zeros((self.seg.shape[0], 1)), **more}
        return [vals[a] for a in names]

    def force(self, x, y):
        fx, fy, tq = np.zeros(1), np.zeros(1), np.zeros(1)
        status = np.zeros(8, dtype=np.int64)
        status[ST_FIRST_FLOOR_STEP] = -1
        self.mod.compute_forces(*self._args(FORCES_ARGS, x, y, fx=fx, fy=fy, tq=tq,
                                            acc=np.zeros(self.n_acc), status=status))
        return fx[0], fy[0]

    def energy(self, x, y):
        return self.mod.elastic_energy(*self._args(ENERGY_ARGS, x, y))


@pytest.fixture(scope="module")
def convex():
    return _Kernel(CONVEX)


@pytest.fixture(scope="module")
def concave():
    return _Kernel(CONCAVE)


def _at_convex_vertex(delta):
    """A centre pressed ``delta`` into the ridge's vertex, along the bisector of the
    wedge between the two segments' normals (0, 1) and (1, 1)/sqrt(2)."""
    a = math.radians(22.5)
    d = (math.sin(a), math.cos(a))
    return (R - delta) * d[0], (R - delta) * d[1], d


@pytest.mark.parametrize("delta", [1e-4, 2e-3])
def test_convex_vertex_force_is_k_delta_and_energy_half_k_delta_squared(convex, delta):
    x, y, d = _at_convex_vertex(delta)
    fx, fy = convex.force(x, y)
    assert math.hypot(fx, fy) == pytest.approx(K * delta, rel=1e-9)
    assert fx * d[1] - fy * d[0] == pytest.approx(0.0, abs=1e-9 * K * delta)  # along d
    assert convex.energy(x, y) == pytest.approx(0.5 * K * delta * delta, rel=1e-9)


def test_convex_vertex_has_one_owner_segment(convex):
    x, y, _ = _at_convex_vertex(1e-3)
    touch = [wall_contact(x, y, R, convex.seg, s)[0] for s in range(convex.seg.shape[0])]
    assert touch == [True, False]   # the segment that ends at the vertex
    # before the wedge (above the first segment) the first segment's face alone
    assert [wall_contact(-0.01, R - 1e-3, R, convex.seg, s)[0] for s in (0, 1)] == [True,
                                                                                    False]


def test_concave_vertex_touches_each_face(concave):
    # a disk in the valley touching the slope (normal (1, 1)/sqrt 2) and the floor
    x, y = 0.01, R - 2e-3
    d_floor = R - y
    d_slope = R - (x + y) / math.sqrt(2.0)
    assert d_slope > 0.0
    fx, fy = concave.force(x, y)
    assert fx == pytest.approx(K * d_slope / math.sqrt(2.0), rel=1e-9)
    assert fy == pytest.approx(K * (d_floor + d_slope / math.sqrt(2.0)), rel=1e-9)
    e = concave.energy(x, y)
    assert e == pytest.approx(0.5 * K * (d_floor ** 2 + d_slope ** 2), rel=1e-9)
    touch = [wall_contact(x, y, R, concave.seg, s)[0] for s in range(2)]
    assert touch == [True, True]


def test_shallow_concave_vertex_counts_the_face_only():
    """Past the end of the first segment of a shallow valley (turn 1.1 deg) the vertex is
    nearer than R, but the disk rests on the second segment's face: one contact (the
    energy once counted the vertex as well, as in s5_tangjia's 2-5 deg joints)."""
    kern = _Kernel([[-1.0, 0.02], [0.0, 0.0], [1.0, 0.0]])
    delta = 1e-3
    x, y = 0.002, R - delta
    assert math.hypot(x, y) < R            # the vertex is within reach
    assert [wall_contact(x, y, R, kern.seg, s)[0] for s in (0, 1)] == [False, True]
    fx, fy = kern.force(x, y)
    assert fx == 0.0 and fy == pytest.approx(K * delta, rel=1e-9)
    assert kern.energy(x, y) == pytest.approx(0.5 * K * delta * delta, rel=1e-9)


@pytest.mark.parametrize("case, offset", [
    ("convex", (0.0, 0.0)), ("convex", (0.004, -0.002)),   # in the vertex's wedge
    ("convex", (-0.03, 0.0)), ("convex", (0.03, -0.03)),   # on either face beside it
    ("concave", (0.0, 0.0)), ("concave", (0.004, -0.002)), ("concave", (-0.006, 0.001)),
])
def test_force_is_minus_the_energy_gradient(convex, concave, case, offset):
    """Central differences of elastic_energy against compute_forces around each vertex,
    on both sides of where the owning segment changes."""
    kern = convex if case == "convex" else concave
    x0, y0 = (_at_convex_vertex(1e-3)[:2] if case == "convex" else (0.01, R - 2e-3))
    x, y = x0 + offset[0], y0 + offset[1]
    h = 1e-7
    fx, fy = kern.force(x, y)
    gx = (kern.energy(x + h, y) - kern.energy(x - h, y)) / (2 * h)
    gy = (kern.energy(x, y + h) - kern.energy(x, y - h)) / (2 * h)
    scale = math.hypot(fx, fy)
    assert scale > 0.0
    assert fx == pytest.approx(-gx, abs=1e-5 * scale)
    assert fy == pytest.approx(-gy, abs=1e-5 * scale)


def test_export_offsets_are_the_contact_geometry(convex):
    """The LAMMPS export's per-disk offsets (wall_offsets) are wall_contact's dx, dy."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-1.5, 1.5, 50), rng.uniform(-1.5, 1.5, 50)
    for s in range(convex.seg.shape[0]):
        dx, dy = wall_offsets(x, y, convex.seg, s)
        for i in range(x.size):
            out = wall_contact(x[i], y[i], R, convex.seg, s)
            assert (dx[i], dy[i]) == (out[4], out[5])
    # inside the segment the offset is across it; beyond an end it starts at the end
    dx, dy = wall_offsets(np.array([-0.5, -2.0, 0.5]), np.array([0.25, 0.0, 1.0]),
                          convex.seg, 0)
    assert convex.seg[0, SEG["length"]] == pytest.approx(1.0)
    assert dx.tolist() == [0.0, -1.0, 0.5] and dy.tolist() == [0.25, 0.0, 1.0]


def test_cache_compiled_against_other_tables_is_dropped():
    """wall_contact has the segment columns of dem.tables compiled in, which Numba's cache
    does not check: a stamp of that module's source beside the cache makes a stale cache
    recompile."""
    from pathlib import Path

    import dem.tables
    import dem.terrain_geometry as tg
    from dem.cache_stamp import forget_stale, source_stamp

    mark = Path(tg.wall_contact._cache._cache_path) / tg.TABLES_STAMP
    if not mark.parent.is_dir():
        pytest.skip("no writable Numba cache directory")
    funcs = (tg.wall_contact, tg.wall_offsets)
    assert mark.read_text() == source_stamp([dem.tables])  # written at import
    assert forget_stale(funcs, [dem.tables], tg.TABLES_STAMP) is False
    mark.write_text("0" * 16)  # as if compiled against another dem.tables
    assert forget_stale(funcs, [dem.tables], tg.TABLES_STAMP) is True
    assert mark.read_text() == source_stamp([dem.tables])
    assert tg.wall_contact._cache._cache_file._load_index() == {}
