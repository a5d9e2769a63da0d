"""Each effect's law against a table of forces, torques and energies derived independently.

The tables ``tests/dem/effects/reference/<effect>.json`` are written by
``tests/dem/effects/reference/make_reference.py``, which derives the values with SymPy from the laws
as the effect modules document them (it does not call the DEM).  Each case is a tiny scene,
built here through the public API (:meth:`dem.Scene.from_dict`, :class:`dem.Engine`): the
forces are those of the engine's initial evaluation or, for ``steps = 1``, after one step
(:meth:`dem.Engine.advance`); the energies are the series of one :meth:`dem.Engine.sample`.

Tolerance: ``RTOL = 1e-12`` relative to the largest magnitude of each quantity in the case
(the force components, the torques, each energy).  The reference is exact to 40 digits from
the scene's float64 inputs; what separates the engine from it is float64 rounding, amplified
where a value is a small difference: the overlap δ = R_i + R_j − d (δ/(R_i + R_j) ≥ 0.02 in
every case), the dashpot part F_n − k δ of a force, a contact normal turned by a tangential
speed larger than the normal one.  The largest error over the tables is 5e-14, so 1e-12 leaves
a margin of 20 and still fails on any error in a law (a factor, a sign, a missing or doubled
term changes a value by far more).  A quantity the reference gives as exactly zero must be
exactly zero.  Forces are compared on mobile disks only: a fixed disk does not move whatever
force the kernel adds to it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dem

REF = Path(__file__).resolve().parent / "reference"
RTOL = 1e-12
EFFECTS = ("contact", "friction", "terrain", "bonds", "gravity", "local_damping")


def _cases():
    for effect in EFFECTS:
        doc = json.loads((REF / f"{effect}.json").read_text())
        assert doc["effect"] == effect
        for case in doc["cases"]:
            yield pytest.param(effect, case, id=f"{effect}-{case['name']}")


def _close(what: str, got, want, scale: float) -> str | None:
    got, want = np.atleast_1d(np.asarray(got, float)), np.atleast_1d(np.asarray(want, float))
    err = np.abs(got - want)
    if scale == 0.0:
        bad = bool(np.any(got != 0.0))
    else:
        bad = bool(np.any(err > RTOL * scale))
    if bad:
        return (f"{what}: engine {got.tolist()} vs reference {want.tolist()} "
                f"(largest error {err.max():.3g}, allowed {RTOL * scale:.3g})")
    return None


@pytest.mark.parametrize(("effect", "case"), list(_cases()))
def test_effect_reference(effect, case):
    """Forces, torques and energies of one small scene equal the independent reference."""
    scene = dem.Scene.from_dict(case["scene"])
    assert effect in scene.effects
    eng = dem.Engine(scene)
    if case["steps"]:
        assert eng.advance(case["steps"]) == case["steps"]
    eng.sample()
    ref = case["expected"]
    mob = scene.particles.mobile
    s = eng.state
    fscale = float(np.max(np.abs(np.r_[ref["fx"], ref["fy"]])[np.r_[mob, mob]], initial=0.0))
    tscale = float(np.max(np.abs(np.asarray(ref["tq"]))[mob], initial=0.0))
    problems = [
        _close("fx", s["fx"][mob], np.asarray(ref["fx"])[mob], fscale),
        _close("fy", s["fy"][mob], np.asarray(ref["fy"])[mob], fscale),
        _close("tq", s["tq"][mob], np.asarray(ref["tq"])[mob], tscale),
    ]
    for key in ("elastic", "potential", "dissipated_dashpot_pairs",
                "dissipated_dashpot_terrain", "dissipated_local_damping"):
        if key in eng.series:
            problems.append(_close(key, eng.series[key][-1], ref[key], abs(ref[key])))
        else:
            assert ref[key] == 0.0, f"{key} = {ref[key]} expected but the run has no such series"
    problems = [p for p in problems if p]
    assert not problems, f"{effect} / {case['name']} ({case['about']}):\n" + "\n".join(problems)


def test_tables_cover_the_effects():
    """Every effect listed has cases, and the terrain table has the vertex geometries."""
    names = {effect: {c["name"] for c in json.loads((REF / f"{effect}.json").read_text())["cases"]}
             for effect in EFFECTS}
    assert all(names.values())
    assert {"flat_segment", "convex_vertex", "concave_vertex"} <= names["terrain"]
    assert {"normal", "shear", "bending"} <= names["bonds"]
    assert {"stick", "slip"} <= names["friction"]
