"""The DEM's contact-law verification ladder (after the LAMMPS granular unit tests).

Each test runs a shipped verification scene (``dem/scenes/*.toml``) or a small dict
scene and compares an observable with its closed form.  Tolerances are the ones the
issue states (1 % restitution and rolling speed, 1e-12 free fall, 1e-3 weight, 1 %
energy balance) unless a comment says why the discretisation needs a different one;
they were *not* widened to make a failing engine pass.

Fast tests run in CI (the whole file takes a few seconds once the kernels are cached);
the ``slow`` ones repeat the checks on finer grids and larger systems.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dem
from dem.tables import SEG

# ----------------------------------------------------------------------------- helpers
R_IMPACT = 0.05  # disk radius of impact_normal / impact_wall (m)


def _impact_normal(e: float, speed: float, safety: float) -> tuple[float, dem.Result, dem.Scene]:
    """Run impact_normal; return (measured restitution, result, scene).

    The striker (group "striker") hits the resting target (group "target") along +x;
    e_measured = (v_target' - v_striker') / v0 from the final group momenta.
    """
    scene = dem.load_scene("impact_normal", restitution=e, speed=speed,
                           duration=0.1 / speed + 0.05, run__safety=safety)
    res = dem.run(scene, progress=False)
    m = scene.mass
    v_s = res.series["px_striker"][-1] / m[0]
    v_t = res.series["px_target"][-1] / m[1]
    return (v_t - v_s) / speed, res, scene


def _wall_start_gap(angle_deg: float) -> float:
    """Initial gap (m) between the impact_wall disk's surface and the floor."""
    a = math.radians(angle_deg)
    return 0.15 + R_IMPACT * (math.sin(a) + math.cos(a)) - R_IMPACT


def _impact_wall(angle_deg: float, speed: float, mu: float, e: float,
                 safety: float = 0.02) -> dict[str, float]:
    """Run impact_wall (disk hits the floor y = 0); return velocities before/after."""
    a = math.radians(angle_deg)
    vx0, vy0 = speed * math.cos(a), speed * math.sin(a)
    duration = _wall_start_gap(angle_deg) / abs(vy0) + 0.05  # impact + ~10 contact times
    scene = dem.load_scene("impact_wall", angle_deg=float(angle_deg), speed=float(speed),
                           friction=float(mu), restitution=float(e), duration=duration,
                           run__safety=safety)
    res = dem.run(scene, progress=False)
    m = float(scene.mass[0])
    last = res.snapshots[-1]
    assert float(res.snapshots[-1]["t"]) == pytest.approx(float(res.series["t"][-1]))
    assert last["y"][0] > R_IMPACT, "the disk must have left the floor before the end"
    return {"m": m, "I": 0.5 * m * R_IMPACT**2, "vx0": vx0, "vy0": vy0,
            "vx": float(res.series["px"][-1]) / m, "vy": float(res.series["py"][-1]) / m,
            "w": float(last["omega"][0]), "ke0": 0.5 * m * speed**2,
            "ke": float(res.series["kinetic"][-1]),
            "dissipated": float(res.series["dissipated"][-1])}


# ------------------------------------------------------------------ normal restitution
# The dashpot force c*ddot jumps to c*v0 when a contact opens, and velocity Verlet sees
# that jump only at whole steps: the rebound speed carries an O(zeta * dt / t_c) phase
# error (measured up to 5 % at the default safety 0.02 for e = 0.1, 0.2 % at safety 0.001),
# so these checks of the *law* use safety = 0.001; each run is still < 0.1 s.
RESTITUTIONS = [0.1, 0.25, 0.5, 0.75, 0.9, 1.0]
SPEEDS = [1.0, 1.037]  # two contact-start phases within a step


@pytest.mark.parametrize("e", RESTITUTIONS)
def test_normal_restitution_disk_disk(e):
    """Head-on disk-disk impact rebounds with the scene's e within 1 %; momentum kept."""
    for v0 in SPEEDS:
        e_meas, res, scene = _impact_normal(e, v0, safety=0.001)
        assert e_meas == pytest.approx(e, rel=0.01), f"v0 = {v0}: measured {e_meas:.5f}"
        px = res.series["px"]
        assert np.allclose(px, px[0], rtol=1e-12, atol=0.0), "momentum not conserved"


@pytest.mark.parametrize("e", RESTITUTIONS)
def test_normal_restitution_disk_terrain(e):
    """A disk dropped straight on the floor (no friction) rebounds with v_y' = -e v_y."""
    for v0 in SPEEDS:
        out = _impact_wall(-90.0, v0, 0.0, e, safety=0.001)
        e_meas = -out["vy"] / out["vy0"]
        assert e_meas == pytest.approx(e, rel=0.01), f"v0 = {v0}: measured {e_meas:.5f}"
        assert abs(out["vx"]) < 1e-12 * v0 and out["w"] == 0.0


def test_dashpot_never_pulls():
    """The normal force is clamped at F_n >= 0 (no attraction at the end of a contact):
    with strong damping (e = 0.1) an unclamped dashpot pulls the disks back at the end of
    the contact.  Clamped, the only force is repulsive, so the relative velocity
    v_target - v_striker never decreases; sampled at every step."""
    scene = dem.load_scene("impact_normal", restitution=0.1, duration=0.15)
    scene = dem.load_scene("impact_normal", restitution=0.1, duration=0.15,
                           run__output_interval=scene.dt)
    res = dem.run(scene, progress=False)
    rel = res.series["px_target"] / scene.mass[1] - res.series["px_striker"] / scene.mass[0]
    assert len(rel) > 2000 and rel[0] == -1.0 and rel[-1] > 0.05
    assert np.all(np.diff(rel) >= -1e-12), "relative velocity decreased: attractive force"


# ----------------------------------------------------------------- oblique impact
# Sliding regime: the contact point slides throughout (for a disk, I = m R^2/2, this needs
# |v_x| > 3 mu (1 + e) |v_y|).  Then J_t = mu J_n and v_x' = v_x - mu (1 + e) |v_y|.
# e here is the *measured* normal restitution (checked above), so that this test checks
# the friction law alone.  With a Cundall-Strack spring the tangential force needs a short
# loading phase before it reaches mu F_n, while the dashpot makes F_n jump to c v_n at
# first touch; the impulse deficit is ~ mu zeta^2 (k_n/k_t) (v_n/v_t) / (1 + e) (2 % for
# e = 0.5 at 30 deg, 9 % for e = 0.25 at 10 deg), so the 1 % check uses weakly damped
# contacts (e >= 0.8: deficit < 0.3 %).  Larger damping is covered by the Coulomb bound.
OBLIQUE = [(-30.0, 2.0, 0.1, 0.9), (-20.0, 3.0, 0.2, 0.8), (-45.0, 1.0, 0.1, 1.0),
           (-15.0, 1.5, 0.15, 0.85), (-60.0, 2.0, 0.05, 1.0)]


@pytest.mark.parametrize(("angle", "speed", "mu", "e"), OBLIQUE)
def test_oblique_impact_sliding(angle, speed, mu, e):
    """v_x' = v_x - mu (1 + e_n) |v_y| within 1 % of the change; spin = -R J_t / I."""
    o = _impact_wall(angle, speed, mu, e)
    assert abs(o["vx0"]) > 3.0 * mu * (1.0 + e) * abs(o["vy0"]), "not the sliding regime"
    e_n = -o["vy"] / o["vy0"]
    dvx_pred = -mu * (1.0 + e_n) * abs(o["vy0"])
    dvx = o["vx"] - o["vx0"]
    assert dvx == pytest.approx(dvx_pred, rel=0.01)
    # the contact point still slides forward after the impact (sliding regime held)
    assert o["vx"] + o["w"] * R_IMPACT > 0.0
    # spin: J_t is the tangential impulse along the kernel's floor tangent t = (-1, 0),
    # J_t = -m dvx, and the torque -R f_t gives d(omega) = -R J_t / I (omega < 0: the
    # disk is spun towards rolling along +x).  Exact up to rounding: one contact, no
    # other torque.
    j_t = -o["m"] * dvx
    assert o["w"] == pytest.approx(-R_IMPACT * j_t / o["I"], rel=1e-9)
    assert o["w"] < 0.0


@pytest.mark.parametrize(("angle", "mu", "e"), [(-10.0, 0.3, 0.25), (-30.0, 0.5, 0.1),
                                                (-60.0, 1.0, 0.5), (-80.0, 0.3, 0.9)])
def test_oblique_impact_coulomb_bound(angle, mu, e):
    """|J_t| <= mu J_n for any impact (sliding, sticking, strongly damped): the Coulomb
    cap holds step by step, so it holds for the impulses to rounding."""
    o = _impact_wall(angle, 2.0, mu, e)
    j_n = o["m"] * (o["vy"] - o["vy0"])
    j_t = -o["m"] * (o["vx"] - o["vx0"])
    assert j_n > 0.0
    assert abs(j_t) <= mu * j_n * (1.0 + 1e-12)


# The largest gain measured over a grid of angles, speeds, mu, e at the default dt is
# 2e-5 of E_k0, for e = 1, mu = 0 (velocity Verlet's phase error at contact entry and
# exit); a friction bug (wrong spring reset or sign) gives gains of order mu (1 + e) v_n/v.
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(angle=st.floats(-85.0, -5.0), speed=st.floats(0.5, 5.0), mu=st.floats(0.0, 1.0),
       e=st.floats(0.05, 1.0))
def test_frictional_impact_never_gains_energy(angle, speed, mu, e):
    """E_k' (translation + rotation) <= E_k, and the accumulated dissipation is >= 0."""
    o = _impact_wall(angle, speed, mu, e)
    assert o["ke"] <= o["ke0"] * (1.0 + 1e-4)
    assert o["dissipated"] >= -1e-9 * o["ke0"]


@pytest.mark.parametrize("e", [0.1, 0.5])
def test_dissipation_accounts_for_the_energy_lost(e):
    """In a normal impact the accumulated dashpot work equals the kinetic energy lost,
    within 0.5 % of E_k0 at the default dt (the Verlet phase error is ~1e-4)."""
    o = _impact_wall(-90.0, 1.0, 0.0, e)
    assert o["ke0"] - o["ke"] == pytest.approx(o["dissipated"], abs=5e-3 * o["ke0"])


# ----------------------------------------------------------------- rolling
@pytest.mark.parametrize(("u0", "mu"), [(3.0, 0.3), (5.0, 0.5)])
def test_sliding_disk_ends_rolling_at_two_thirds(u0, mu):
    """A non-rotating disk sliding at u0 decelerates as u0 - mu g t, rolls from
    t = u0 / (3 mu g) at 2 u0 / 3 (I = m R^2 / 2) and keeps rolling, v = -omega R.
    1 %: the stick oscillation of the tangential spring is 0.3 % of 2 u0/3."""
    scene = dem.load_scene("rolling_disk", speed=u0, friction=mu)
    res = dem.run(scene, progress=False)
    g, R = 9.81, 0.1
    t = np.array([float(s["t"]) for s in res.snapshots])
    v = np.array([s["vx"][0] for s in res.snapshots])
    w = np.array([s["omega"][0] for s in res.snapshots])
    t_roll = u0 / (3.0 * mu * g)
    sliding = (t > 0.01) & (t < 0.9 * t_roll)
    assert np.allclose(v[sliding], u0 - mu * g * t[sliding], rtol=0, atol=0.01 * u0)
    slip = v + w * R
    first_roll = t[np.argmax(np.abs(slip) < 0.01 * u0)]
    assert first_roll == pytest.approx(t_roll, abs=0.02)
    rolling = t > t_roll + 0.1
    assert rolling.sum() > 50
    assert np.all(np.abs(v[rolling] / (2.0 * u0 / 3.0) - 1.0) < 0.01)
    assert np.all(np.abs(slip[rolling]) < 0.01 * v[rolling])
    assert np.all(w[rolling] < 0.0)
    # "keeps rolling": no deceleration once rolling (no rolling resistance in the model)
    assert np.mean(v[t > 0.9]) == pytest.approx(np.mean(v[rolling][:20]), rel=0.002)


# ----------------------------------------------------------------- free fall
def test_free_fall_exact():
    """Velocity Verlet is exact for a constant force: y(t) = y0 - g t^2/2 and
    v_y = -g t to rounding (1e-12 relative)."""
    scene = dem.load_scene("free_fall", run__snapshot_interval=0.01)
    res = dem.run(scene, progress=False)
    g, y0 = 9.81, 10.0
    assert len(res.snapshots) > 40
    for snap in res.snapshots:
        t = float(snap["t"])
        assert abs(snap["y"][0] - (y0 - 0.5 * g * t * t)) <= 1e-12 * y0
        assert abs(snap["vy"][0] + g * t) <= 1e-12 * g * 0.5
        assert snap["x"][0] == 0.0 and snap["vx"][0] == 0.0
    # the sampled series agree: potential m g y, momentum m v_y
    m = float(scene.mass[0])
    t = res.series["t"]
    assert np.allclose(res.series["potential"], m * g * (y0 - 0.5 * g * t**2), rtol=1e-12)
    assert np.allclose(res.series["py"], -m * g * t, rtol=1e-12, atol=1e-12 * m * g)


# ----------------------------------------------------------------- static packing
def _check_settled(scene: dem.Scene, res: dem.Result) -> None:
    weight = float(np.sum(scene.mass) * scene.effects["gravity"].values["g"])
    fy = res.series["terrain_fy"]
    assert abs(fy[-1] / weight - 1.0) < 1e-3, f"terrain_fy / sum(m g) = {fy[-1] / weight}"
    # at rest: kinetic energy negligible against the weight times a radius
    assert res.series["kinetic"][-1] < 1e-5 * weight * 0.05


def test_settled_packing_weighs_its_weight():
    """The terrain carries sum(m g) within 1e-3 once the packing has settled."""
    scene = dem.load_scene("settle_packing")
    res = dem.run(scene, progress=False)
    _check_settled(scene, res)
    assert res.series["kinetic"].max() > 1.0, "the block should have moved first"


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
def test_settled_packing_larger(seed):
    """Same for 200 disks in 20 rows (a pile 1.8 m high: larger, more varied contact
    forces) and other radii draws."""
    scene = dem.load_scene("settle_packing", n_particles=200, seed=seed, duration=5.0,
                           particles__block__aspect=0.6)
    res = dem.run(scene, progress=False)
    _check_settled(scene, res)


# ----------------------------------------------------------------- energy
# Velocity Verlet's energy error is second order in dt.  With contacts the error has
# two parts: the oscillation of the modified energy inside each contact and a kick at
# each contact entry/exit (the force has a kink at delta = 0), both O(dt^2) but with a
# phase that differs run to run; local slopes between neighbouring dt scatter by +-0.3
# (measured 1.4-2.7 for single pairs, 1.8-2.0 for 4-point fits), hence the tolerance
# 2 +- 0.3 on a 4-point fit.  A first-order scheme (symplectic Euler) gives ~1.
def _energy_error(dt: float, duration: float = 1.0) -> float:
    res = dem.run(dem.load_scene("elastic_gas", dt=dt, duration=duration,
                                 run__output_interval=max(0.0005, dt)), progress=False)
    assert np.all(res.series["dissipated"] == 0.0)
    e = res.series["kinetic"] + res.series["elastic"]
    return float(np.max(np.abs(e - e[0])) / e[0])


def test_elastic_gas_energy_converges_at_second_order():
    """max |E(t) - E0| / E0 ~ dt^2 for restitution 1, no friction (fit slope ~2)."""
    tc = dem.load_scene("elastic_gas").dt_critical()
    dts = tc * np.array([0.01, 0.02, 0.04, 0.08])
    errs = np.array([_energy_error(dt) for dt in dts])
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert 1.7 <= slope <= 2.3, f"slope {slope:.3f}, errors {errs}"
    assert np.all(np.diff(errs) > 0), f"error not monotone in dt: {errs}"


def test_elastic_gas_energy_drift_bounded():
    """At the default dt (0.02 t_c) the energy error stays below 1e-3 of E0 over 8 s
    (~20 collisions per disk): the per-collision O(dt^2) kicks add up like a random walk
    (measured 1.3e-4 after 1 s, 5.5e-4 after 8 s), with no systematic growth."""
    res = dem.run(dem.load_scene("elastic_gas", duration=8.0), progress=False)
    e = res.series["kinetic"] + res.series["elastic"]
    err = np.abs(e - e[0]) / e[0]
    assert err.max() < 1e-3, f"max energy error {err.max():.3g}"


@pytest.mark.slow
def test_elastic_gas_convergence_fine():
    """The slope on a finer dt grid (0.0025 .. 0.02 t_c, 0.25 s to keep the runs close)."""
    tc = dem.load_scene("elastic_gas").dt_critical()
    dts = tc * np.array([0.0025, 0.005, 0.01, 0.02])
    errs = np.array([_energy_error(dt, duration=0.25) for dt in dts])
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert 1.7 <= slope <= 2.3, f"slope {slope:.3f}, errors {errs}"


def test_energy_balance_s1():
    """S1 (friction, dashpots, stress proxy): E_p + E_k + E_el + E_diss stays within 1 %
    of E_0 with the dissipation accumulated directly (not by subtraction)."""
    res = dem.run(dem.load_scene("s1_kink"), progress=False)
    bal = res.energy_balance()
    resid = float(np.max(np.abs(bal["residual"])))
    assert resid <= 0.01, f"max |residual| = {resid:.4f}"
    # the balance is not trivial: most of the initial energy is dissipated by the end
    assert res.series["dissipated"][-1] > 0.5 * abs(bal["e0"][0])


@pytest.mark.slow
@pytest.mark.parametrize("beta", [45.0, 70.0, 90.0])
def test_energy_balance_s1_angles(beta):
    """The S1 balance at other slope angles (the steepest gives the hardest impact)."""
    res = dem.run(dem.load_scene("s1_kink", slope_deg=beta), progress=False)
    assert float(np.max(np.abs(res.energy_balance()["residual"]))) <= 0.01


# ----------------------------------------------------------------- restart
def test_restart_bit_identical(tmp_path):
    """An interrupted + resumed run equals the uninterrupted one bit for bit, in a
    scene where the tangential spring history is non-zero at the checkpoint."""
    scene = dem.load_scene("settle_packing", duration=0.5, run__snapshot_interval=0.05)
    ref = dem.run(scene, progress=False)
    out = tmp_path / "run"
    part = dem.run(scene, out=out, progress=False, checkpoint_every=5, stop_after=23)
    assert not part.meta["complete"] and len(part.series["t"]) == 23
    with np.load(out / "checkpoint.npz") as z:
        assert np.count_nonzero(z["state/nl_xi"]) > 0, "no pair history at the checkpoint"
        assert np.count_nonzero(z["state/wl_xi"]) > 0, "no wall history at the checkpoint"
    res = dem.run(scene, out=out, progress=False, resume=True)
    assert res.meta["complete"]
    assert set(res.series) == set(ref.series)
    for k, v in ref.series.items():
        assert np.array_equal(res.series[k], v), f"series {k!r} differs after resume"
    assert len(res.snapshots) == len(ref.snapshots)
    for a, b in zip(ref.snapshots, res.snapshots, strict=True):
        for k in a:
            assert np.array_equal(a[k], b[k]), f"snapshot field {k!r} at t = {a['t']} differs"
    assert res.meta["neighbour_rebuilds"] == ref.meta["neighbour_rebuilds"]


def test_restart_from_a_checkpoint_without_wall_references(tmp_path):
    """Checkpoints written before the wall list had its own reference positions (no
    ``wref_x``, ``wref_y``, ``ref_c``) still resume, and to the same result: the two
    lists were then built together, and the result does not depend on rebuild times."""
    scene = dem.load_scene("settle_packing", duration=0.5)
    ref = dem.run(scene, progress=False)
    out = tmp_path / "run"
    dem.run(scene, out=out, progress=False, checkpoint_every=5, stop_after=23)
    with np.load(out / "checkpoint.npz") as z:
        arrays = {k: z[k] for k in z.files if k.split("/")[-1] not in ("wref_x", "wref_y", "ref_c")}
    assert len(arrays) == len(np.load(out / "checkpoint.npz").files) - 3
    np.savez(out / "checkpoint.npz", **arrays)
    res = dem.run(scene, out=out, progress=False, resume=True)
    for k, v in ref.series.items():
        assert np.array_equal(res.series[k], v), f"series {k!r} differs after resume"


# ----------------------------------------------------------------- absent observables
def test_observable_of_absent_effect_is_refused():
    res = dem.run(dem.load_scene("free_fall"), progress=False)
    with pytest.raises(dem.ObservableError, match="stress_proxy"):
        res.stress_peak_x()
    with pytest.raises(dem.ObservableError, match="stress_proxy"):
        res.series["stress_proxy_max"]
    with pytest.raises(dem.ObservableError, match="terrain"):
        res.momentum_boost()
    with pytest.raises(dem.ObservableError, match="terrain"):
        res.first_floor_contact()


def test_terrain_series_of_absent_terrain_names_the_effect():
    """``series['terrain_fy']`` of a scene without terrain names the missing effect
    (like ``stress_proxy_max``) instead of only listing the available series."""
    res = dem.run(dem.load_scene("free_fall"), progress=False)
    with pytest.raises(dem.ObservableError, match="needs effect 'terrain'"):
        res.series["terrain_fy"]


def test_observable_refused_after_reload(tmp_path):
    res = dem.run(dem.load_scene("free_fall"), out=tmp_path, progress=False)
    loaded = dem.load_result(tmp_path / "result.npz")
    with pytest.raises(dem.ObservableError, match="stress_proxy"):
        loaded.stress_peak_x()
    assert np.array_equal(loaded.series["t"], res.series["t"])


# ----------------------------------------------------------------- guards
def _assert_kept(out: Path, err: Exception) -> None:
    msg = str(err)
    assert "step" in msg and "particle" in msg
    assert (out / "result.npz").is_file() and (out / "meta.json").is_file()
    meta = json.loads((out / "meta.json").read_text())
    assert meta["complete"] is False and meta["error"] == msg
    kept = dem.load_result(out / "result.npz")
    assert len(kept.series["t"]) >= 1


def test_guard_soft_contact_overlap(tmp_path):
    """k_n = 100 N/m at 4 m/s: the disks run into each other -> overlap guard."""
    scene = dem.load_scene("impact_normal", stiffness=1e2, speed=4.0, run__output_interval=0.01)
    with pytest.raises(dem.SimulationError, match=r"step \d+ .*particle \d+.*overlap") as ei:
        dem.run(scene, out=tmp_path, progress=False)
    _assert_kept(tmp_path, ei.value)


def test_large_dt_in_packing_is_refused():
    """dt = 0.6 t_c is below the single-contact limit (2/pi) t_c, but a disk with several
    contacts is stiffer than one contact (and the dashpot lowers the limit): the packing
    would blow up, so the scene's stable limit (Scene.dt_stable) refuses it at load."""
    tc = dem.load_scene("settle_packing").dt_critical()
    with pytest.raises(dem.SceneError, match=r"run\.dt = .* above the stable limit"):
        dem.load_scene("settle_packing", dt=0.6 * tc)


def test_guard_non_finite(tmp_path):
    """A position that overflows to inf stops the run at the step it happens (a disk at
    rest, accelerated by an absurd gravity: its first kick gives 5e307 m/s, its drift
    5e307 m, the next kick an infinite speed)."""
    scene = dem.load_scene({
        "scene": {"name": "overflow"},
        "particles": {"p": {"generator": "list", "x": [0.0], "y": [0.0],
                            "radius": 0.1, "density": 1000.0}},
        "effects": {"gravity": {"g": 1e308}},
        "run": {"duration": 10.0, "dt": 1.0, "output_interval": 1.0}})
    with pytest.raises(dem.SimulationError, match=r"step \d+ .*particle 0.*non-finite") as ei:
        dem.run(scene, out=tmp_path, progress=False)
    _assert_kept(tmp_path, ei.value)


# ----------------------------------------------------------------- scene validation
def _base() -> dict:
    return {
        "scene": {"name": "v", "thickness": 1.0},
        "terrain": {"generator": "polyline", "points": [[-5.0, 0.0], [5.0, 0.0]]},
        "particles": {"a": {"generator": "list", "x": [0.0, 1.0], "y": [0.5, 0.5],
                            "radius": 0.1, "density": 1000.0}},
        "effects": {"gravity": {}, "contact": {"stiffness": 1e5, "restitution": 0.5},
                    "friction": {"mu": 0.3},
                    "terrain": {"stiffness": 1e5, "restitution": 0.5, "friction": 0.2}},
        "run": {"duration": 0.1, "dt": 1e-4, "output_interval": 0.01},
    }


def _with(path: str, value, delete: bool = False) -> dict:
    d = _base()
    keys = path.split(".")
    cur = d
    for k in keys[:-1]:
        cur = cur[k]
    if delete:
        del cur[keys[-1]]
    else:
        cur[keys[-1]] = value
    return d


BAD_SCENES = [
    # (id, table, regex the message must match: key, value, valid range)
    ("unknown run key", _with("run.durtion", 1.0), r"run\.durtion is not a valid key.*duration"),
    ("unknown section", _with("runn", {}), r"runn is not a scene section"),
    ("unknown particle key", _with("particles.a.radious", 0.1),
     r"particles\.a\.radious is not a valid key"),
    ("unknown effect", _with("effects.gravityy", {}),
     r"effects\.gravityy is not a known effect.*gravity"),
    ("unknown effect parameter", _with("effects.contact.stifness", 1.0),
     r"effects\.contact\.stifness is not a parameter.*stiffness"),
    ("missing parameter", _with("effects.contact.stiffness", None, delete=True),
     r"effects\.contact\.stiffness is missing.*\(0, inf\) N/m"),
    ("missing run key", _with("run.duration", None, delete=True), r"run\.duration is missing"),
    ("negative radius", _with("particles.a.radius", -0.1),
     r"particles\.a\.radius = -0\.1 is out of range: valid range \(0, inf\) m"),
    ("zero radius", _with("particles.a.radius", 0.0), r"particles\.a\.radius = 0\.0.*\(0, inf\)"),
    ("restitution 0", _with("effects.contact.restitution", 0.0),
     r"effects\.contact\.restitution = 0\.0 is out of range: valid range \(0, 1\]"),
    ("restitution > 1", _with("effects.contact.restitution", 1.5),
     r"effects\.contact\.restitution = 1\.5 .*\(0, 1\]"),
    ("terrain restitution > 1", _with("effects.terrain.restitution", 1.01),
     r"effects\.terrain\.restitution = 1\.01 .*\(0, 1\]"),
    ("mu < 0", _with("effects.friction.mu", -0.1),
     r"effects\.friction\.mu = -0\.1 is out of range: valid range \[0, inf\)"),
    ("terrain mu < 0", _with("effects.terrain.friction", -0.2),
     r"effects\.terrain\.friction = -0\.2 .*\[0, inf\)"),
    ("non-numeric", _with("effects.contact.stiffness", "stiff"),
     r"effects\.contact\.stiffness = 'stiff': expected a number in \(0, inf\)"),
    ("negative density", _with("particles.a.density", -1.0),
     r"particles\.a\.density = -1\.0 .*\(0, inf\) kg/m\^3"),
    ("dt above stable limit", _with("run.dt", 0.1),
     r"run\.dt = 0\.1 s is above the stable limit .*valid range \(0, [0-9.e-]+\]"),
    ("negative dt", _with("run.dt", -1e-4), r"run\.dt = -0\.0001 is out of range"),
    ("initial overlap", _with("particles.a.x", [0.0, 0.15]),
     r"initial overlap of particles 0 and 1 is 0\.5 x the smaller radius.*"
     r"overlap_tolerance = 0\.01 \(valid range \[0, 1\]\)"),
    ("friction needs contact", _with("effects.contact", None, delete=True),
     r"effects\.friction needs effects\.contact"),
    ("unknown generator", _with("particles.a.generator", "grid"),
     r"particles\.a\.generator = 'grid': valid generators"),
    ("safety above 2/pi", _with("run.safety", 0.7),
     r"run\.safety = 0\.7 is out of range: valid range \(0, 0\.63662\]"),
]


@pytest.mark.parametrize(("table", "pattern"), [b[1:] for b in BAD_SCENES],
                         ids=[b[0] for b in BAD_SCENES])
def test_scene_validation_errors(table, pattern):
    with pytest.raises(dem.SceneError, match=pattern):
        dem.load_scene(table)


def test_base_validation_scene_is_valid():
    """The tables above differ from a valid scene by exactly the one bad entry."""
    scene = dem.load_scene(_base())
    assert scene.n_particles == 2 and set(scene.effects) == {"gravity", "contact", "friction",
                                                            "terrain"}


def test_unknown_override_is_refused():
    with pytest.raises(dem.SceneError, match=r"override spead=1\.0 is not known.*speed"):
        dem.load_scene("impact_normal", spead=1.0)


def test_terrain_part_of_wall_is_segment():
    """The verification scenes' terrain: settle_packing is a floor plus two walls."""
    seg = dem.load_scene("settle_packing").segment_table()
    assert seg.shape[0] == 3
    assert list(seg[:, SEG["tag"]]) == [1.0, 2.0, 2.0]


@pytest.mark.slow
@pytest.mark.parametrize("e", np.round(np.linspace(0.05, 1.0, 20), 4).tolist())
def test_normal_restitution_fine_grid(e):
    """The restitution check on a fine e grid and five contact-start phases."""
    for v0 in (0.5, 0.77, 1.0, 1.9, 3.3):
        e_pair, _res, _scene = _impact_normal(e, v0, safety=0.001)
        assert e_pair == pytest.approx(e, rel=0.01), f"pair, v0 = {v0}: {e_pair:.5f}"
        o = _impact_wall(-90.0, v0, 0.0, e, safety=0.001)
        assert -o["vy"] / o["vy0"] == pytest.approx(e, rel=0.01), f"wall, v0 = {v0}"
