"""Verification of the parallel-bond effect (the bonded DEM): strength, beam bending, rigid
behaviour, energy balance, restart.  Each test states what it checks and why its
tolerance."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem.effects.bonds import BP

R = 0.01  # disk radius (m)
T = 0.01  # disk thickness (m)
RHO = 2650.0
E_B = 1e9  # bond Young's modulus (Pa)
SIGMA_T = 1e6  # tensile strength (Pa)


def _pair(v_pull: float, **bond) -> dem.Scene:
    """Two touching disks; disk 0 fixed, disk 1 kinematic, pulled along +x at v_pull."""
    b = {"young_modulus": E_B, "stiffness_ratio": 2.5, "tensile_strength": SIGMA_T,
         "cohesion": 10 * SIGMA_T}
    b.update(bond)
    return dem.load_scene({
        "scene": {"name": "bond_pair", "thickness": T},
        "particles": {"pair": {"generator": "list", "x": [0.0, 2 * R], "y": [0.0, 0.0],
                               "radius": R, "density": RHO, "vx": [0.0, v_pull],
                               "mobile": False}},
        "effects": {"bonds": b},
        "run": {"duration": 3e-3, "dt": 1e-7, "output_interval": 1e-6},
    })


def test_pair_breaks_at_the_tensile_strength():
    """Pulled apart slowly, a bond breaks when F_n/A reaches sigma_t: the break time
    equals sigma_t A / (k_n v) within 1 % (one step of elongation is 1e-4 of it), and
    the fragmentation energy is the bond's elastic energy (sigma_t A)^2 / (2 k_n)."""
    v = 1e-2
    scene = _pair(v)
    kn = scene.bonds.prm[0, BP["kn"]]
    area = scene.bonds.prm[0, BP["area"]]
    t_pred = SIGMA_T * area / (kn * v)
    res = dem.run(scene, progress=False)
    t, dmg = res.series["t"], res.series["damage"]
    assert dmg[0] == 0.0 and dmg[-1] == 1.0
    t_break = t[np.argmax(dmg > 0)]
    assert t_break == pytest.approx(t_pred, rel=0.01)
    e_pred = (SIGMA_T * area) ** 2 / (2 * kn)
    assert res.series["fragmentation_energy"][-1] == pytest.approx(e_pred, rel=0.01)


def test_pair_under_its_strength_holds():
    """The same pull stopped short of the strength leaves the bond intact."""
    scene = _pair(1e-2)
    kn, area = scene.bonds.prm[0, BP["kn"]], scene.bonds.prm[0, BP["area"]]
    t_pred = SIGMA_T * area / (kn * 1e-2)
    short = dem.load_scene(scene.to_dict(), duration=0.9 * t_pred)
    assert dem.run(short, progress=False).series["damage"][-1] == 0.0


def test_summed_criterion_breaks_in_tension_at_the_same_point():
    """In pure tension the summed criterion F_t/(sigma_t A) >= 1 breaks where PC2004 does."""
    scene = _pair(1e-2, criterion="summed")
    kn, area = scene.bonds.prm[0, BP["kn"]], scene.bonds.prm[0, BP["area"]]
    res = dem.run(scene, progress=False)
    t_break = res.series["t"][np.argmax(res.series["damage"] > 0)]
    assert t_break == pytest.approx(SIGMA_T * area / (kn * 1e-2), rel=0.01)


def _cantilever(n: int) -> dem.Scene:
    """A row of n bonded disks along +x; disks 0 and 1 clamped; gravity bends it."""
    x = 2 * R * np.arange(n)
    return dem.load_scene({
        "scene": {"name": "cantilever", "thickness": T},
        "particles": {"beam": {"generator": "list", "x": x.tolist(), "y": 0.0, "radius": R,
                               "density": RHO, "mobile": [False, False] + [True] * (n - 2)}},
        "effects": {"gravity": {"g": 9.81},
                    "bonds": {"young_modulus": E_B, "stiffness_ratio": 1.0,
                              "tensile_strength": 1e12, "cohesion": 1e12},
                    "local_damping": {"alpha": 0.7}},
        "run": {"duration": 0.5, "dt": "auto", "safety": 0.1, "output_interval": 0.01,
                "snapshot_interval": 0.5},
    })


def test_cantilever_deflects_as_beam_theory():
    """Static tip deflection of a 30-disk cantilever under its own weight vs Euler-
    Bernoulli with EI = E_b (2R)^3 T / 12 (the bond's bending stiffness per length):
    superposed point loads P_k at x_k, delta = sum P_k x_k^2 (3L - x_k) / (6 EI).  The
    chain's shear compliance (k_s = k_n) adds (L/h)^-2-order corrections: a few %."""
    n = 30
    scene = _cantilever(n)
    res = dem.run(scene, progress=False)
    snap = res.snapshots[-1]
    x0 = snap["x"][1]
    xk = snap["x"][2:] - x0
    length = xk[-1]
    ei = E_B * (2 * R) ** 3 * T / 12
    p = scene.mass[2:] * 9.81
    delta = np.sum(p * xk**2 * (3 * length - xk)) / (6 * ei)
    tip = -(snap["y"][-1] - 0.0)
    assert res.series["kinetic"][-1] < 1e-6 * np.sum(p) * delta  # at rest
    assert tip == pytest.approx(delta, rel=0.05)


def test_unbreakable_block_moves_as_a_rigid_body():
    """A bonded block thrown with translation and spin in free space keeps its shape:
    bonded pair distances change by < 1e-6 of a radius (the bonds are stiff and the
    block starts stress-free)."""
    scene = dem.load_scene({
        "scene": {"name": "rigid", "thickness": T},
        "particles": {"block": {"generator": "hex_block", "n_particles": 60, "radius": R,
                                "density": RHO, "on": "free", "origin": [0.0, 0.0],
                                "speed": 2.0, "angle_deg": 30.0}},
        "effects": {"contact": {"stiffness": 1e7, "restitution": 0.5},
                    "bonds": {"young_modulus": 1e10, "stiffness_ratio": 2.5,
                              "tensile_strength": 1e12, "cohesion": 1e12}},
        "run": {"duration": 0.02, "output_interval": 1e-3, "snapshot_interval": 0.02},
    })
    res = dem.run(scene, progress=False)
    i, j = res.bonds["i"], res.bonds["j"]
    s0, s1 = res.snapshots[0], res.snapshots[-1]
    d0 = np.hypot(s0["x"][i] - s0["x"][j], s0["y"][i] - s0["y"][j])
    d1 = np.hypot(s1["x"][i] - s1["x"][j], s1["y"][i] - s1["y"][j])
    assert np.max(np.abs(d1 - d0)) < 1e-6 * R
    elapsed = float(s1["t"] - s0["t"])
    assert s1["x"].mean() - s0["x"].mean() == pytest.approx(2.0 * math.cos(math.radians(30)) * elapsed,
                                                          rel=1e-6)
    assert res.series["damage"][-1] == 0.0


def _breaking_block() -> dem.Scene:
    table = dem.load_scene("s1_kink", n_particles=60).to_dict()
    table["effects"]["bonds"] = {"young_modulus": 5e9, "stiffness_ratio": 2.5,
                                 "tensile_strength": 3e5, "cohesion": 3e5}
    table["effects"]["local_damping"] = {"alpha": 0.05}
    table["run"]["duration"] = 6.0
    return dem.load_scene(table)


def test_energy_balance_with_breaking_bonds_closes():
    """E_0 = E_p + E_k + E_el + E_frag + E_diss within 1 % of E_0 through an impact that
    breaks bonds (dissipation and fragmentation energy accumulated directly)."""
    res = dem.run(_breaking_block(), progress=False)
    assert res.series["damage"][-1] > 0.1
    assert res.series["fragmentation_energy"][-1] > 0.0
    assert np.max(np.abs(res.energy_balance()["residual"])) < 0.01


def test_restart_with_bonds_is_bit_identical(tmp_path):
    """Checkpoint mid-run (bond forces, broken flags and contact history saved), resume:
    every series equals the uninterrupted run exactly."""
    scene = _breaking_block()
    ref = dem.run(scene, progress=False)
    d = tmp_path / "run"
    dem.run(scene, out=d, progress=False, checkpoint_every=100, stop_after=301)
    res = dem.run(scene, out=d, progress=False, resume=True)
    for k, v in ref.series.items():
        assert np.array_equal(v, res.series[k]), k


def test_bond_set_refuses_unsorted_or_malformed_pairs():
    from dem.effects.bonds import BPRM, BondSet

    def make(i, j):
        i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
        return BondSet(i=i, j=j, prm=np.zeros((i.size, len(BPRM))),
                       broken0=np.zeros(i.size, bool))

    assert make([0, 0, 1], [1, 2, 2]).n == 3
    with pytest.raises(ValueError, match=r"bond 1 \(0, 1\) follows \(1, 2\).*sorted by \(i, j\)"):
        make([1, 0], [2, 1])
    with pytest.raises(ValueError, match="without repeats"):
        make([0, 0], [1, 1])
    with pytest.raises(ValueError, match=r"bond 0 joins i = 2 and j = 1; valid: 0 <= i < j"):
        make([2], [1])
    with pytest.raises(ValueError, match="1-D of one length"):
        make([0, 1], [1])
