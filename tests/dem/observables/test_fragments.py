"""Fragment detection on hand-made bond graphs (dem.observables.fragments), and the
size-distribution fits delegated to boost.fragments."""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

import numpy as np
import pytest

import boost
import dem.observables.fragments as clusters
from dem.observables.fragments import (
    FragmentTable,
    fit_size_distribution,
    fragments,
    particle_mass,
    size_distribution,
    snapshot_fragments,
)


def _chain(n: int, broken: list[int] | tuple[int, ...] = (), *, r: float = 1e-3,
           rho_t: float = 2650.0 * 0.01, vx: float = 0.0):
    """n disks in a row along x, touching, bonded i-(i+1); the listed bonds broken."""
    x = np.arange(n) * 2 * r
    radius = np.full(n, r)
    mass = rho_t * math.pi * radius**2
    bi, bj = np.arange(n - 1), np.arange(1, n)
    intact = np.ones(n - 1, bool)
    intact[list(broken)] = False
    return dict(x=x, y=np.zeros(n), vx=np.full(n, vx), vy=np.zeros(n), radius=radius,
                mass=mass, bond_i=bi, bond_j=bj, intact=intact)


def _call(cfg: dict, **kw) -> FragmentTable:
    return fragments(cfg["x"], cfg["y"], cfg["vx"], cfg["vy"], cfg["radius"], cfg["mass"],
                     cfg["bond_i"], cfg["bond_j"], cfg["intact"], **kw)


def _components_bfs(n: int, bi: np.ndarray, bj: np.ndarray) -> list[set[int]]:
    adj: list[list[int]] = [[] for _ in range(n)]
    for a, b in zip(bi.tolist(), bj.tolist(), strict=True):
        adj[a].append(b)
        adj[b].append(a)
    seen = [False] * n
    out = []
    for s in range(n):
        if seen[s]:
            continue
        stack, comp = [s], set()
        seen[s] = True
        while stack:
            a = stack.pop()
            comp.add(a)
            for b in adj[a]:
                if not seen[b]:
                    seen[b] = True
                    stack.append(b)
        out.append(comp)
    return out


# ---------------------------------------------------------------------------- graphs
def test_chain_of_25_with_middle_bond_broken_gives_12_and_13():
    cfg = _chain(25, [11], vx=2.5)
    t = _call(cfg)
    assert len(t) == 2
    assert t.n_particles.tolist() == [13, 12]  # sorted by decreasing mass
    assert t.id.tolist() == [0, 1]
    assert t.labels.tolist() == [1] * 12 + [0] * 13
    m1 = cfg["mass"][0]
    np.testing.assert_allclose(t.mass, [13 * m1, 12 * m1], rtol=1e-14)
    np.testing.assert_allclose(t.area, [13 * math.pi * 1e-6, 12 * math.pi * 1e-6], rtol=1e-14)
    np.testing.assert_allclose(t.size, np.sqrt([13 / 25, 12 / 25]), rtol=1e-14)
    # centres of mass: middle disks of each piece
    np.testing.assert_allclose(t.x, [18 * 2e-3, 5.5 * 2e-3], rtol=1e-13)
    np.testing.assert_allclose(t.vx, 2.5, rtol=1e-14)
    assert t.debris_mass == 0.0
    assert t.total_mass == pytest.approx(25 * m1, rel=1e-14)
    assert t.largest_fragment_mass == pytest.approx(13 * m1, rel=1e-14)


def test_components_smaller_than_min_particles_are_debris():
    cfg = _chain(25, [5, 15])  # components of 6, 10, 9 particles
    t = _call(cfg)
    assert len(t) == 1 and t.n_particles.tolist() == [10]
    assert (t.labels[6:16] == 0).all()
    assert (t.labels[:6] == -1).all() and (t.labels[16:] == -1).all()
    m1 = cfg["mass"][0]
    assert t.debris_mass == pytest.approx(15 * m1, rel=1e-12)
    assert t.fragment_mass + t.debris_mass == pytest.approx(t.total_mass, rel=1e-14)
    # the nominal size stays relative to the whole block
    assert t.size[0] == pytest.approx(math.sqrt(10 / 25), rel=1e-14)
    # lower threshold keeps them all
    t3 = _call(cfg, min_particles=3)
    assert t3.n_particles.tolist() == [10, 9, 6]


def test_no_bonds_means_no_fragment():
    cfg = _chain(12, list(range(11)))
    t = _call(cfg)
    assert len(t) == 0 and (t.labels == -1).all()
    assert t.largest_fragment_mass == 0.0 and t.as_rows() == []
    assert t.debris_mass == pytest.approx(t.total_mass)
    fit = fit_size_distribution(t)
    assert fit.weibull is None and fit.fractal is None and fit.fragmentation_degree is None
    assert "no fragment" in fit.reason
    assert size_distribution(t).passing.size == 0


def test_single_disk_components_and_min_particles_one():
    cfg = _chain(5, [1])  # components {0,1} and {2,3,4}
    t = _call(cfg, min_particles=1)
    assert t.n_particles.tolist() == [3, 2]


def test_nominal_size_with_reference_area():
    cfg = _chain(20, [9])
    a0 = 40 * math.pi * 1e-6  # the block is twice as large as the disks passed in
    t = _call(cfg, reference_area=a0)
    np.testing.assert_allclose(t.size, [math.sqrt(0.25)] * 2, rtol=1e-14)
    assert t.reference_area == a0


def test_rigidly_moving_fragment_has_translation_velocity_at_its_centre():
    """A 2D cluster translating at V and spinning about its centre: the centre-of-mass
    velocity is V exactly; KE = ½ M V² + ½ I ω² with I = Σ m |r - c|²."""
    rng = np.random.default_rng(3)
    n = 40
    x, y = rng.uniform(0, 1, (2, n))
    radius = rng.uniform(0.02, 0.05, n)
    mass = 2650.0 * math.pi * radius**2 * 0.1
    cx, cy = np.dot(mass, x) / mass.sum(), np.dot(mass, y) / mass.sum()
    V = np.array([3.0, -1.5])
    w = 7.0
    vx = V[0] - w * (y - cy)
    vy = V[1] + w * (x - cx)
    bi, bj = np.arange(n - 1), np.arange(1, n)  # a spanning chain keeps it in one piece
    t = fragments(x, y, vx, vy, radius, mass, bi, bj, np.ones(n - 1, bool))
    assert len(t) == 1
    np.testing.assert_allclose([t.vx[0], t.vy[0]], V, rtol=1e-12)
    np.testing.assert_allclose([t.x[0], t.y[0]], [cx, cy], rtol=1e-13)
    inertia = np.dot(mass, (x - cx) ** 2 + (y - cy) ** 2)
    ke = 0.5 * mass.sum() * V @ V + 0.5 * inertia * w * w
    assert t.kinetic_energy[0] == pytest.approx(ke, rel=1e-12)
    assert t.ke_density[0] == pytest.approx(ke / np.sum(math.pi * radius**2), rel=1e-12)


def test_fragments_match_breadth_first_search_on_random_graphs():
    for seed in range(12):
        rng = np.random.default_rng(seed)
        n = int(rng.integers(30, 200))
        nb = int(rng.integers(n // 2, 2 * n))
        bi = rng.integers(0, n, nb)
        bj = rng.integers(0, n, nb)
        keep = bi != bj
        bi, bj = np.minimum(bi[keep], bj[keep]), np.maximum(bi[keep], bj[keep])
        intact = rng.random(bi.size) < 0.7
        x, y, vx, vy = rng.normal(size=(4, n))
        radius = rng.uniform(0.5, 1.5, n)
        mass = rng.uniform(0.1, 2.0, n)
        t = fragments(x, y, vx, vy, radius, mass, bi, bj, intact, min_particles=4)
        comps = [c for c in _components_bfs(n, bi[intact], bj[intact]) if len(c) >= 4]
        got = {frozenset(np.flatnonzero(t.labels == k).tolist()) for k in range(len(t))}
        assert got == {frozenset(c) for c in comps}, seed
        assert np.all(np.diff(t.mass) <= 0)
        for k in range(len(t)):
            members = np.flatnonzero(t.labels == k)
            assert t.mass[k] == pytest.approx(mass[members].sum(), rel=1e-12)
            assert t.x[k] == pytest.approx(np.dot(mass[members], x[members]) / t.mass[k],
                                           rel=1e-9, abs=1e-12)
        assert t.debris_mass == pytest.approx(mass[t.labels < 0].sum(), rel=1e-9, abs=1e-12)


def test_select_excludes_floor_particles_and_their_bonds():
    cfg = _chain(15)
    sel = np.ones(15, bool)
    sel[:3] = False  # "fixed floor disks", bonded to the block by mistake
    t = _call(cfg, select=sel)
    assert t.n_particles.tolist() == [12]
    assert (t.labels[:3] == -1).all()
    assert t.total_mass == pytest.approx(cfg["mass"][3:].sum())
    assert t.size[0] == pytest.approx(1.0)


def test_duplicate_bonds_and_bond_order_do_not_matter():
    cfg = _chain(12)
    t1 = _call(cfg)
    perm = np.random.default_rng(0).permutation(11)
    t2 = fragments(cfg["x"], cfg["y"], cfg["vx"], cfg["vy"], cfg["radius"], cfg["mass"],
                   np.r_[cfg["bond_j"][perm], 0], np.r_[cfg["bond_i"][perm], 1],
                   np.ones(12, bool))
    assert t1.as_rows() == t2.as_rows()


def test_as_rows_and_len():
    t = _call(_chain(25, [11], vx=1.0))
    rows = t.as_rows()
    assert len(rows) == len(t) == 2
    assert list(rows[0]) == list(FragmentTable.COLUMNS)
    assert isinstance(rows[0]["n_particles"], int) and isinstance(rows[0]["mass"], float)
    assert rows[1]["ke_density"] == pytest.approx(rows[1]["kinetic_energy"] / rows[1]["area"])
    assert "2 fragments" in repr(t)


# ---------------------------------------------------------------------------- snapshots
def test_snapshot_fragments_with_saved_bonds_and_mass_fallback():
    n = 25
    cfg = _chain(n, [11])
    broken = ~cfg["intact"]
    snap = {"t": 0.1, "x": cfg["x"], "y": cfg["y"], "vx": cfg["vx"], "vy": cfg["vy"],
            "radius": cfg["radius"], "bond_broken": broken}
    bonds = json.loads(json.dumps({"i": cfg["bond_i"].tolist(), "j": cfg["bond_j"].tolist()}))
    t_area = snapshot_fragments(snap, bonds)  # no mass: areas as relative masses
    assert t_area.n_particles.tolist() == [13, 12]
    np.testing.assert_allclose(t_area.mass, t_area.area)
    t_rho = snapshot_fragments(snap, bonds, thickness=0.01, density=2650.0)
    t_ref = _call(cfg)
    np.testing.assert_allclose(t_rho.mass, t_ref.mass, rtol=1e-14)
    snap["mass"] = cfg["mass"] * 2
    np.testing.assert_allclose(snapshot_fragments(snap, bonds).mass, 2 * t_ref.mass, rtol=1e-14)
    del snap["bond_broken"]  # no breakage information: all intact
    assert len(snapshot_fragments(snap, bonds)) == 1


def test_particle_mass_fallbacks():
    r = np.array([1.0, 2.0])
    np.testing.assert_allclose(particle_mass({"radius": r}), math.pi * r**2)
    np.testing.assert_allclose(particle_mass({"radius": r}, thickness=2.0, density=[1.0, 3.0]),
                               [2 * math.pi, 24 * math.pi])


# ---------------------------------------------------------------------------- statistics
def _many_fragments(seed: int = 0) -> FragmentTable:
    """One chain cut into pieces of random lengths 10..60."""
    rng = np.random.default_rng(seed)
    lengths = rng.integers(10, 61, 40)
    n = int(lengths.sum())
    cuts = np.cumsum(lengths)[:-1] - 1  # bond k joins k and k+1
    return _call(_chain(n, cuts.tolist()))


def test_size_distribution_is_cumulative_mass_fraction():
    t = _many_fragments()
    sd = size_distribution(t)
    assert np.all(np.diff(sd.size) >= 0)
    assert sd.passing[-1] == 1.0 and np.all(np.diff(sd.passing) > 0)
    np.testing.assert_allclose(sd.passing, np.cumsum(sd.mass) / t.mass.sum())
    # mass ∝ area ∝ d² for equal disks
    np.testing.assert_allclose(sd.mass / sd.mass.sum(), sd.size**2 / np.sum(sd.size**2))


def test_fits_delegate_to_boost():
    t = _many_fragments(1)
    fit = fit_size_distribution(t)
    assert fit.reason is None and fit.n_fragments == len(t) == 40
    ref_w = boost.fit_weibull(t.size, t.mass, dimension=2, method="mle")
    ref_f = boost.fit_fractal(t.size, method="linregress")
    assert fit.weibull == ref_w
    assert fit.fractal == ref_f
    assert fit.fragmentation_degree == boost.fragmentation_degree(t.total_mass, t.mass.max())
    assert 0 < fit.weibull.r_squared <= 1 and fit.weibull.d_c > 0 and fit.weibull.nu > 0
    # the other methods are passed through
    fit2 = fit_size_distribution(t, weibull_method="lsq", fractal_method="mle")
    assert fit2.weibull == boost.fit_weibull(t.size, t.mass, dimension=2, method="lsq")
    assert fit2.fractal == boost.fit_fractal(t.size, method="mle")
    d = fit.as_dict()
    assert d["weibull_d_c"] == ref_w.d_c and d["fractal_D"] == ref_f.D and d["reason"] is None


def test_fits_with_fewer_than_three_fragments_are_none_with_reason():
    t = _call(_chain(25, [11]))
    fit = fit_size_distribution(t)
    assert fit.weibull is None and fit.fractal is None
    assert fit.fragmentation_degree == pytest.approx(25 / 13)
    assert "at least 3 fragments; got 2" in fit.reason
    assert fit.as_dict()["weibull_nu"] is None


def test_fits_on_equal_sizes_report_the_boost_error():
    t = _call(_chain(30, [9, 19]))  # three fragments of 10
    fit = fit_size_distribution(t)
    assert fit.weibull is None and fit.fractal is None
    assert fit.fragmentation_degree == pytest.approx(3.0)
    assert "weibull fit failed" in fit.reason and "not all be equal" in fit.reason


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("change", "name"),
    [
        (lambda c: c.update(y=c["y"][:-1]), "y"),
        (lambda c: c.update(vx=c["vx"][:-1]), "vx"),
        (lambda c: c.update(mass=-c["mass"]), "mass"),
        (lambda c: c.update(mass=np.r_[np.nan, c["mass"][1:]]), "mass"),
        (lambda c: c.update(radius=np.zeros_like(c["radius"])), "radius"),
        (lambda c: c.update(bond_j=c["bond_j"][:-1]), "bond_j"),
        (lambda c: c.update(bond_i=c["bond_i"] + 30), "bond_i"),
        (lambda c: c.update(bond_j=c["bond_i"]), "bond_j"),
        (lambda c: c.update(intact=c["intact"][:-1]), "intact"),
        (lambda c: c.update(x=c["x"][:, None]), "x"),
    ],
)
def test_bad_input_names_the_parameter(change, name):
    cfg = _chain(12)
    change(cfg)
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        _call(cfg)


@pytest.mark.parametrize(("kw", "name"), [({"min_particles": 0}, "min_particles"),
                                          ({"min_particles": 2.5}, "min_particles"),
                                          ({"reference_area": -1.0}, "reference_area"),
                                          ({"select": np.zeros(12, bool)}, "select"),
                                          ({"select": np.ones(3, bool)}, "select")])
def test_bad_options_name_the_parameter(kw, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        _call(_chain(12), **kw)


def test_observables_do_not_import_the_engine():
    mods = sorted(Path(clusters.__file__).parent.glob("*.py"))
    assert len(mods) > 5
    for path in mods:
        mod = path.name
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
            for nm in names:
                assert not nm.startswith(("dem.engine", "dem.kernel", "dem.effects",
                                          "dem.neighbours")), (mod, nm)
