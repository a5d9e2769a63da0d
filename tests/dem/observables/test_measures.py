"""dem.observables on constructed configurations: damage (overall and per subdomain), runouts,
impact strain rate, fracture stress, force-front speed and sub-block velocity changes."""

from __future__ import annotations

import math

import numpy as np
import pytest

import boost
from dem.observables import (
    block_frame,
    damage_by_subdomain,
    damage_ratio,
    force_front_speed,
    fracture_stress,
    front_inputs,
    impact_strain_rate,
    runouts,
    velocity_change,
)


# ---------------------------------------------------------------------------- damage
def test_damage_ratio_overall_and_over_time():
    b = np.zeros((3, 8), bool)
    b[1, :2] = True
    b[2, :6] = True
    np.testing.assert_allclose(damage_ratio(b), [0.0, 0.25, 0.75])
    assert damage_ratio(b[2]) == 0.75
    with pytest.raises(ValueError, match="^broken"):
        damage_ratio(np.zeros(0, bool))
    with pytest.raises(ValueError, match="^broken"):
        damage_ratio(np.zeros((2, 2, 2), bool))


def test_block_frame_recovers_block_coordinates_on_a_slope():
    beta = 55.0
    b = math.radians(beta)
    t = np.array([-math.cos(b), math.sin(b)])
    nrm = np.array([math.sin(b), math.cos(b)])
    r = 0.01
    uu, vv = np.meshgrid(np.arange(r, 0.3, 2 * r), np.arange(r, 0.1, 2 * r))
    uu, vv = uu.ravel(), vv.ravel()
    front = np.array([-0.5, 0.7])  # block front-bottom corner in the lab frame
    p = front[:, None] + np.outer(t, uu) + np.outer(nrm, vv)
    f = block_frame(p[0], p[1], beta, np.full(uu.size, r))
    np.testing.assert_allclose(f.u, uu, atol=1e-12)
    np.testing.assert_allclose(f.v, vv, atol=1e-12)
    assert f.length == pytest.approx(uu.max() + r) and f.height == pytest.approx(vv.max() + r)


def _grid_block(nu: int = 60, nv: int = 30, length: float = 0.6, height: float = 0.3):
    """Grid of particle centres in the block frame with horizontal and vertical bonds."""
    du, dv = length / nu, height / nv
    iu, iv = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    u = ((iu + 0.5) * du).ravel()
    v = ((iv + 0.5) * dv).ravel()
    idx = (iu * nv + iv)
    bi = np.r_[idx[:-1, :].ravel(), idx[:, :-1].ravel()]
    bj = np.r_[idx[1:, :].ravel(), idx[:, 1:].ravel()]
    return u, v, bi, bj, length, height


def test_subdomain_layers_run_from_bottom_front_to_top_rear():
    u, v, bi, bj, L, H = _grid_block()
    d = damage_by_subdomain(u, v, np.zeros(bi.size, bool), bi, bj, L, H)
    s = 0.5 * (0.5 * (u[bi] + u[bj]) / L + 0.5 * (v[bi] + v[bj]) / H)
    np.testing.assert_array_equal(d.layer_of_bond, np.minimum((s * 6).astype(int), 5))
    # the bond nearest the bottom-front corner is in layer 0, the top-rear one in layer 5
    corner_bf = np.argmin(u[bi] + u[bj] + v[bi] + v[bj])
    corner_tr = np.argmax(u[bi] + u[bj] + v[bi] + v[bj])
    assert d.layer_of_bond[corner_bf] == 0 and d.layer_of_bond[corner_tr] == 5
    # diagonal bands of equal width in s hold area fractions (1, 3, 5, 5, 3, 1)/18
    assert d.n_bonds.sum() == bi.size
    np.testing.assert_allclose(d.n_bonds / bi.size, np.array([1, 3, 5, 5, 3, 1]) / 18,
                               atol=0.01)
    np.testing.assert_array_equal(d.damage, 0.0)


def test_subdomain_damage_counts_broken_bonds_per_layer_and_over_time():
    u, v, bi, bj, L, H = _grid_block()
    d0 = damage_by_subdomain(u, v, np.zeros(bi.size, bool), bi, bj, L, H)
    layer = d0.layer_of_bond
    broken = np.zeros((3, bi.size), bool)
    broken[1, layer == 0] = True  # the bottom-front layer fails first
    broken[2] = broken[1]
    broken[2, layer == 3] = True
    broken[2, np.flatnonzero(layer == 5)[::2]] = True  # half of the top-rear layer
    d = damage_by_subdomain(u, v, broken, bi, bj, L, H)
    assert d.n_broken.shape == d.damage.shape == (3, 6)
    np.testing.assert_array_equal(d.damage[0], 0.0)
    np.testing.assert_array_equal(d.damage[1], [1, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(d.damage[2], [1, 0, 0, 1, 0, np.ceil(d0.n_bonds[5] / 2)
                                             / d0.n_bonds[5]])
    # consistent with the overall ratio
    np.testing.assert_allclose(d.n_broken.sum(axis=1) / bi.size, damage_ratio(broken))
    d1 = damage_by_subdomain(u, v, broken[2], bi, bj, L, H)
    np.testing.assert_array_equal(d1.n_broken, d.n_broken[2])


def test_subdomain_empty_layer_is_nan_with_zero_bonds():
    u = np.array([0.0, 0.1, 0.0, 0.1])
    v = np.array([0.0, 0.0, 0.1, 0.1])
    d = damage_by_subdomain(u, v, [False, True], [0, 2], [1, 3], 1.0, 1.0, n_layers=6)
    assert d.n_bonds.tolist() == [2, 0, 0, 0, 0, 0]
    assert d.damage[0] == 0.5 and np.isnan(d.damage[1:]).all()


@pytest.mark.parametrize(("kw", "name"), [({"broken": np.zeros(3, bool)}, "broken"),
                                          ({"length": 0.0}, "length"),
                                          ({"height": -1.0}, "height"),
                                          ({"n_layers": 0}, "n_layers"),
                                          ({"v": np.zeros(3)}, "v"),
                                          ({"bond_j": np.array([9])}, "bond_j")])
def test_subdomain_bad_input(kw, name):
    args = dict(u=np.zeros(4), v=np.zeros(4), broken=np.zeros(1, bool), bond_i=np.array([0]),
                bond_j=np.array([1]), length=1.0, height=1.0)
    args.update(kw)
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        damage_by_subdomain(**args)


# ---------------------------------------------------------------------------- runouts
def test_runouts_on_constructed_deposit():
    # a fragment of 20 disks at x = 1..20 m, debris spread further to x = 30 m
    x = np.r_[np.arange(1.0, 21.0), 30.0]
    r = np.full(x.size, 0.5)
    m = np.r_[np.ones(20), 1.0]
    labels = np.r_[np.zeros(20, int), -1]
    out = runouts(x, r, m, labels)
    assert out.L_s == 20.5 and out.L_s_from_fragments  # the debris disk does not count
    assert out.L_c == pytest.approx(np.dot(m, x) / m.sum())
    # 95 % of 21 equal masses: 19.95 of them, reached at the 20th disk (x = 20)
    assert out.L95 == 20.0
    assert out.H_over_L is None and out.travel is None
    # without labels the most distal particle counts
    assert runouts(x, r, m).L_s == 30.5 and not runouts(x, r, m).L_s_from_fragments
    # all debris: fall back to all particles
    assert runouts(x, r, m, -np.ones(x.size, int)).L_s == 30.5


def test_runouts_measured_from_the_kink_and_mass_weighted():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    m = np.array([1.0, 1.0, 1.0, 97.0])  # 97 % of the mass at x = 3
    out = runouts(x + 5.0, np.zeros(4), m, kink_x=5.0)
    assert out.L95 == 3.0 and out.L_c == pytest.approx(2.94)
    assert runouts(x, np.zeros(4), m, fraction=0.03).L95 == 2.0
    assert runouts(x, np.zeros(4), m, fraction=0.02).L95 == 1.0


def test_mobility_uses_mass_centre_travel_from_release():
    x = np.linspace(2.0, 4.0, 11)
    m = np.ones(11)
    out = runouts(x, np.zeros(11), m, height=0.425, release_x=-0.5)
    assert out.travel == pytest.approx(3.5)
    assert out.H_over_L == pytest.approx(boost.mobility_ratio(0.425, 3.5))
    assert out.travel_angle_deg == pytest.approx(boost.fahrboschung_deg(0.425, 3.5))
    assert set(out.as_dict()) >= {"L_s", "L95", "L_c", "H_over_L"}
    with pytest.raises(ValueError, match="^release_x"):
        runouts(x, np.zeros(11), m, height=0.425)
    with pytest.raises(ValueError, match="^release_x"):
        runouts(x, np.zeros(11), m, height=0.425, release_x=10.0)


@pytest.mark.parametrize(("kw", "name"), [({"radius": np.zeros(2)}, "radius"),
                                          ({"mass": -np.ones(3)}, "mass"),
                                          ({"mass": np.zeros(3)}, "mass"),
                                          ({"fragment_labels": np.zeros(2, int)},
                                           "fragment_labels"),
                                          ({"fraction": 0.0}, "fraction"),
                                          ({"x": np.zeros(0), "radius": np.zeros(0),
                                            "mass": np.zeros(0)}, "x")])
def test_runouts_bad_input(kw, name):
    args = dict(x=np.arange(3.0), radius=np.zeros(3), mass=np.ones(3))
    args.update(kw)
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        runouts(**args)


# ---------------------------------------------------------------------------- impact
def test_impact_strain_rate_matches_zhao_2017_range():
    g, H, ell = 1962.0, 0.425, 0.095
    v = math.sqrt(2 * g * H)
    rates = impact_strain_rate(v * np.sin(np.radians([40.0, 90.0])), ell)
    # Zhao et al. 2017 quote 275-428 1/s (l ≈ 0.095 m)
    np.testing.assert_allclose(rates, [275.0, 428.0], rtol=0.02)
    assert impact_strain_rate(-2.0, 0.5) == 4.0
    with pytest.raises(ValueError, match="^block_length"):
        impact_strain_rate(1.0, 0.0)
    with pytest.raises(ValueError, match="^v_vertical"):
        impact_strain_rate(np.nan, 1.0)


def test_fracture_stress_definition():
    F, ell, T = 2.0e5, 0.095, 0.01
    sig = fracture_stress(F, ell * T, 70.0)
    assert sig == pytest.approx(F / (ell * T / math.sin(math.radians(70.0))), rel=1e-14)
    np.testing.assert_allclose(fracture_stress([F, -F], ell * T, 90.0), F / (ell * T))
    with pytest.raises(ValueError, match="^area"):
        fracture_stress(F, 0.0, 70.0)
    with pytest.raises(ValueError, match="^slope_deg"):
        fracture_stress(F, 1.0, 0.0)


# ---------------------------------------------------------------------------- force front
def _synthetic_front(speed: float, *, n: int = 400, noise: float = 0.02, seed: int = 0,
                     baseline: float = 0.0, dt: float = 2e-6):
    """Signal rising smoothly when a front at ``speed`` reaches each particle (plus
    multiplicative and additive noise and a static baseline)."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.0, 0.09, n)
    t = np.arange(0.0, 3e-4, dt)
    t_hit = 2e-5 + d / speed + rng.normal(0.0, 1e-6, n)  # 1 µs arrival jitter
    amp = rng.uniform(0.5, 2.0, n) * 1e6
    rise = 1.0 / (1.0 + np.exp(-np.clip((t[:, None] - t_hit) / 1.5e-6, -60, 60)))
    sig = baseline + amp * rise * (1 + noise * rng.normal(size=(t.size, n)))
    sig += noise * 1e6 * 0.05 * rng.normal(size=sig.shape)
    return t, d, sig


@pytest.mark.parametrize("method", ["theilsen", "linregress"])
def test_force_front_speed_recovers_known_speed(method):
    vp = boost.p_wave_speed(1.67e9, 0.25, 0.41, 2650.0)  # 1,132 m/s
    t, d, sig = _synthetic_front(vp)
    fit = force_front_speed(t, d, sig, 0.5, method=method)
    assert fit.speed == pytest.approx(vp, rel=0.03)
    assert fit.speed_low <= fit.speed <= fit.speed_high
    assert fit.t0 == pytest.approx(2e-5, abs=2e-6)
    assert fit.r_squared > 0.95 and fit.n == d.size and fit.method == method


def test_force_front_speed_is_robust_to_outliers_and_baseline():
    t, d, sig = _synthetic_front(800.0, baseline=3e5, seed=1)
    # 5 % of the particles light up early (e.g. a contact with the floor): outliers
    bad = np.random.default_rng(5).choice(d.size, d.size // 20, replace=False)
    sig[10:, bad] += 5e6
    fit = force_front_speed(t, d, sig, 0.3)
    assert fit.speed == pytest.approx(800.0, rel=0.03)


def test_force_front_absolute_threshold_and_t_start():
    t, d, sig = _synthetic_front(1500.0, seed=2)
    fit = force_front_speed(t, d, sig, 2.0e5, relative=False, t_start=1e-5)
    assert fit.speed == pytest.approx(1500.0, rel=0.05)
    # a level no particle reaches
    with pytest.raises(ValueError, match="^signal"):
        force_front_speed(t, d, sig, 1e9, relative=False)


def test_force_front_theilsen_subsamples_large_inputs():
    t, d, sig = _synthetic_front(1000.0, n=3000, seed=4, dt=4e-6)
    fit = force_front_speed(t, d, sig, 0.5, max_points=500)
    assert fit.speed == pytest.approx(1000.0, rel=0.04)
    assert fit.n == 3000  # all arrivals are reported, the fit used 500


def test_force_front_exact_interpolation():
    # piecewise-linear ramps: arrival times interpolate exactly
    t = np.linspace(0.0, 1.0, 11)
    d = np.array([0.0, 1.0, 2.0, 3.0])
    t_hit = 0.15 + d * 0.2  # speed 5 m/s
    sig = np.clip((t[:, None] - t_hit) / 0.05 + 0.5, 0.0, 1.0)
    fit = force_front_speed(t, d, sig, 0.5, method="linregress")
    np.testing.assert_allclose(fit.arrival, t_hit, atol=1e-12)
    assert fit.speed == pytest.approx(5.0) and fit.t0 == pytest.approx(0.15)
    assert fit.r_squared == pytest.approx(1.0)


@pytest.mark.parametrize(("kw", "name"), [({"times": np.zeros(5)}, "times"),
                                          ({"signal": np.zeros((4, 3))}, "signal"),
                                          ({"distances": -np.ones(3)}, "distances"),
                                          ({"threshold": 1.5}, "threshold"),
                                          ({"method": "ols"}, "method")])
def test_force_front_bad_input(kw, name):
    args = dict(times=np.arange(5.0), distances=np.arange(3.0), signal=np.zeros((5, 3)),
                threshold=0.5)
    args.update(kw)
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        force_front_speed(**args)


def test_front_inputs_from_snapshots():
    t, d, sig = _synthetic_front(1000.0, n=50, seed=3, dt=5e-6)
    ang = np.random.default_rng(0).uniform(0, math.pi / 2, d.size)
    x, y = 0.2 + d * np.cos(ang), -0.1 + d * np.sin(ang)
    snaps = [{"t": np.float64(tk), "x": x + 1e-3 * k, "y": y, "stress_proxy": sig[k],
              "group": np.zeros(d.size, int)} for k, tk in enumerate(t)]
    tt, dd, ss = front_inputs(snaps, (0.2, -0.1))
    np.testing.assert_allclose(tt, t)
    np.testing.assert_allclose(dd, d, atol=1e-12)  # distances from the first snapshot
    np.testing.assert_array_equal(ss, sig)
    fit = force_front_speed(tt, dd, ss)
    assert fit.speed == pytest.approx(1000.0, rel=0.05)
    sel = np.arange(d.size) < 10
    assert front_inputs(snaps, (0.2, -0.1), select=sel)[2].shape == (t.size, 10)
    with pytest.raises(ValueError, match="key 'force'"):
        front_inputs(snaps, key="force")


# ---------------------------------------------------------------------------- sub-blocks
def test_velocity_change_of_front_and_rear_sub_blocks():
    groups = np.array(["front"] * 3 + ["rear"] * 2)
    m = np.array([1.0, 1.0, 2.0, 1.0, 3.0])
    vb = np.full(5, 4.0)
    va = np.array([5.0, 5.0, 5.0, 2.0, 2.0])
    out = velocity_change(vb, va, m, groups)
    assert list(out) == ["front", "rear", "whole"]
    f, r, w = out["front"], out["rear"], out["whole"]
    assert (f.v_before, f.v_after, f.phi_v) == (4.0, 5.0, 0.25)
    assert f.E_before == 0.5 * 4 * 16 and f.phi_e == pytest.approx(25 / 16 - 1)
    assert r.phi_v == -0.5 and r.phi_e == pytest.approx(-0.75)
    assert w.v_after == pytest.approx((4 * 5 + 4 * 2) / 8) and w.n == 5 and w.mass == 8.0
    assert w.E_after == pytest.approx(f.E_after + r.E_after)
    # full kinetic energy with vertical components
    out2 = velocity_change(vb, va, m, groups, vy_before=np.full(5, 3.0), vy_after=np.zeros(5),
                           whole=None)
    assert "whole" not in out2
    assert out2["front"].E_before == pytest.approx(0.5 * 4 * 25)
    assert out2["front"].phi_v == 0.25  # v is horizontal either way
    # numeric groups (e.g. fragment ids); zero before-velocity gives NaN, not an error
    out3 = velocity_change(np.zeros(2), np.ones(2), np.ones(2), [1, 0])
    assert list(out3)[:2] == [0, 1] and math.isnan(out3[0].phi_v)
    assert out3[0].as_dict()["v_after"] == 1.0


@pytest.mark.parametrize(("kw", "name"), [({"vx_after": np.zeros(2)}, "vx_after"),
                                          ({"mass": -np.ones(3)}, "mass"),
                                          ({"groups": np.zeros(2)}, "groups"),
                                          ({"vy_before": np.zeros(3)}, "vy_before")])
def test_velocity_change_bad_input(kw, name):
    args = dict(vx_before=np.ones(3), vx_after=np.ones(3), mass=np.ones(3), groups=np.zeros(3))
    args.update(kw)
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        velocity_change(**args)
