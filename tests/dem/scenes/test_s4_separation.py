"""S4 (Lin et al. 2022): the separation observables and the joint made by reducing cohesion.

* :func:`dem.observables.separation.separation` on a synthetic result whose front and rear
  sub-blocks split at a known time: the event and the before/after values are found exactly
  (the velocities are linear in time between samples, so the interpolation is exact), a
  short excursion above the threshold (elastic ringing) is not taken for the event, and the
  bond events (first broken bond across the joint, complete fracture) land on the snapshots
  where they were put.
* :func:`dem.joints.lin2022_joints` ``construction="cohesion_band"``: exactly the bonds whose
  contact point lies in the band (or that cross its centre line) get the reduced cohesion,
  their tensile strength and every other bond unchanged; in the shipped scene too.
* The ``linearpbond`` bond law: a bond of reduced cohesion pulled in pure tension breaks at
  c / tan φ, while under ``pc2004`` it holds to its tensile strength.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.effects.bonds import BP
from dem.joints import LIN2022_CONFIGS, Joint, apply_joints, lin2022_joints
from dem.observables.separation import (
    CRACKING_STAGE_T1,
    bifurcation_time,
    monitoring_particles,
    separation,
    stage_window,
)
from dem.observe import Result
from dem.packing import dense_block, make_bonds

H, G = 0.12, 1962.0                # S4's drop height and gravity
V0 = math.sqrt(2.0 * G * H)        # the velocity scale (21.7 m/s)


def _synthetic(t_split: float, rate: float, *, ring: tuple[float, float] | None = None,
               broken_at: dict[int, float] | None = None,
               bottom_later: float = 0.0) -> tuple[Result, dict]:
    """A 20 x 6 grid of unit-mass disks (1 mm apart) on a flat floor moving at 10 m/s;
    from ``t_split`` the front half (u < 10 mm) gains speed at ``rate`` (m/s²), the rear
    loses it at the same rate.  ``ring`` = (t0, t1): a short extra speed of 2 m/s on the
    front half in [t0, t1).  Bonds join grid neighbours; ``broken_at`` maps a bond index
    to the time it breaks; ``bottom_later``: the lower half (v < 3 mm) splits this much
    later."""
    nu, nv = 20, 6
    u = np.repeat(np.arange(nu) * 1e-3 + 0.5e-3, nv)
    v = np.tile(np.arange(nv) * 1e-3 + 0.5e-3, nu)
    n = u.size
    front = u < 10e-3
    idx = np.arange(n).reshape(nu, nv)
    bi = np.concatenate([idx[:-1].ravel(), idx[:, :-1].ravel()])
    bj = np.concatenate([idx[1:].ravel(), idx[:, 1:].ravel()])
    order = np.lexsort((bj, bi))
    bi, bj = bi[order], bj[order]
    t = np.arange(0.0, 2e-3 + 1e-9, 1e-5)
    snaps = []
    late = np.where(v < 3e-3, bottom_later, 0.0)
    for tt in t:
        dv = rate * np.maximum(tt - t_split - late, 0.0)
        vx = np.where(front, 10.0 + dv, 10.0 - dv)
        if ring is not None and ring[0] <= tt < ring[1]:
            vx = vx + 2.0 * front
        broken = np.zeros(bi.size, bool)
        for b, tb in (broken_at or {}).items():
            broken[b] = tt >= tb
        snaps.append({"t": np.array(tt), "x": -u, "y": v.copy(), "vx": vx, "vy": 0.0 * u,
                      "radius": np.full(n, 0.5e-3), "mass": np.ones(n), "bond_broken": broken})
    scene = {"terrain": {"slope_deg": 0.0}, "effects": {"gravity": {"g": G}},
             "particles": {"block": {"release_height": H}}}
    res = Result(series={}, snapshots=snaps, scene=scene, meta={}, bonds={"i": bi, "j": bj})
    return res, {"front": front, "bi": bi, "bj": bj, "u": u}


def test_stage_window_converts_the_normalised_time():
    """t = t' (2H/g')^½: the T1 cracking stage 0.00257 is 28.4 µs in S4."""
    assert stage_window(H, G) == pytest.approx(CRACKING_STAGE_T1 * math.sqrt(2 * H / G))
    assert stage_window(H, G) == pytest.approx(28.42e-6, rel=1e-3)
    with pytest.raises(ValueError, match="gravity"):
        stage_window(H, 0.0)


def test_monitoring_particles_sit_two_diameters_off_the_joint():
    """Three per side, equally spaced in height, ~2 mean diameters from the centre line."""
    p = dense_block(0.094, 0.045, 0.25e-3, 1.25e-3, rng=np.random.default_rng(3))
    m = monitoring_particles(p.u, p.v, p.r, 0.047, 0.045, half_width=0.75e-3)
    d_mean = 2 * np.mean(p.r)
    off = p.u[m.index] - 0.047
    assert np.all(off[:3] > 0) and np.all(off[3:] < 0)               # rear, then front
    np.testing.assert_allclose(np.abs(off), 2 * d_mean, atol=1.3e-3)  # one disk size
    np.testing.assert_allclose(p.v[m.index], np.tile(m.level, 2), atol=1.3e-3)
    np.testing.assert_allclose(np.diff(m.level), -0.015)              # 45 mm / 3


def test_separation_found_exactly_on_a_synthetic_split():
    """A split at 0.5 ms at 2e4 m/s²: |ΔV| = 4e4 (t − 0.5 ms) reaches 0.05 V0 at
    0.5 ms + 0.05 V0 / 4e4; before/after are the speeds there and 28.4 µs later."""
    t_split, rate = 5e-4, 2e4
    res, g = _synthetic(t_split, rate, ring=(2e-4, 2.5e-4))
    out = separation(res, threshold=0.05, hold=1e-4)
    t_ev = t_split + 0.05 * V0 / (2 * rate)
    assert out.t_separation == pytest.approx(t_ev, abs=1e-12)
    assert all(tp == pytest.approx(t_ev, abs=1e-12) for tp in out.pair_times)
    win = stage_window(H, G)
    assert out.t_before == out.t_separation and out.t_after == pytest.approx(t_ev + win)
    dv_b, dv_a = rate * (t_ev - t_split), rate * (t_ev + win - t_split)
    f, r, w = out.changes["front"], out.changes["rear"], out.changes["whole"]
    assert f.v_before == pytest.approx(10 + dv_b) and f.v_after == pytest.approx(10 + dv_a)
    assert r.v_before == pytest.approx(10 - dv_b) and r.v_after == pytest.approx(10 - dv_a)
    assert f.phi_v == pytest.approx((dv_a - dv_b) / (10 + dv_b))
    assert r.phi_e == pytest.approx(((10 - dv_a) ** 2 - (10 - dv_b) ** 2) / (10 - dv_b) ** 2)
    assert w.phi_v == pytest.approx(0.0, abs=1e-12)                   # momentum kept
    assert f.n == r.n == 60 and np.count_nonzero(g["front"]) == 60


def test_threshold_and_hold_move_the_event_as_the_definition_says():
    """A higher threshold on the same ramp gives a later event (linearly); a hold longer
    than the ringing pulse is needed to skip it, a shorter one takes the pulse."""
    res, _ = _synthetic(5e-4, 2e4, ring=(2e-4, 2.5e-4))
    for thr in (0.025, 0.05, 0.1):
        out = separation(res, threshold=thr, hold=1e-4)
        assert out.t_separation == pytest.approx(5e-4 + thr * V0 / 4e4, abs=1e-12)
    early = separation(res, threshold=0.05, hold=2e-5)
    assert 1.9e-4 < early.t_separation <= 2e-4                          # the 50 µs pulse
    none = _synthetic(5e-4, 0.0)[0]
    out = separation(none)
    assert math.isnan(out.t_separation) and out.changes == {}


def test_the_first_pair_to_split_is_the_event():
    """The top of the joint opens 0.3 ms before the bottom: the event is the top pair's
    split (P1/P4), the bottom pair (P3/P6) splits 0.3 ms later."""
    res, _ = _synthetic(5e-4, 2e4, bottom_later=3e-4)
    out = separation(res)
    t_ev = 5e-4 + 0.05 * V0 / 4e4
    assert out.pair_times[0] == pytest.approx(t_ev, abs=1e-12)
    assert out.pair_times[2] == pytest.approx(t_ev + 3e-4, abs=1e-12)
    assert out.t_separation == pytest.approx(t_ev, abs=1e-12)
    assert separation(res, pair=2).t_separation == pytest.approx(t_ev + 3e-4, abs=1e-12)
    with pytest.raises(ValueError, match="pair"):
        separation(res, pair=3)


def test_bond_events_across_the_joint():
    """Bonds across the joint (u = 10 mm) break at 0.3 ms (one) and 0.6 ms (the rest): the
    first break and the complete fracture are found at those snapshots; a bond broken
    elsewhere does not count."""
    res, g = _synthetic(5e-4, 2e4)
    u, bi, bj = g["u"], g["bi"], g["bj"]
    across = np.flatnonzero((u[bi] - 10e-3) * (u[bj] - 10e-3) < 0)
    elsewhere = int(np.flatnonzero(u[bi] > 15e-3)[0])
    times = {int(across[0]): 3e-4, elsewhere: 1e-4}
    times.update({int(b): 6e-4 for b in across[1:]})
    res, _ = _synthetic(5e-4, 2e4, broken_at=times)
    out = separation(res)
    assert out.t_first_break == pytest.approx(3e-4) and out.t_complete == pytest.approx(6e-4)
    assert out.cracked
    intact = separation(_synthetic(5e-4, 2e4)[0])
    assert math.isnan(intact.t_first_break) and not intact.cracked


def test_bifurcation_time_rejects_bad_input():
    with pytest.raises(ValueError, match="threshold"):
        bifurcation_time([0.0, 1.0], [0.0, 1.0], [0.0, 0.0], 0.0, 0.0)
    with pytest.raises(ValueError, match="increasing"):
        bifurcation_time([1.0, 0.0], [0.0, 1.0], [0.0, 0.0], 1.0, 0.0)


def _contact_or_crossing(u, v, r, bi, bj, u0, hw):
    """Bonds whose contact point is within hw of u = u0, or that cross u = u0 (by hand)."""
    d = np.hypot(u[bi] - u[bj], v[bi] - v[bj])
    uc = u[bi] + (u[bj] - u[bi]) * (r[bi] + 0.5 * (d - r[bi] - r[bj])) / d
    return (np.abs(uc - u0) <= hw) | ((u[bi] - u0) * (u[bj] - u0) <= 0)


def test_cohesion_band_reduces_cohesion_in_the_band_only():
    """T2/T3 as Lin makes them: the band's bonds (contact point in the 1.5 mm band) get
    cohesion σ and keep their tensile strength; T1 debonds the crossing set as before."""
    length, height = 0.03, 0.015                     # a piece of block at study resolution
    p = dense_block(length, height, 0.075e-3, 0.375e-3, rng=np.random.default_rng(5))
    bi, bj = make_bonds(p.u, p.v, p.r, 0.0375e-3)
    for cfg in ("T2", "T3"):
        js = lin2022_joints(cfg, length, height, construction="cohesion_band")
        res = apply_joints(p.u, p.v, bi, bj, js, r=p.r)
        want = _contact_or_crossing(p.u, p.v, p.r, bi, bj, length / 2, 0.75e-3)
        np.testing.assert_array_equal(res.weakened, want)
        assert np.all(res.cohesion_override[want] == LIN2022_CONFIGS[cfg][1])
        assert np.all(np.isnan(res.strength_override))           # tensile strength kept
        assert np.all(np.isnan(res.cohesion_override[~want])) and not res.debonded.any()
        # at this resolution (disks below the half-width) the crossing bonds are in the band
        assert np.all(np.abs(p.u[bi] - length / 2)[want] < 0.75e-3 + 2 * p.r.max())
        old = apply_joints(p.u, p.v, bi, bj, lin2022_joints(cfg, length, height))
        assert old.weakened.sum() > res.weakened.sum()           # the segment rule is wider
    t1 = apply_joints(p.u, p.v, bi, bj,
                      lin2022_joints("T1", length, height, construction="cohesion_band"), r=p.r)
    t1_old = apply_joints(p.u, p.v, bi, bj, lin2022_joints("T1", length, height))
    np.testing.assert_array_equal(t1.debonded, t1_old.debonded)
    assert t1.n_fragments == 2
    cut = lin2022_joints("T3", length, height, construction="cohesion_band_cutoff")[0]
    assert cut.bond_cohesion == pytest.approx(8.61e6 * math.tan(math.radians(30.0)))


def test_joint_rules_reject_bad_combinations():
    with pytest.raises(ValueError, match="weakens = 'cohesion'"):
        Joint((0.0, 0.0), 0.0, strength=1e6, cohesion=1e6, weakens="cohesion")
    with pytest.raises(ValueError, match="select"):
        Joint((0.0, 0.0), 0.0, select="nearest")
    with pytest.raises(ValueError, match="persistent"):
        Joint((0.0, 0.0), 0.0, cohesion=1e6, weakens="cohesion", select="contact", length=0.01)
    with pytest.raises(ValueError, match="construction"):
        lin2022_joints("T3", 0.094, 0.045, construction="line")
    j = Joint((0.0, 0.0), 0.0, width=1e-3, cohesion=1e6, weakens="cohesion", select="contact")
    with pytest.raises(ValueError, match="radii"):
        apply_joints(np.array([0.0, 1e-3]), np.zeros(2), np.array([0]), np.array([1]), [j])


def test_shipped_s4_scene_weakens_only_the_band():
    """s4_lin2022 T3: the reduced-cohesion bonds are the band's, all tensile strengths and
    every other cohesion are Table 1's 95 MPa; the bond law is linearpbond."""
    s = dem.load_scene("s4_lin2022", config="T3")
    coh, sig = s.bonds.prm[:, BP["cohesion"]], s.bonds.prm[:, BP["sigma_t"]]
    assert np.all(sig == 95e6) and not s.bonds.broken0.any()
    fr = s.frames["block"]
    want = _contact_or_crossing(fr["u"], fr["v"], s.particles.radius, s.bonds.i, s.bonds.j,
                                fr["length"] / 2, 0.75e-3)
    np.testing.assert_array_equal(coh == 8.61e6, want)
    assert np.all(coh[~want] == 95e6)
    assert s.effects["bonds"].options["criterion"] == "linearpbond"


def _pair(criterion: str) -> dem.Scene:
    r, th = 0.01, 0.01
    return dem.load_scene({
        "scene": {"name": "bond_pair", "thickness": th},
        "particles": {"pair": {"generator": "list", "x": [0.0, 2 * r], "y": [0.0, 0.0],
                               "radius": r, "density": 2650.0, "vx": [0.0, 1e-2],
                               "mobile": False}},
        "effects": {"bonds": {"young_modulus": 1e9, "stiffness_ratio": 2.5,
                              "tensile_strength": 1e6, "cohesion": 0.3e6,
                              "friction_angle_deg": 30.0, "criterion": criterion}},
        "run": {"duration": 3e-3, "dt": 1e-7, "output_interval": 1e-6},
    })


def test_linearpbond_breaks_a_weak_cohesion_bond_in_tension():
    """Pulled apart at 1 cm/s, a bond of cohesion 0.3 MPa and tensile strength 1 MPa breaks
    when F_n/A reaches c / tan 30° = 0.52 MPa under linearpbond (the shear strength
    c − σ tan φ reaches 0), at 1 MPa under pc2004; within 1 % (one step is 1e-4 of it)."""
    for crit, stress in (("linearpbond", 0.3e6 / math.tan(math.radians(30.0))),
                         ("pc2004", 1e6)):
        scene = _pair(crit)
        kn, area = scene.bonds.prm[0, BP["kn"]], scene.bonds.prm[0, BP["area"]]
        res = dem.run(scene, progress=False)
        t_break = res.series["t"][np.argmax(res.series["damage"] > 0)]
        assert t_break == pytest.approx(stress * area / (kn * 1e-2), rel=0.01), crit
