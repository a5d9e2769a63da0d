"""The paper's force-front measure (dem.observables.force_front_paper) on synthetic fronts."""

import numpy as np
import pytest

from dem.joints import zhao2018_joints
from dem.observables.force_front_paper import (
    PAPER_CURVE_SPACING_S,
    PAPER_THRESHOLD_N,
    disk_force_intensity,
    eq2_p_wave_speed,
    front_curves,
    joint_cuts,
    paper_front_speeds,
)

L, H = 0.1, 0.05


def _block(rng, n=4000):
    return rng.uniform(0.0, L, n), rng.uniform(0.0, H, n)


def _stepped_front(u, v1, v2, cut, width, delay, t_on=3e-6):
    """Arrival times of a front at v1 up to the joint band, held ``delay`` there, then v2."""
    near = cut - 0.5 * width
    far = cut + 0.5 * width
    return np.where(u < near, t_on + u / v1,
                    np.where(u <= far, t_on + near / v1 + delay,
                             t_on + near / v1 + delay + (u - far) / v2))


def _signal(times, arrival, peak=50.0, rise=2e-6, decay=30e-6):
    """A pulse: rises over ``rise`` to ``peak`` at the arrival, decays behind it (first wave)."""
    dt = times[:, None] - arrival[None, :]
    return np.where(dt < 0, 0.0, peak * np.minimum(dt / rise, 1.0) * np.exp(-np.maximum(dt, 0)
                                                                             / decay))


def test_speed_and_delay_recovered_at_the_papers_spacing():
    rng = np.random.default_rng(3)
    u, v = _block(rng)
    v1, v2, delay, cut, w = 1100.0, 600.0, 25e-6, 0.05, 3e-3
    times = np.arange(0.0, 4e-4, 1e-6)
    arr = _stepped_front(u, v1, v2, cut, w, delay)
    f = _signal(times, arr)
    curves = front_curves(times, u, v, f, band_width=H / 10, length=L)
    assert curves.spacing == PAPER_CURVE_SPACING_S and curves.threshold == PAPER_THRESHOLD_N
    pf = paper_front_speeds(curves, [cut], cut_width=w)
    s1, s2 = pf.segments
    assert s1.n >= 3 and s2.n >= 3
    assert s1.speed == pytest.approx(v1, rel=0.05)
    assert s2.speed == pytest.approx(v2, rel=0.05)
    # lines extrapolated to the joint's centre: the held time less the half-band crossings
    expected = delay - 0.5 * w * (1.0 / v1 + 1.0 / v2)
    assert pf.delays[0] == pytest.approx(expected, abs=PAPER_CURVE_SPACING_S / 2)
    assert pf.near_field_speed == pytest.approx(v1, rel=0.05)
    # crossing the joint zone (band and one width either side): w at v1, held, w at v2
    assert pf.crossing_times[0] == pytest.approx(w / v1 + delay + w / v2,
                                                 abs=PAPER_CURVE_SPACING_S / 2)


def test_unhindered_front_has_no_delay_and_one_speed():
    rng = np.random.default_rng(4)
    u, v = _block(rng)
    times = np.arange(0.0, 3e-4, 1e-6)
    f = _signal(times, 3e-6 + u / 900.0)
    pf = paper_front_speeds(front_curves(times, u, v, f, band_width=H / 10, length=L), [0.05],
                            cut_width=3e-3)
    assert [s.speed for s in pf.segments] == pytest.approx([900.0, 900.0], rel=0.05)
    assert abs(pf.delays[0]) < 3e-3 / 900.0 + PAPER_CURVE_SPACING_S / 2
    assert pf.crossing_times[0] == pytest.approx(9e-3 / 900.0, abs=PAPER_CURVE_SPACING_S / 2)


def test_first_wave_only_ignores_later_loading():
    # a second, slower rise everywhere after the first wave must not change the speed
    rng = np.random.default_rng(5)
    u, v = _block(rng)
    times = np.arange(0.0, 6e-4, 1e-6)
    f = _signal(times, 3e-6 + u / 1000.0) + _signal(times, 2.5e-4 + u / 200.0, peak=100.0)
    c = front_curves(times, u, v, f, band_width=H / 10, length=L)
    assert c.times[c.first_wave].max() < 1.3e-4
    assert paper_front_speeds(c).near_field_speed == pytest.approx(1000.0, rel=0.05)


def test_threshold_selects_what_counts_as_arrived():
    rng = np.random.default_rng(6)
    u, v = _block(rng, 2000)
    times = np.arange(0.0, 3e-4, 1e-6)
    # amplitude decays with distance: a high threshold loses the far disks
    f = _signal(times, 3e-6 + u / 1000.0, peak=1.0) * (40.0 * (1.0 - u / L) + 1.0)[None, :]
    lo = front_curves(times, u, v, f, threshold=2.0, band_width=H / 10, length=L)
    hi = front_curves(times, u, v, f, threshold=20.0, band_width=H / 10, length=L)
    assert np.nanmax(hi.position) < 0.6 * L < np.nanmax(lo.position)


def test_snapshots_too_sparse_are_refused():
    u = np.linspace(0, L, 10)
    with pytest.raises(ValueError, match="half the curve spacing"):
        front_curves(np.arange(0, 1e-4, 1e-5), u, np.zeros(10), np.zeros((10, 10)))


def test_intensity_is_half_the_summed_contact_forces():
    # a disk in a chain carrying 5 N: sum |F| = 10 N, sigma = 10 / (2 R T)
    r, t = 1.5e-3, 3e-3
    sigma = 10.0 / (2 * r * t)
    assert disk_force_intensity([sigma], [r], t)[0] == pytest.approx(5.0)
    with pytest.raises(ValueError, match="thickness"):
        disk_force_intensity([1.0], [r], 0.0)


def test_eq2_from_the_papers_constants():
    assert eq2_p_wave_speed(1.67e9, 0.25, 0.41, 2650.0) == pytest.approx(1132.0, abs=0.5)


def test_joint_cuts_of_transversal_and_inclined_joints():
    assert joint_cuts(zhao2018_joints("T2", 0.095, 0.0475), 0.0475) == pytest.approx((0.0475,))
    assert joint_cuts(zhao2018_joints("T4", 0.095, 0.0475), 0.0475) == ()


def _creeping_front(u, v1, v2, cut, zone, creep, t_on=3e-6):
    """A front at v1 that creeps through the joint zone (cut ± zone) at ``creep`` m/s, then
    goes on at v2, rests 15 mm before the rear face for 60 μs and then creeps to it at
    ``creep`` (the force front near a stress-free face)."""
    a, b = cut - zone, cut + zone
    t_a = t_on + a / v1
    t_b = t_a + (b - a) / creep
    arr = np.where(u < a, t_on + u / v1, np.where(u <= b, t_a + (u - a) / creep,
                                                  t_b + (u - b) / v2))
    stall = L - 15e-3
    t_stall = t_b + (stall - b) / v2
    return np.where(u > stall, t_stall + 60e-6 + (u - stall) / creep, arr)


def test_subdomain_speeds_leave_out_the_joint_zone_and_the_rear_face_stall():
    """The front slows against the joint face (here: creeps through the whole joint zone)
    and stalls before the stress-free rear face: neither is a subdomain's speed; both
    subdomain lines give the speeds the front has there, and the crossing time holds the
    joint's slowing."""
    rng = np.random.default_rng(5)
    u, v = _block(rng, 8000)
    v1, v2, cut, w, creep = 1000.0, 800.0, 0.05, 3e-3, 100.0
    times = np.arange(0.0, 4e-4, 1e-6)
    f = _signal(times, _creeping_front(u, v1, v2, cut, 1.5 * w, creep))
    pf = paper_front_speeds(front_curves(times, u, v, f, band_width=H / 10, length=L), [cut],
                            cut_width=w)
    s1, s2 = pf.segments
    assert s1.speed == pytest.approx(v1, rel=0.05) and s2.speed == pytest.approx(v2, rel=0.05)
    assert pf.near_field_speed == pytest.approx(v1, rel=0.05)
    assert pf.crossing_times[0] == pytest.approx(3 * w / creep, abs=PAPER_CURVE_SPACING_S)
    # the creep after the rest (15 curves at 100 m/s) is left out of the last line
    assert s2.n <= 5
    with pytest.raises(ValueError, match="stall_ratio"):
        paper_front_speeds(front_curves(times, u, v, f, band_width=H / 10, length=L),
                           stall_ratio=1.0)


def test_layers_between_longitudinal_joints_keep_their_own_fronts():
    """A longitudinal joint at v = H/2 with the upper layer's front at half the speed: each
    layer's reading recovers its speed, and the whole-block median (half the bands in each
    layer) gives neither."""
    from dem.observables.force_front_paper import front_curves_layers

    rng = np.random.default_rng(5)
    u, v = _block(rng)
    v_lo, v_hi, w = 1100.0, 550.0, 3e-3
    arr = 3e-6 + u / np.where(v < 0.5 * H, v_lo, v_hi)
    times = np.arange(0.0, 4e-4, 1e-6)
    f = _signal(times, arr)
    kw = {"band_width": H / 10, "length": L}
    low, high = front_curves_layers(times, u, v, f, [0.5 * H], cut_width=w, **kw)
    assert paper_front_speeds(low).near_field_speed == pytest.approx(v_lo, rel=0.05)
    assert paper_front_speeds(high).near_field_speed == pytest.approx(v_hi, rel=0.05)
    whole = paper_front_speeds(front_curves(times, u, v, f, **kw)).near_field_speed
    assert not (abs(whole - v_lo) < 0.05 * v_lo or abs(whole - v_hi) < 0.05 * v_hi)
    # the joint zone (1.5 w either side) is in no layer; a layer with no disk is refused
    assert np.nanmax(low.curve_u) <= L
    with pytest.raises(ValueError, match="holds no disk"):
        front_curves_layers(times, u, v, f, [0.02, 0.021], cut_width=w, **kw)


def test_layer_cuts_of_longitudinal_joints():
    from dem.observables.force_front_paper import layer_cuts

    assert layer_cuts(zhao2018_joints("T4", L, H)) == pytest.approx((0.5 * H,))
    assert layer_cuts(zhao2018_joints("T5", L, H)) == pytest.approx((H / 3, 2 * H / 3))
    assert layer_cuts(zhao2018_joints("T6", L, H)) == pytest.approx((0.5 * H,))
    assert joint_cuts(zhao2018_joints("T6", L, H), H) == pytest.approx((0.5 * L,))
    assert layer_cuts(zhao2018_joints("T3", L, H)) == ()
    # a random set's inclined joints are cuts, never layers
    tj = zhao2018_joints("TJ1", L, H, rng=np.random.default_rng(1))
    assert len(layer_cuts(tj)) + len(joint_cuts(tj, H)) == len(tj)
