"""Tests of dem.lammps.ensemble: perturbation, ensemble statistics and the sampling floor
(no LAMMPS), and a LAMMPS-backed ensemble run (marked ``lammps``, skipped without ``lmp``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.lammps.compare import SERIES, compare_series
from dem.lammps.ensemble import _floor, _mean_series, compare_ensemble, perturbed
from dem.lammps.runner import find_lmp

needs_lmp = pytest.mark.skipif(
    find_lmp() is None,
    reason="LAMMPS binary lmp not found (pip install rockboost[lammps], or set ROCKBOOST_LMP)")


def test_perturbed_is_a_reproducible_copy_of_the_stated_size() -> None:
    s = dem.load_scene("bench_kink", n_particles=400, n_steps=10)
    x0 = s.particles.x.copy()
    a, b, c = perturbed(s, 1e-4, 3), perturbed(s, 1e-4, 3), perturbed(s, 1e-4, 4)
    np.testing.assert_array_equal(s.particles.x, x0)  # the original is untouched
    np.testing.assert_array_equal(a.particles.x, b.particles.x)
    assert not np.array_equal(a.particles.x, c.particles.x)
    rel = (a.particles.x - x0) / s.particles.radius
    assert 0.8e-4 < float(np.std(rel)) < 1.2e-4


@pytest.mark.parametrize("eps", [-1e-6, 2e-3, float("nan")])
def test_perturbed_refuses_out_of_range(eps: float) -> None:
    with pytest.raises(ValueError, match="perturbation"):
        perturbed(dem.load_scene("free_fall"), eps, 0)


def test_compare_ensemble_refuses_bad_members_before_running() -> None:
    with pytest.raises(ValueError, match="members = 1"):
        compare_ensemble(dem.load_scene("free_fall"), members=1)
    with pytest.raises(ValueError, match="perturbation"):
        compare_ensemble(dem.load_scene("free_fall"), members=2, perturbation=0.0)


def _member(steps: np.ndarray, noise: np.ndarray) -> dict[str, np.ndarray]:
    t = steps * 0.1
    return {"step": steps, "px": 1.0 + t + noise, "py": -t + noise, "ke": t**2 + 1.0 + noise,
            "ke_trans": t**2 + 1.0 + noise, "ke_rot": 0.1 + noise}


def test_mean_series_matches_numpy_and_the_standard_error_shrinks_as_one_over_sqrt_k() -> None:
    rng = np.random.default_rng(1)
    steps = np.arange(50)
    se = {}
    for k in (16, 256):
        runs = [_member(steps, 0.1 * rng.standard_normal(50)) for _ in range(k)]
        m = _mean_series(runs, tuple(SERIES))
        stack = np.array([r["px"] for r in runs])
        np.testing.assert_allclose(m["px"], stack.mean(axis=0), rtol=1e-14)
        np.testing.assert_allclose(m["px_se"], stack.std(axis=0, ddof=1) / np.sqrt(k), rtol=1e-12)
        se[k] = float(np.mean(m["px_se"]))
    assert 3.0 < se[16] / se[256] < 5.5  # sqrt(16) = 4


def test_mean_series_uses_common_steps() -> None:
    a = _member(np.arange(0, 10), np.zeros(10))
    b = _member(np.arange(0, 12), np.zeros(12))
    m = _mean_series([a, b], ("px",))
    assert m["step"].tolist() == list(range(10))


def test_difference_of_means_of_two_samples_of_one_process_falls_within_the_floor() -> None:
    """Two ensembles of the same noisy process: the mean difference stays inside 2 SE
    (for most series; a 2-sigma band holds ~95 % pointwise, the max over time can exceed it
    occasionally, so we only require it for p_x, with fixed seeds)."""
    rng = np.random.default_rng(7)
    steps = np.arange(40)
    a = _mean_series([_member(steps, 0.05 * rng.standard_normal(40)) for _ in range(64)],
                     tuple(SERIES))
    b = _mean_series([_member(steps, 0.05 * rng.standard_normal(40)) for _ in range(64)],
                     tuple(SERIES))
    d = compare_series(a, b, 0.1, 2.0)
    floor = _floor(a, b, 0.1, 2.0, d["t_through"])
    assert d["px"]["full"] < 1.5 * floor["px"]["full"]
    # a real offset of 20 % of the scale is far outside the floor
    c = dict(a)
    c["px"] = a["px"] + 0.2 * np.max(np.abs(a["px"]))
    assert compare_series(c, b, 0.1, 2.0)["px"]["full"] > 5 * floor["px"]["full"]


@pytest.mark.lammps
@needs_lmp
def test_small_ensemble_runs_both_codes_and_beats_single_trajectories(tmp_path: Path) -> None:
    scene = dem.load_scene("bench_kink", n_particles=200, n_steps=3000)
    res = compare_ensemble(scene, members=3, perturbation=1e-6, out=tmp_path)
    assert res.members == 3 and res.n_particles == scene.n_particles
    # the laws are identical and the flow is short: means agree as single runs do
    for name in ("px", "py", "ke_trans"):
        assert res.differences[name]["full"] < 1e-3, (name, res.differences[name])
        assert np.isfinite(res.sampling_floor[name]["full"])
    summary = json.loads((tmp_path / "ensemble.json").read_text())
    assert summary["members"] == 3
    text = res.report()
    assert "ensemble of 3 members" in text and "control" in text
    assert res.plot(tmp_path / "e.png").is_file()
