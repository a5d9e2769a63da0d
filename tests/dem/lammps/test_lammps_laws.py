"""Tests of dem.lammps.laws: restitution <-> damping conversions (clamped and unclamped),
checked against an independent integration of the 1D collision, and against LAMMPS itself
(two-disk head-on and disk-wall collisions; skipped without lmp)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dem.lammps import laws
from dem.lammps.runner import find_lmp, run_lammps

E_GRID = np.array([0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0])
ZETA_GRID = np.array([0.0, 1e-4, 0.05, 0.2, 0.5, 0.7071, 0.9, 0.999, 1.0, 1.001, 1.5, 3.0, 10.0])


# ----------------------------------------------------------------- closed forms, inverses


def test_damping_ratio_round_trip_unclamped():
    z = laws.damping_ratio_from_restitution(E_GRID)
    assert np.all((z >= 0) & (z < 1))
    np.testing.assert_allclose(laws.restitution_from_damping_ratio(z), E_GRID, rtol=1e-13)
    assert laws.damping_ratio_from_restitution(1.0) == 0.0
    assert laws.restitution_from_damping_ratio(1.0) == 0.0  # critically damped: no rebound
    assert laws.restitution_from_damping_ratio(2.0) == 0.0


def test_gamma_n_round_trip_and_factor():
    k, m = 1.0e5, np.array([0.5, 1.0, 3.0])
    for e in E_GRID:
        g = laws.gamma_n_from_restitution(e, k, m)
        # gamma_n = c_n / m_eff = 2 zeta sqrt(k / m_eff)
        np.testing.assert_allclose(
            g, laws.damping_coefficient_from_restitution(e, k, m) / m, rtol=1e-14)
        np.testing.assert_allclose(
            g, 2 * laws.damping_ratio_from_restitution(e) * np.sqrt(k / m), rtol=1e-14)
        np.testing.assert_allclose(laws.restitution_from_gamma_n(g, k, m), e, rtol=1e-12)


def test_kink2d_restitutions_pairs_and_walls():
    # in.kink2d: k_n = 1e5, gamma_n = 200, unit masses; pairs m_eff = 1/2, walls m_eff = 1
    m_pair, m_wall = laws.effective_mass(1.0, 1.0), laws.effective_mass(1.0)
    assert (m_pair, m_wall) == (0.5, 1.0)
    assert laws.effective_mass(1.0, np.inf) == 1.0
    assert laws.restitution_from_gamma_n(200.0, 1e5, m_pair) == pytest.approx(0.48640, abs=1e-5)
    assert laws.restitution_from_gamma_n(200.0, 1e5, m_wall) == pytest.approx(0.35092, abs=1e-5)
    assert laws.restitution_from_gamma_n(200.0, 1e5, m_pair, clamp=True) == pytest.approx(
        0.53942, abs=1e-5)
    assert laws.restitution_from_gamma_n(200.0, 1e5, m_wall, clamp=True) == pytest.approx(
        0.43487, abs=1e-5)


def test_clamped_restitution_analytic_equals_ode():
    a = laws.restitution_with_clamp(ZETA_GRID)
    b = laws.restitution_with_clamp(ZETA_GRID, method="ode")
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=0)
    assert laws.restitution_with_clamp(0.0) == 1.0
    assert laws.restitution_with_clamp(1.0) == pytest.approx(math.exp(-2.0), rel=1e-14)
    # continuous through critical damping
    assert laws.restitution_with_clamp(1.0 - 1e-9) == pytest.approx(math.exp(-2.0), rel=1e-7)
    assert laws.restitution_with_clamp(1.0 + 1e-9) == pytest.approx(math.exp(-2.0), rel=1e-7)


def test_clamped_restitution_exceeds_unclamped_and_decreases():
    z = np.linspace(0.01, 0.99, 99)
    clamped = laws.restitution_with_clamp(z)
    free = laws.restitution_from_damping_ratio(z)
    assert np.all(clamped > free)
    assert np.all(np.diff(laws.restitution_with_clamp(np.linspace(0, 20, 400))) < 0)
    # the textbook zeta(e = 0.5) (docs/model.md#damping-from-restitution) with rockboost's clamp
    # rebounds with 0.550, not 0.5
    z05 = laws.damping_ratio_from_restitution(0.5)
    assert laws.restitution_with_clamp(z05) == pytest.approx(0.55028, abs=1e-5)


def test_clamp_keyword_round_trips():
    k, m = 1.0e5, np.array([0.5, 1.0])
    for e in E_GRID:
        g = laws.gamma_n_from_restitution(e, k, m, clamp=True)
        np.testing.assert_allclose(laws.restitution_from_gamma_n(g, k, m, clamp=True), e,
                                   rtol=1e-11)
        assert np.all(g >= laws.gamma_n_from_restitution(e, k, m) - 1e-9)
    # coeff_restitution + limit_damping: hand LAMMPS the unclamped-equivalent restitution
    for e in (0.2, 0.5, 0.9):
        e_lmp = laws.granular_damping_coefficient("coeff_restitution", e, k, clamp=True)
        assert e_lmp < e
        z_lmp = laws.damping_ratio_from_restitution(e_lmp)  # what LAMMPS computes from it
        assert laws.restitution_with_clamp(z_lmp) == pytest.approx(e, rel=1e-11)
    with pytest.raises(ValueError, match=r"restitution must be > exp\(-2\)"):
        laws.granular_damping_coefficient("coeff_restitution", 0.1, k, clamp=True)


def test_agrees_with_rockboost_dem_laws():
    """dem.laws (the engine's clamped law, e = the clamped contact's) vs this module."""
    dl = pytest.importorskip("dem.laws")
    if not all(hasattr(dl, f) for f in ("damping_ratio", "restitution", "contact_time")):
        pytest.skip("dem.laws does not provide damping_ratio/restitution/contact_time")
    for e in (0.05, 0.2, 0.5, 0.9, 1.0):
        assert dl.damping_ratio(e) == pytest.approx(
            laws.damping_ratio_for_clamped_restitution(e), rel=1e-12, abs=1e-15)
        assert dl.contact_time(1e5, 0.5, e) == pytest.approx(
            laws.contact_time(1e5, 0.5, e, clamp=True), rel=1e-12)
    for z in (0.0, 0.1, 0.5, 0.9, 1.0, 2.0, 7.0):
        assert dl.restitution(z) == pytest.approx(laws.restitution_with_clamp(z), rel=1e-12)


def test_damping_ratio_for_clamped_restitution_round_trip():
    z = laws.damping_ratio_for_clamped_restitution(E_GRID)
    np.testing.assert_allclose(laws.restitution_with_clamp(z), E_GRID, rtol=1e-12)
    assert z[E_GRID.tolist().index(1.0)] == 0.0
    # e < exp(-2) needs an overdamped clamped contact
    assert np.all(z[E_GRID < math.exp(-2)] > 1.0)
    assert np.all(z > laws.damping_ratio_from_restitution(E_GRID) - 1e-15)


def test_contact_times():
    k, m = 1.0e5, 0.5
    assert laws.contact_time(k, m, 1.0) == pytest.approx(math.pi * math.sqrt(m / k), rel=1e-14)
    e = 0.5
    c = laws.damping_coefficient_from_restitution(e, k, m)
    assert laws.contact_time(k, m, e) == pytest.approx(
        math.pi / math.sqrt(k / m - (c / (2 * m)) ** 2), rel=1e-14)
    z = laws.damping_ratio_for_clamped_restitution(e)  # clamp=True: e is the clamped law's
    assert laws.contact_time(k, m, e, clamp=True) == pytest.approx(
        2 * math.acos(z) / math.sqrt(1 - z * z) / math.sqrt(k / m), rel=1e-13)
    assert laws.contact_time(k, m, e, clamp=True) < laws.contact_time(k, m, e)
    assert laws.clamped_contact_duration(1.0) == 2.0


def test_vectorised_shapes():
    e = np.full((2, 3), 0.5)
    assert laws.damping_ratio_from_restitution(e).shape == (2, 3)
    assert laws.gamma_n_from_restitution(e, 1e5, np.ones(3)).shape == (2, 3)
    assert laws.restitution_with_clamp(np.full((2, 2), 0.3)).shape == (2, 2)
    assert laws.restitution_with_clamp(np.full((2, 2), 0.3), method="ode").shape == (2, 2)
    assert laws.damping_ratio_for_clamped_restitution(e).shape == (2, 3)
    assert isinstance(laws.restitution_with_clamp(0.3), float)


# ------------------------------------------- an independent 1D two-body collision integral


def _collide(m1: float, m2: float, k: float, c: float, clamp: bool) -> tuple[float, float]:
    """Two bodies approach at unit relative speed; returns (restitution, contact time)."""

    def rhs(_t, y):
        x1, x2, v1, v2 = y
        delta = 1.0 - (x2 - x1)  # radii sum 1
        f = k * delta + c * (v1 - v2)
        if clamp:
            f = max(f, 0.0)
        return [v1, v2, -f / m1, f / m2]

    def end(_t, y):
        x1, x2, v1, v2 = y
        delta = 1.0 - (x2 - x1)
        return k * delta + c * (v1 - v2) if clamp else delta

    end.terminal, end.direction = True, -1
    y0 = [0.0, 1.0, 0.6, -0.4]  # touching, closing at speed 1
    sol = solve_ivp(rhs, (0.0, 1.0), y0, method="DOP853", rtol=1e-12, atol=1e-15,
                    events=end, first_step=1e-7)
    (t_end,) = sol.t_events[0]
    v1, v2 = sol.y_events[0][0][2:]
    return float(v2 - v1), float(t_end)


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.8, 0.95])
@pytest.mark.parametrize(("m1", "m2"), [(1.0, 1.0), (1.0, 3.0), (2.0, np.inf)])
def test_collision_ode_reproduces_predicted_restitution(e, m1, m2):
    k = 1.0e5
    m_eff = laws.effective_mass(m1, None if np.isinf(m2) else m2)
    m2_ = 1e300 if np.isinf(m2) else m2  # the wall as an immovable body
    c = laws.damping_coefficient_from_restitution(e, k, m_eff)
    e_free, t_free = _collide(m1, m2_, k, c, clamp=False)
    assert e_free == pytest.approx(e, abs=1e-6)
    assert t_free == pytest.approx(laws.contact_time(k, m_eff, e), rel=1e-6)
    zeta = laws.damping_ratio_from_restitution(e)
    e_clamp, t_clamp = _collide(m1, m2_, k, c, clamp=True)
    assert e_clamp == pytest.approx(laws.restitution_with_clamp(zeta), abs=1e-6)
    assert t_clamp == pytest.approx(
        laws.clamped_contact_duration(zeta) * math.sqrt(m_eff / k), rel=1e-6)
    # with the clamp-aware dashpot (e is the clamped contact's), the clamped contact gives e
    c_fixed = laws.damping_coefficient_from_restitution(e, k, m_eff, clamp=True)
    e_fixed, t_fixed = _collide(m1, m2_, k, c_fixed, clamp=True)
    assert e_fixed == pytest.approx(e, abs=1e-6)
    assert t_fixed == pytest.approx(laws.contact_time(k, m_eff, e, clamp=True), rel=1e-6)


# ---------------------------------------------------------------- LAMMPS argument strings


def test_tangential_defaults_and_args():
    assert laws.hooke_tangential_defaults(7.0, 200.0) == (2.0, 100.0)
    assert laws.hooke_tangential_defaults(7.0, 200.0, dampflag=0) == (2.0, 0.0)
    assert laws.gran_hooke_args(1e5, 200.0, 0.5) == "100000.0 NULL 200.0 NULL 0.5 1"
    assert (laws.gran_hooke_args(1e5, 1.5, 0.0, kt=3.0, gamma_t=0.25, dampflag=0,
                                 limit_damping=True)
            == "100000.0 3.0 1.5 0.25 0.0 0 limit_damping")


def test_granular_damping_coefficients():
    e, k, m = 0.5, 1e5, 0.5
    assert laws.granular_damping_coefficient("mass_velocity", e, k, m) == pytest.approx(
        laws.gamma_n_from_restitution(e, k, m), rel=1e-15)
    assert laws.granular_damping_coefficient("velocity", e, k, m) == pytest.approx(
        laws.damping_coefficient_from_restitution(e, k, m), rel=1e-15)
    assert laws.granular_damping_coefficient("coeff_restitution", e, k) == 0.5
    s = laws.granular_hooke_pair_coeff(1e5, 0.5, 0.5, effective_mass=0.5, history=False,
                                       limit_damping=False)
    assert s.startswith("hooke 100000.0 192.70") and "linear_nohistory 0.5 0.5" in s
    assert s.endswith("damping mass_velocity")


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: laws.damping_ratio_from_restitution(0.0), r"restitution must be in \(0, 1\]"),
        (lambda: laws.damping_ratio_from_restitution([0.5, 1.5]), r"restitution .*1\.5"),
        (lambda: laws.damping_ratio_from_restitution(float("nan")), "restitution must not be NaN"),
        (lambda: laws.damping_ratio_from_restitution("x"), "restitution must be a real number"),
        (lambda: laws.gamma_n_from_restitution(0.5, -1.0, 1.0), "stiffness must be > 0"),
        (lambda: laws.gamma_n_from_restitution(0.5, 1.0, 0.0), "effective_mass must be > 0"),
        (lambda: laws.restitution_from_gamma_n(-1.0, 1.0, 1.0), "gamma_n must be >= 0"),
        (lambda: laws.restitution_with_clamp(-0.1), "zeta must be >= 0"),
        (lambda: laws.restitution_with_clamp(0.1, method="rk4"), "method must be"),
        (lambda: laws.effective_mass(-1.0, 1.0), "mass_i must be > 0"),
        (lambda: laws.effective_mass(1.0, 0.0), "mass_j must be > 0"),
        (lambda: laws.contact_time(1.0, 1.0, 2.0), "restitution must be in"),
        (lambda: laws.hooke_tangential_defaults(1.0, 1.0, dampflag=2), "dampflag must be 0 or 1"),
        (lambda: laws.gran_hooke_args(1.0, 1.0, 2e4), r"xmu must be in \[0, 1e4\]"),
        (lambda: laws.granular_damping_coefficient("viscoelastic", 0.5, 1.0, 1.0),
         "not a linear dashpot"),
        (lambda: laws.granular_damping_coefficient("mass_velocity", 0.5, 1.0),
         "effective_mass is required"),
        (lambda: laws.granular_damping_coefficient("foo", 0.5, 1.0, 1.0), "damping must be"),
    ],
)
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------------ against LAMMPS

COLLISION_IN = """\
# two disks head-on (ids 1, 2) and one disk onto a wall/gran floor (id 3), no gravity
variable pstyle index gran/hooke
variable lim index 0
dimension 2
atom_style sphere
atom_modify map array
boundary f f p
region box block -5 5 -5 5 -0.5 0.5 units box
create_box 1 box
create_atoms 1 single -0.505 0 0 units box
create_atoms 1 single 0.505 0 0 units box
create_atoms 1 single 3.0 -3.495 0 units box
set type 1 diameter 1.0
set type 1 mass 1.0
velocity all set 0 0 0 units box
set atom 1 vx 0.5
set atom 2 vx -0.5
set atom 3 vy -1.0
comm_modify vel yes
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes
if "${lim} > 0" then "pair_style ${pstyle} ${kn} NULL ${gp} NULL 0.5 1 limit_damping" &
  else "pair_style ${pstyle} ${kn} NULL ${gp} NULL 0.5 1"
pair_coeff * *
if "${lim} > 0" then "fix wf all wall/gran hooke ${kn} NULL ${gw} NULL 0.5 1 limit_damping yplane -4 NULL" &
  else "fix wf all wall/gran hooke ${kn} NULL ${gw} NULL 0.5 1 yplane -4 NULL"
fix integ all nve/sphere disc
fix e2d all enforce2d
timestep ${dt}
run ${nsteps}
variable v1 equal vx[1]
variable v2 equal vx[2]
variable v3 equal vy[3]
print "RESULT $((v_v2-v_v1)/1.0:%.12f) $(v_v3/1.0:%.12f)"
"""


def _lammps_collision(tmp_path, pstyle: str, clamp: bool, e: float,
                      e_is_clamped: bool = False) -> tuple[float, float]:
    k = 1.0e5
    g_pair = laws.gamma_n_from_restitution(e, k, laws.effective_mass(1.0, 1.0),
                                           clamp=e_is_clamped)
    g_wall = laws.gamma_n_from_restitution(e, k, laws.effective_mass(1.0), clamp=e_is_clamped)
    t_c = laws.contact_time(k, 0.5, e)
    dt = t_c / 1000.0
    inp = tmp_path / "in.collide"
    inp.write_text(COLLISION_IN)
    run = run_lammps(
        inp,
        {"pstyle": pstyle, "lim": int(clamp), "kn": k, "gp": float(g_pair),
         "gw": float(g_wall), "dt": dt, "nsteps": int(math.ceil((0.02 + 1.5 * t_c) / dt))},
        cwd=tmp_path, timeout=120,
    )
    line = next(ln for ln in run.log_text.splitlines() if ln.startswith("RESULT "))
    pair, wall = (float(t) for t in line.split()[1:3])
    return pair, wall


@pytest.mark.lammps
@pytest.mark.skipif(find_lmp() is None,
                    reason="LAMMPS binary lmp not found (pip install rockboost[lammps])")
@pytest.mark.parametrize("pstyle", ["gran/hooke", "gran/hooke/history"])
def test_lammps_head_on_restitution(tmp_path, pstyle):
    """LAMMPS gran/hooke with gamma_n from gamma_n_from_restitution(e) rebounds with e.

    Expectation, stated honestly: LAMMPS's default force is *not* clamped (the dashpot
    pulls at the end of the contact), so the unclamped formula applies and the speed
    ratio equals e (measured 0.50034 for e = 0.5 at dt = t_c/1000, LAMMPS 29 Sep 2021; the
    0.07 % offset is the integrator's: LAMMPS evaluates the dashpot with half-step velocities).  With ``limit_damping`` the same gamma_n rebounds with
    restitution_with_clamp(zeta(e)) = 0.5503 (LAMMPS: 0.5505) -- 10 % above e -- which is what rockboost's
    clamped law gives for the textbook zeta (docs/model.md#damping-from-restitution).  Walls use
    m_eff = m (gamma_n computed so). What an export of rockboost's law (e = the clamped contact's,
    dem.laws) must write:
    gamma_n_from_restitution(e, clamp=True) with limit_damping, which rebounds with e.
    """
    e = 0.5
    pair, wall = _lammps_collision(tmp_path, pstyle, clamp=False, e=e)
    assert pair == pytest.approx(e, rel=0.01)
    assert wall == pytest.approx(e, rel=0.01)
    pair_c, wall_c = _lammps_collision(tmp_path, pstyle, clamp=True, e=e)
    e_clamp = laws.restitution_with_clamp(laws.damping_ratio_from_restitution(e))
    assert pair_c == pytest.approx(e_clamp, rel=0.01)
    assert wall_c == pytest.approx(e_clamp, rel=0.01)
    assert pair_c > 1.05 * e
    pair_x, wall_x = _lammps_collision(tmp_path, pstyle, clamp=True, e=e, e_is_clamped=True)
    assert pair_x == pytest.approx(e, rel=0.01)
    assert wall_x == pytest.approx(e, rel=0.01)
