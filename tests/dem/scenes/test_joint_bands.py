"""Gouge bands (dem.joint_bands): width, porosity, no bonds across, no overlaps."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import dem
from dem.joint_bands import band_area, band_mask, gouge_bands
from dem.joints import Joint, zhao2018_joints
from dem.packing import dense_block

L, H, W = 0.095, 0.0475, 3e-3


@pytest.fixture(scope="module")
def packing():
    return dense_block(L, H, 0.75e-3, 2.25e-3, rng=7)


def test_band_porosity_reaches_the_target_and_block_stays_dense(packing):
    joints = zhao2018_joints("T3", L, H)
    g = gouge_bands(packing.u, packing.v, packing.r, joints, L, H, porosity=0.41)
    assert g.band_porosity == pytest.approx(0.41, abs=1e-9)
    assert g.band_porosity_before < 0.3 and g.block_porosity < 0.25
    assert 0.7 < g.factor < 1.0
    assert g.band_area == pytest.approx(2 * W * H, rel=0.01)
    # only band disks change, each by the same factor
    assert np.allclose(g.radius[~g.in_band], packing.r[~g.in_band])
    assert np.allclose(g.radius[g.in_band], g.factor * packing.r[g.in_band])


def test_band_width_is_the_joint_width(packing):
    j = zhao2018_joints("T2", L, H)[0]
    inb = band_mask(packing.u, packing.v, [j])
    off = np.abs(packing.u[inb] - j.point[0])
    assert off.max() <= 0.5 * W and off.max() > 0.35 * W
    assert band_area([Joint((0.5, 0.5), 30.0, width=0.1)], 1.0, 1.0) == pytest.approx(
        0.1 / np.cos(np.radians(30.0)), rel=0.02)


def test_no_overlaps_beyond_the_packings_tolerance(packing):
    g = gouge_bands(packing.u, packing.v, packing.r, zhao2018_joints("TJ1", L, H, rng=1), L, H)
    pts = np.column_stack([packing.u, packing.v])
    i, j = cKDTree(pts).query_pairs(2 * packing.r.max(), output_type="ndarray").T
    d = np.hypot(*(pts[i] - pts[j]).T)
    ov = g.radius[i] + g.radius[j] - d
    assert ov.max() <= 1e-9 * packing.r.max()
    # every gouge disk is free: a gap to each neighbour
    band_pair = g.in_band[i] | g.in_band[j]
    assert ov[band_pair].max() < -1e-2 * 0.75e-3


def test_scene_gouge_has_no_bonds_across_the_band_and_keeps_dini():
    sc = dem.load_scene("s3_zhao2018", config="T2")
    fr = sc.frames["block"]
    g = fr["gouge"]
    assert g["band_porosity"] == pytest.approx(0.41, abs=1e-9) and g["gouge_disks"] > 5
    old = dem.load_scene("s3_zhao2018", config="T2", gouge_porosity=None)
    assert g["initial_damage"] == pytest.approx(old.frames["block"]["joints"]["initial_damage"],
                                                rel=0.05)
    u = fr["u"]
    b = sc.bonds
    alive = ~b.broken0
    side_i = u[b.i[alive]] < L / 2
    side_j = u[b.j[alive]] < L / 2
    assert not np.any(side_i != side_j), "a live bond crosses the joint"
    inb = np.abs(u - L / 2) <= W / 2
    assert not np.any(inb[b.i[alive]] | inb[b.j[alive]]), "a gouge disk is bonded"


def test_bad_porosity_is_refused(packing):
    with pytest.raises(ValueError, match="porosity"):
        gouge_bands(packing.u, packing.v, packing.r, [], L, H, porosity=1.2)
