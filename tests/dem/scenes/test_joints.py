"""dem.joints: dip convention, band rule, named patterns (Zhao 2018, Lin 2022), pieces
and initial damage."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dem.geometry import place_on_slope
from dem.joints import (
    LIN2022_CONFIGS,
    ZHAO2018_CONFIGS,
    BlockFrame,
    Joint,
    apply_joints,
    bonds_crossing,
    joint_set,
    lin2022_joints,
    parse_dip,
    random_joint_set,
    zhao2018_joints,
)
from dem.packing import dense_block, make_bonds

# Zhao et al. 2018 Table 2 (tables/zhao2018_table2_joint_configurations.csv)
TABLE2 = {"T1": (1, 0.0), "T2": (2, 0.038), "T3": (3, 0.077), "T4": (2, 0.019),
          "T5": (3, 0.036), "T6": (4, 0.056), "TJ1": (38, 0.272), "TJ2": (38, 0.292),
          "TJ3": (44, 0.297), "TJ4": (86, 0.388), "TJ5": (55, 0.337), "TJ6": (100, 0.438)}

ZL, ZH = 0.095, 0.0475  # the S2/S3 block


@pytest.fixture(scope="module")
def zhao_block():
    """The S3 block at CI resolution (the paper's radii) and a finer one (radii / 3)."""
    out = {}
    for name, scale in (("ci", 1.0), ("fine", 3.0)):
        a, b = 0.75e-3 / scale, 2.25e-3 / scale
        p = dense_block(ZL, ZH, a, b, rng=np.random.default_rng(0))
        out[name] = (p, *make_bonds(p.u, p.v, p.r, 0.1 * a))
    return out


# ------------------------------------------------------------------ conventions
@pytest.mark.parametrize("dip, theta", [("0E", 90.0), ("90E", 0.0), ("90W", 0.0),
                                        ("45E", 45.0), ("45W", 135.0), ("75E", 15.0),
                                        ("65W", 155.0), ("0W", 90.0)])
def test_dip_notation_to_line_angle(dip, theta):
    j = Joint.from_notation(dip, (0.0, 0.0))
    assert j.line_angle_deg == pytest.approx(theta)
    c, s = j.direction
    assert math.hypot(c, s) == pytest.approx(1.0)
    assert c * j.normal[0] + s * j.normal[1] == pytest.approx(0.0, abs=1e-15)


def test_east_dipping_joint_descends_toward_the_front():
    """'αE' descends (toward the base, v decreasing) toward the front (u = 0, downslope):
    east in the lab for the block lying on a horizontal slope (β = 0, front at the
    east end).  On a steep slope the lab dip direction of a near-transversal joint
    flips (its "down" points into the slope): the notation is block-relative."""
    for alpha in (10.0, 45.0, 80.0):
        c, s = Joint((0.0, 0.0), alpha, "E").direction
        down = (-c, -s) if s > 0 else (c, s)  # the descending sense of the line
        assert down[0] < 0 < -down[1]
        cw, sw = Joint((0.0, 0.0), alpha, "W").direction
        down_w = (-cw, -sw) if sw > 0 else (cw, sw)
        assert down_w[0] > 0
        f = BlockFrame.on_slope(0.0, 0.0)
        assert down[0] * f.u_axis[0] + down[1] * f.v_axis[0] > 0  # lab +x: east
        assert down_w[0] * f.u_axis[0] + down_w[1] * f.v_axis[0] < 0


def test_parse_dip_errors():
    assert parse_dip(" 5e ") == (5.0, "E")
    for bad in ("95E", "45N", "E45", ""):
        with pytest.raises(ValueError, match="dip"):
            parse_dip(bad)


def test_block_frame_inverts_place_on_slope():
    rng = np.random.default_rng(3)
    u, v, r = rng.uniform(0, 0.1, 50), rng.uniform(0, 0.05, 50), np.full(50, 1e-3)
    for beta in (40.0, 70.0, 90.0):
        x, y = place_on_slope(u, v, r, beta, 0.02, 1e-3)
        f = BlockFrame.on_slope(beta, 0.02, 1e-3)
        fx, fy = f.to_lab(u, v)
        np.testing.assert_allclose(fx, x, atol=1e-15)
        np.testing.assert_allclose(fy, y, atol=1e-15)
        bu, bv = f.to_block(x, y)
        np.testing.assert_allclose(bu, u, atol=1e-14)
        np.testing.assert_allclose(bv, v, atol=1e-14)


def test_joint_validation():
    with pytest.raises(ValueError, match="dip_deg"):
        Joint((0.0, 0.0), 100.0)
    with pytest.raises(ValueError, match="dip_dir"):
        Joint((0.0, 0.0), 10.0, "N")
    with pytest.raises(ValueError, match="width"):
        Joint((0.0, 0.0), 10.0, width=-1e-3)
    with pytest.raises(ValueError, match="strength"):
        Joint((0.0, 0.0), 10.0, strength=-1.0)
    with pytest.raises(ValueError, match=r"strength = 0.0: must be > 0 \(Pa\); .* strength = None"):
        Joint((0.0, 0.0), 10.0, strength=0.0)
    with pytest.raises(ValueError, match="cohesion = 0"):
        Joint((0.0, 0.0), 10.0, strength=1e6, cohesion=0)
    with pytest.raises(ValueError, match="length"):
        Joint((0.0, 0.0), 10.0, length=0.0)
    with pytest.raises(ValueError, match="cohesion"):
        Joint((0.0, 0.0), 10.0, cohesion=1e6)
    j = Joint((0.0, 0.0), 10.0, strength=2e6)
    assert j.bond_cohesion == 2e6 and j.persistent
    assert Joint((0.0, 0.0), 10.0, strength=2e6, cohesion=1e6).bond_cohesion == 1e6


# ------------------------------------------------------------------ band rule
def test_band_rule_by_hand():
    # a row of disk centres at u = 0, 1, ..., 5 with bonds between neighbours
    u = np.arange(6.0)
    v = np.zeros(6)
    bi, bj = np.arange(5), np.arange(1, 6)
    # band 1.8 <= u <= 2.2: disk 2's centre is inside -> both its bonds are cut
    j = Joint((2.0, 0.0), 0.0, width=0.4)
    assert bonds_crossing(u, v, bi, bj, j).tolist() == [False, True, True, False, False]
    # thin band between centres: only the straddling bond
    j = Joint((2.5, 0.0), 0.0, width=0.2)
    assert bonds_crossing(u, v, bi, bj, j).tolist() == [False, False, True, False, False]
    # zero width = line crossing; a line through a centre cuts both bonds (closed band)
    j = Joint((3.0, 0.0), 0.0, width=0.0)
    assert bonds_crossing(u, v, bi, bj, j).tolist() == [False, False, True, True, False]
    # a longitudinal joint parallel to the row, off it: nothing
    j = Joint((0.0, 0.5), 90.0, width=0.4)
    assert not bonds_crossing(u, v, bi, bj, j).any()
    # a band three spacings wide
    j = Joint((2.5, 0.0), 0.0, width=3.0)
    assert bonds_crossing(u, v, bi, bj, j).tolist() == [True, True, True, True, True]


def _segment_meets_rect_sampled(pa, pb, joint, n=4001):
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = pa[None, :] * (1 - t) + pb[None, :] * t
    c, s = joint.direction
    d = pts - np.array(joint.point)
    a = d @ np.array([c, s])
    o = d @ np.array([-s, c])
    return bool(np.any((np.abs(a) <= joint.length / 2) & (np.abs(o) <= joint.width / 2)))


def test_finite_joint_matches_sampled_segments():
    rng = np.random.default_rng(9)
    m = 400
    x = rng.uniform(-1.0, 1.0, 2 * m)
    y = rng.uniform(-1.0, 1.0, 2 * m)
    bi, bj = np.arange(m), np.arange(m, 2 * m)
    j = Joint((0.1, -0.05), 35.0, "W", width=0.3, length=0.9)
    got = bonds_crossing(x, y, bi, bj, j)
    want = [_segment_meets_rect_sampled(np.array([x[a], y[a]]), np.array([x[b], y[b]]), j)
            for a, b in zip(bi, bj, strict=True)]
    disagree = np.flatnonzero(got != np.array(want))
    # sampling can only miss a tiny corner clip; it never finds a false cut
    assert len(disagree) <= 2 and all(got[k] and not want[k] for k in disagree)
    assert 0.1 * m < got.sum() < 0.9 * m
    # persistent version cuts a superset
    jp = Joint(j.point, j.dip_deg, j.dip_dir, j.width)
    assert np.all(bonds_crossing(x, y, bi, bj, jp) >= got)


def test_crossing_is_frame_independent(zhao_block):
    p, bi, bj = zhao_block["ci"]
    joints = zhao2018_joints("TJ3", ZL, ZH, rng=1)
    f = BlockFrame.on_slope(70.0, 0.002, 0.0)
    x, y = place_on_slope(p.u, p.v, p.r, 70.0, 0.002, 0.0)
    for j in joints[:4]:
        assert np.array_equal(bonds_crossing(p.u, p.v, bi, bj, j),
                              bonds_crossing(x, y, bi, bj, j, frame=f))
    a = apply_joints(p.u, p.v, bi, bj, joints)
    b = apply_joints(x, y, bi, bj, joints, f)
    assert np.array_equal(a.debonded, b.debonded) and a.n_fragments == b.n_fragments


# ------------------------------------------------------------------ named patterns
def test_zhao2018_T_configurations_give_table2_pieces_exactly(zhao_block):
    table = []
    for name, (p, bi, bj) in zhao_block.items():
        for cfg in ("T1", "T2", "T3", "T4", "T5", "T6"):
            res = apply_joints(p.u, p.v, bi, bj, zhao2018_joints(cfg, ZL, ZH), r=p.r)
            assert res.n_fragments == TABLE2[cfg][0], (name, cfg, res)
            assert res.n_pieces >= res.n_fragments  # plus the loose band particles
            table.append((name, cfg, res.n_fragments, res.initial_damage))
    print("\nZhao 2018 T1-T6 (95 x 47.5 mm, 3 mm bands): resolution, config, N, D_ini "
          "[paper N, D_ini]")
    for name, cfg, n, d in table:
        print(f"  {name:4s} {cfg}: N = {n}, D_ini = {d:.3f}   [{TABLE2[cfg][0]}, {TABLE2[cfg][1]}]")


def test_zhao2018_T_initial_damage_is_of_the_papers_order(zhao_block):
    """Report, not fit: D_ini of a transversal band ≈ (w + bond reach) / L; 2D geometry
    makes a longitudinal band cut L/H times more (the paper's 3D T4 cuts half as
    much as T2: its longitudinal plane is twice the transversal one)."""
    p, bi, bj = zhao_block["fine"]
    d = {cfg: apply_joints(p.u, p.v, bi, bj, zhao2018_joints(cfg, ZL, ZH)).initial_damage
         for cfg in ("T1", "T2", "T3", "T4", "T5", "T6")}
    assert d["T1"] == 0.0
    assert 0.5 * TABLE2["T2"][1] < d["T2"] < 2.0 * TABLE2["T2"][1]
    assert 0.5 * TABLE2["T3"][1] < d["T3"] < 2.0 * TABLE2["T3"][1]
    assert d["T3"] == pytest.approx(2 * d["T2"], rel=0.15)
    assert d["T5"] == pytest.approx(2 * d["T4"], rel=0.15)
    assert d["T4"] / d["T2"] == pytest.approx(ZL / ZH, rel=0.2)
    assert d["T6"] == pytest.approx(d["T2"] + d["T4"], rel=0.1)


def test_zhao2018_TJ_sets(zhao_block):
    p, bi, bj = zhao_block["fine"]
    print("\nZhao 2018 TJ1-TJ6 (fine block, spacing 10 w): config, N, D_ini [paper]")
    for cfg in ("TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6"):
        js = zhao2018_joints(cfg, ZL, ZH, rng=np.random.default_rng(4))
        assert js == zhao2018_joints(cfg, ZL, ZH, rng=np.random.default_rng(4))
        assert js != zhao2018_joints(cfg, ZL, ZH, rng=np.random.default_rng(5))
        dips = {f"{j.dip_deg:g}{j.dip_dir}" for j in js}
        assert dips == set(ZHAO2018_CONFIGS[cfg])
        # regular spacing within each set
        for d in ZHAO2018_CONFIGS[cfg]:
            offs = sorted(j.point[0] * j.normal[0] + j.point[1] * j.normal[1] for j in js
                          if f"{j.dip_deg:g}{j.dip_dir}" == d)
            np.testing.assert_allclose(np.diff(offs), 0.03, rtol=1e-9)
        res = apply_joints(p.u, p.v, bi, bj, js, r=p.r)
        print(f"  {cfg}: N = {res.n_fragments}, D_ini = {res.initial_damage:.3f}   "
              f"[{TABLE2[cfg][0]}, {TABLE2[cfg][1]}]")
        assert 0.2 < res.initial_damage < 0.5  # the paper's 0.27-0.44, not fitted
        assert res.n_fragments >= 8
    with pytest.raises(ValueError, match="rng"):
        zhao2018_joints("TJ1", ZL, ZH)
    assert len(zhao2018_joints("tj2", ZL, ZH, rng=0, spacing=0.01)) > len(
        zhao2018_joints("TJ2", ZL, ZH, rng=0))


def test_unknown_configurations_list_the_valid_ones():
    with pytest.raises(ValueError, match="T1, T2, T3, T4, T5, T6, TJ1"):
        zhao2018_joints("T7", ZL, ZH)
    with pytest.raises(ValueError, match="T1, T2, T3, T4, T5, T6"):
        lin2022_joints("TJ1", 0.094, 0.045)
    with pytest.raises(ValueError, match="length"):
        lin2022_joints("T1", -0.094, 0.045)


def test_lin2022_patterns():
    length, height = 0.094, 0.045
    p = dense_block(length, height, 0.25e-3, 1.25e-3, rng=np.random.default_rng(2))
    bi, bj = make_bonds(p.u, p.v, p.r, 0.025e-3)
    want = {"T1": 2, "T2": 1, "T3": 1, "T4": 3, "T5": 1, "T6": 1}
    for cfg, (n_j, strength) in LIN2022_CONFIGS.items():
        js = lin2022_joints(cfg, length, height)
        assert len(js) == n_j and all(j.width == 1.5e-3 and j.persistent for j in js)
        assert [j.line_angle_deg for j in js] == [90.0] * n_j  # across the length
        np.testing.assert_allclose([j.point[0] for j in js],
                                   length * np.arange(1, n_j + 1) / (n_j + 1))
        res = apply_joints(p.u, p.v, bi, bj, js)
        assert res.n_fragments == want[cfg], cfg
        if strength is None:
            assert res.debonded.any() and not res.weakened.any()
        else:
            assert not res.debonded.any() and res.initial_damage == 0.0
            w = res.weakened
            assert w.any() and np.all(res.strength_override[w] == strength)
            assert np.all(res.cohesion_override[w] == strength)
            assert np.all(np.isnan(res.strength_override[~w]))
    assert LIN2022_CONFIGS["T3"][1] == 8.61e6 and LIN2022_CONFIGS["T5"][1] == 4.39e6


def test_random_joint_set_reproducible_and_crossing():
    a = random_joint_set(6, 40.0, ZL, ZH, np.random.default_rng(1), 2e-3, dip_dir="W")
    b = random_joint_set(6, 40.0, ZL, ZH, np.random.default_rng(1), 2e-3, dip_dir="W")
    c = random_joint_set(6, 40.0, ZL, ZH, np.random.default_rng(2), 2e-3, dip_dir="W")
    assert a == b and a != c and len(a) == 6
    assert all(j.line_angle_deg == 130.0 and j.width == 2e-3 for j in a)
    # every persistent line crosses the block: corners on both sides
    corners = np.array([[0, 0], [ZL, 0], [0, ZH], [ZL, ZH]])
    for j in a:
        side = (corners - np.array(j.point)) @ np.array(j.normal)
        assert side.min() < 0 < side.max()
    f = random_joint_set(3, 10.0, ZL, ZH, np.random.default_rng(1), 1e-3, trace_length=0.01,
                         strength=1e6)
    assert all(j.length == 0.01 and not j.persistent and j.strength == 1e6 for j in f)
    assert random_joint_set(0, 10.0, ZL, ZH, np.random.default_rng(1), 1e-3) == []
    with pytest.raises(ValueError, match="n_joints"):
        random_joint_set(-1, 10.0, ZL, ZH, np.random.default_rng(1), 1e-3)
    with pytest.raises(ValueError, match="rng"):
        random_joint_set(2, 10.0, ZL, ZH, 3, 1e-3)


def test_joint_set_regular():
    js = joint_set(90.0, 0.01, 0.1, 0.05, None, 1e-3)  # longitudinal every 10 mm
    assert sorted(round(j.point[1], 6) for j in js) == [0.005, 0.015, 0.025, 0.035, 0.045]
    with pytest.raises(ValueError, match="spacing"):
        joint_set(90.0, 0.0, 0.1, 0.05, None, 1e-3)


# ------------------------------------------------------------------ apply_joints
def test_apply_joints_combination_rules():
    # two chains: 0-1-2-3 (u axis) with a weak joint and a debonding joint
    u = np.array([0.0, 1.0, 2.0, 3.0])
    v = np.zeros(4)
    bi, bj = np.array([0, 1, 2]), np.array([1, 2, 3])
    weak = Joint((1.5, 0.0), 0.0, width=0.1, strength=5e6)
    weaker = Joint((1.5, 0.0), 0.0, width=0.1, strength=2e6, cohesion=1e6)
    cut = Joint((2.5, 0.0), 0.0, width=0.1)
    res = apply_joints(u, v, bi, bj, [weak, cut, weaker], r=np.full(4, 0.5))
    assert res.debonded.tolist() == [False, False, True]
    assert np.isnan(res.strength_override[[0, 2]]).all()
    assert res.strength_override[1] == 2e6 and res.cohesion_override[1] == 1e6
    assert res.joint_of_bond.tolist() == [-1, 0, 1]
    assert res.initial_damage == pytest.approx(1 / 3)
    assert res.n_pieces == 2 and res.labels[0] == res.labels[2] != res.labels[3]
    assert res.piece_particles.tolist() == [3, 1]
    assert res.n_fragments == 0  # fewer than 10 particles each
    assert apply_joints(u, v, bi, bj, [weak, cut], min_particles=1).n_fragments == 2
    # debonding wins over weakening on the same bond
    both = apply_joints(u, v, bi, bj, [weak, Joint((1.5, 0.0), 0.0, width=0.1)])
    assert both.debonded[1] and np.isnan(both.strength_override[1])
    # nominal size: two equal halves -> sqrt(1/2)
    h = apply_joints(u, v, bi, bj, [Joint((1.5, 0.0), 0.0, width=0.1)], r=np.ones(4),
                     min_particles=2)
    assert h.mean_nominal_size == pytest.approx(math.sqrt(0.5))


def test_apply_joints_no_joints_no_bonds_and_errors(zhao_block):
    p, bi, bj = zhao_block["ci"]
    res = apply_joints(p.u, p.v, bi, bj, [], r=p.r)
    assert res.n_pieces == 1 and res.n_fragments == 1 and res.initial_damage == 0.0
    assert res.mean_nominal_size == pytest.approx(1.0)
    empty = np.zeros(0, np.int64)
    res = apply_joints(p.u[:5], p.v[:5], empty, empty, [Joint((0.01, 0.0), 0.0)])
    assert res.n_pieces == 5 and res.initial_damage == 0.0 and res.debonded.size == 0
    with pytest.raises(ValueError, match="indices"):
        apply_joints(p.u[:5], p.v[:5], np.array([0]), np.array([7]), [])
    with pytest.raises(ValueError, match="joints"):
        apply_joints(p.u, p.v, bi, bj, ["T2"])
    with pytest.raises(ValueError, match="min_particles"):
        apply_joints(p.u, p.v, bi, bj, [], min_particles=0)
