"""Adding an effect is one new class: a linear drag F = -c v defined here, registered
with ``dem.effects.register_effect``, run without touching the engine, the sampler or
the kernel generator, and checked against v(t) = v0 exp(-c t / m) and the energy
balance."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
import pytest

import dem
from dem.effects import REGISTRY, Effect, Output, Param, accumulated, register_effect
from dem.observe import ObservableError


class LinearDrag(Effect):
    """Viscous drag on every disk, F = -c v (c in kg/s); its work is dissipated."""

    name: ClassVar[str] = "linear_drag"
    params: ClassVar[dict[str, Param]] = {
        "c": Param("kg/s", "drag coefficient c of F = -c v", lo=0.0, lo_open=True),
    }
    particle_fields: ClassVar[tuple[str, ...]] = ("drag_fx", "drag_fy")
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("e_drag", "accumulator", "J", "work of the drag forces", dissipation="damping"),
        Output("dissipated_drag", "series", "J", "energy dissipated by linear drag",
               accumulated("e_drag")),
        Output("drag_force", "snapshot", "N", "drag force magnitude on each disk",
               lambda v, e: np.hypot(v.pf("drag_fx"), v.pf("drag_fy"))),
    )

    def dt_limit(self, scene: Any) -> float:
        # the relaxation time m / c of the lightest disk
        return float(np.min(scene.mass[scene.particles.mobile])) / self.values["c"]

    def code(self, scene: Any) -> dict[str, str]:
        # the work is 1/2 dt v_{n+1/2} . (F_n + F_{n+1}), the previous force kept per disk
        return {"body_i": (
            "fdx = -P_linear_drag_c * vx[i]\n"
            "fdy = -P_linear_drag_c * vy[i]\n"
            "acc[ACC_e_drag] -= 0.5 * dt * (vx[i] * (pf[i, PF_drag_fx] + fdx)\n"
            "                              + vy[i] * (pf[i, PF_drag_fy] + fdy))\n"
            "pf[i, PF_drag_fx] = fdx\npf[i, PF_drag_fy] = fdy\n"
            "fx[i] += fdx\nfy[i] += fdy\n"
        )}


C = 2.0  # kg/s
RHO, R = 1000.0, 0.05  # two disks of radii R and 2R: masses pi R^2 rho (7.85 kg) and 4x that
MASS = np.array([math.pi * R**2 * RHO, 4 * math.pi * R**2 * RHO])
V0SQ = np.array([3.0**2 + 1.0**2, (-1.0) ** 2 + 2.0**2])  # squared initial speeds (m/s)^2


@pytest.fixture(scope="module")
def drag():
    register_effect(LinearDrag)
    yield LinearDrag
    del REGISTRY["linear_drag"]


def scene(dt: float, duration: float = 12.0) -> dem.Scene:
    return dem.load_scene({
        "scene": {"name": "drag", "thickness": 1.0},
        "particles": {"pair": {"generator": "list", "x": [0.0, 100.0], "y": [0.0, 0.0],
                               "radius": [R, 2 * R], "vx": [3.0, -1.0], "vy": [1.0, 2.0],
                               "density": RHO}},
        "effects": {"linear_drag": {"c": C}},
        "run": {"duration": duration, "dt": dt, "output_interval": 0.5,
                "snapshot_interval": 4.0}})


def speed_error(r: dem.Result, sc: dem.Scene) -> float:
    """Largest relative error of the last snapshot's velocities against v0 exp(-c t/m)."""
    snap = r.snapshots[-1]
    t = float(snap["t"])
    p, m = sc.particles, sc.mass
    want = np.concatenate([p.vx * np.exp(-C * t / m), p.vy * np.exp(-C * t / m)])
    got = np.concatenate([snap["vx"], snap["vy"]])
    return float(np.max(np.abs(got / want - 1.0)))


def test_registered_effect_runs_and_matches_the_closed_form(drag):
    sc = scene(2e-3)
    m_min = float(sc.mass.min())
    assert sc.dt_limits() == {"linear_drag": pytest.approx(m_min / C)}
    r1 = dem.run(sc, progress=False)
    sc2 = scene(1e-3)
    r2 = dem.run(sc2, progress=False)
    # the drag uses v_{n+1/2}: each step decays by (1 - h), h = c dt / m, so the relative
    # error after time T is about (c T / m) h / 2 and halves with dt (first order)
    h = C * sc.dt / m_min
    e1, e2 = speed_error(r1, sc), speed_error(r2, sc2)
    assert e1 < C * 12.0 / m_min * h
    assert e1 / e2 == pytest.approx(2.0, rel=0.05)
    # the decay is real: the light disk lost most of its speed
    assert np.hypot(r1.snapshots[-1]["vx"][0], r1.snapshots[-1]["vy"][0]) < 0.1 * math.hypot(3, 1)


def test_declared_outputs_reach_the_result_with_units(drag):
    r = dem.run(scene(2e-3, duration=2.0), progress=False)
    assert r.units["dissipated_drag"] == "J"
    assert r.meta["series_units"]["dissipated_drag"] == "J"
    assert dem.effects.series_info()["dissipated_drag"].effect == "linear_drag"
    # an accumulator marked dissipation="damping" is part of dissipated and its damping part
    np.testing.assert_array_equal(r.series["dissipated"], r.series["dissipated_drag"])
    np.testing.assert_array_equal(r.series["dissipated_damping"], r.series["dissipated_drag"])
    # and it is the kinetic energy lost: sum 1/2 m v0^2 (1 - exp(-2 c T / m))
    t = r.series["t"][-1]
    want = float(np.sum(0.5 * MASS * V0SQ * (1.0 - np.exp(-2.0 * C * t / MASS))))
    h = C * 2e-3 / MASS.min()
    assert r.series["dissipated_drag"][-1] == pytest.approx(want, rel=2.0 * C * t / MASS.min() * h)
    snap = r.snapshots[-1]
    v = np.hypot(snap["vx"], snap["vy"])
    # the stored force is that of the last force evaluation, -c v_{n+1/2}, which the
    # closing half kick reduces by the factor (1 - h/2)
    np.testing.assert_allclose(snap["drag_force"], C * v, rtol=h)


def test_energy_balance_closes(drag):
    r = dem.run(scene(2e-3), progress=False)
    res = r.energy_balance()["residual"]
    # kinetic + dissipated is conserved up to the leapfrog's bounded term
    # dt^2 / (8 m) (F_{n+1}^2 - F_n^2), i.e. below (c dt / m)^2 / 4 of the initial energy
    h = C * 2e-3 / MASS.min()
    assert np.max(np.abs(res)) < h * h / 4
    # and the energy went: the kinetic energy is sum 1/2 m v0^2 exp(-2 c t / m)
    t = r.series["t"][-1]
    want = float(np.sum(0.5 * MASS * V0SQ * np.exp(-2.0 * C * t / MASS)))
    assert r.series["kinetic"][-1] == pytest.approx(want, rel=2.0 * C * t / MASS.min() * h)
    assert r.series["kinetic"][-1] < 0.2 * r.series["kinetic"][0]


def test_absent_plugin_series_names_the_effect(drag):
    r = dem.run(dem.load_scene("free_fall", duration=0.02), progress=False)
    with pytest.raises(ObservableError, match="needs effect 'linear_drag'"):
        r.series["dissipated_drag"]


def test_register_effect_refuses_clashes(drag):
    with pytest.raises(ValueError, match="already registered"):
        register_effect(LinearDrag)

    class Clash(Effect):
        name: ClassVar[str] = "clash"
        outputs: ClassVar[tuple[Output, ...]] = (
            Output("w_ext", "series", "J", "same name as base shaking's", lambda v, e: 0.0),)

    with pytest.raises(ValueError, match="already declared by base_shaking"):
        register_effect(Clash)
    assert "clash" not in REGISTRY
    with pytest.raises(ValueError, match="kind"):
        Output("x", "vector", "m", "", lambda v, e: 0.0)
    with pytest.raises(ValueError, match="dissipation"):
        Output("e", "accumulator", "J", "", dissipation="heat")
