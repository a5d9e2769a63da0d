"""The sweep runner: de-duplication, caching, resuming a killed sweep, dask execution."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from validation.core import RunSpec
from validation.sweep import cache_key, dem_available, execute_one, sweep
from validation.testing import FakeRun, count_calls, fake_runner, fake_scene_hash

SPECS = [RunSpec("fake", {"x": float(i)}) for i in range(6)]


def _sweep(specs, runner, cache, **kw):
    return sweep(specs, runner, cache, use_dask=False, progress=False, **kw)


def test_duplicates_run_once(tmp_path):
    runner = fake_runner(tmp_path / "calls")
    recs = _sweep(SPECS + SPECS[:3], runner, tmp_path / "cache")
    assert len(recs) == 6 and count_calls(tmp_path / "calls") == 6
    assert [recs[s].payload["value"] for s in SPECS] == [float(i * i) for i in range(6)]


def test_cache_skips_finished_runs(tmp_path):
    runner = fake_runner(tmp_path / "calls")
    first = _sweep(SPECS, runner, tmp_path / "cache")
    assert not any(r.cached for r in first.values())
    again = _sweep(SPECS, runner, tmp_path / "cache")
    assert count_calls(tmp_path / "calls") == 6  # nothing re-executed
    assert all(r.cached for r in again.values())
    assert [again[s].payload["value"] for s in SPECS] == [first[s].payload["value"] for s in SPECS]
    assert all(again[s].seconds == pytest.approx(first[s].seconds) for s in SPECS)  # cost kept


def test_code_version_invalidates_cache(tmp_path):
    _sweep(SPECS[:2], fake_runner(tmp_path / "calls"), tmp_path / "cache")
    _sweep(SPECS[:2], fake_runner(tmp_path / "calls", code_version="fake-2"), tmp_path / "cache")
    assert count_calls(tmp_path / "calls") == 4


def test_killed_sweep_resumes_with_only_the_remaining_runs(tmp_path):
    calls, cache = tmp_path / "calls", tmp_path / "cache"
    crashed = _sweep(SPECS, fake_runner(calls, fail_after=2), cache)
    assert sum(r.ok for r in crashed.values()) == 2
    failed = [r for r in crashed.values() if not r.ok]
    assert len(failed) == 4 and all("simulated crash" in r.error for r in failed)
    with pytest.raises(RuntimeError, match="failed"):
        _ = failed[0].payload
    assert not list(cache.glob(".tmp-*"))  # no partial result left behind
    done_before = {s for s, r in crashed.items() if r.ok}
    resumed = _sweep(SPECS, fake_runner(calls), cache)
    assert count_calls(calls) == 6  # 2 + the 4 remaining, none twice
    assert all(r.ok for r in resumed.values())
    assert {s for s, r in resumed.items() if r.cached} == done_before


def test_interrupt_propagates_and_keeps_finished_runs(tmp_path):
    calls, cache = tmp_path / "calls", tmp_path / "cache"

    class Interrupting(FakeRun):
        def __call__(self, scene, overrides):
            if count_calls(self.calls_dir) >= 3:
                raise KeyboardInterrupt
            return super().__call__(scene, overrides)

    from validation.sweep import Runner

    r = Runner(run=Interrupting(str(calls)), scene_hash=fake_scene_hash, code_version="fake-1")
    with pytest.raises(KeyboardInterrupt):
        _sweep(SPECS, r, cache)
    assert len([p for p in cache.iterdir() if not p.name.startswith(".")]) == 3
    assert not list(cache.glob(".tmp-*"))
    _sweep(SPECS, fake_runner(calls), cache)
    assert count_calls(calls) == 6


def test_stale_temporary_directories_are_cleaned(tmp_path):
    cache = tmp_path / "cache"
    stale = cache / ".tmp-deadbeef-0000"
    stale.mkdir(parents=True)
    (stale / "result.pkl").write_bytes(b"partial")
    _sweep(SPECS[:1], fake_runner(tmp_path / "calls"), cache, clean_stale_after_s=0.0)
    assert not stale.exists()


def test_execute_one_commits_atomically(tmp_path):
    r = fake_runner(tmp_path / "calls")
    key = cache_key(fake_scene_hash("fake", {"x": 1.0}), r.code_version)
    info = execute_one(RunSpec("fake", {"x": 1.0}), key, str(tmp_path / "c"), r)
    assert info["cached"] is False and (tmp_path / "c" / key / "meta.json").is_file()
    assert execute_one(RunSpec("fake", {"x": 1.0}), key, str(tmp_path / "c"), r)["cached"] is True


def test_scene_hash_failure_is_a_failed_record(tmp_path):
    from validation.sweep import Runner

    def bad_hash(scene, overrides):
        raise FileNotFoundError(f"no scene {scene!r}")

    r = Runner(run=FakeRun(str(tmp_path / "calls")), scene_hash=bad_hash, code_version="x")
    rec = next(iter(_sweep([RunSpec("nope")], r, tmp_path / "cache").values()))
    assert not rec.ok and "no scene 'nope'" in rec.error


def test_dem_available_reports_missing_api():
    why = dem_available()
    assert why is None or "dem" in why


def test_local_cluster_with_fake_runner(tmp_path):
    pytest.importorskip("distributed")
    calls, cache = tmp_path / "calls", tmp_path / "cache"
    t0 = time.perf_counter()
    recs = sweep(SPECS, fake_runner(calls, sleep_s=0.2), cache, use_dask=True, n_workers=2, progress=False)
    elapsed = time.perf_counter() - t0
    assert all(r.ok and not r.cached for r in recs.values())
    assert 1 <= len({recs[s].payload["pid"] for s in SPECS}) <= 2  # ran in the worker processes
    assert count_calls(calls) == 6
    again = sweep(SPECS, fake_runner(calls), cache, use_dask=True, progress=False)
    assert all(r.cached for r in again.values()) and count_calls(calls) == 6
    assert elapsed < 20.0


def test_the_run_version_ignores_analysis_files_and_the_analysis_version_does_not(
        tmp_path: Path) -> None:
    """dem_code_version hashes what makes a run: an edit in dem/observables or a command
    line keeps the cached runs; an edit in an effect or a scene file makes them anew; the
    analysis sources (observe.py, observables/) are what versions the study's observables."""
    import shutil

    import dem
    from validation.sweep import dem_analysis_sources, dem_code_version

    root = tmp_path / "dem"
    shutil.copytree(Path(dem.__file__).parent, root,
                    ignore=shutil.ignore_patterns("__pycache__"))
    v0 = dem_code_version(root)
    assert v0 == dem_code_version()
    for rel in ("observables/separation.py", "cli.py", "formats/vtk.py", "cost.py"):
        (root / rel).write_text((root / rel).read_text() + "\n# analysis edit\n")
        assert dem_code_version(root) == v0, rel
    names = {p.relative_to(root).as_posix() for p in dem_analysis_sources(root)}
    assert "observables/separation.py" in names and "observe.py" in names
    assert "engine.py" not in names
    for rel in ("effects/contact.py", "scenes/s3_zhao2018.toml", "engine.py"):
        before = dem_code_version(root)
        (root / rel).write_text((root / rel).read_text() + "\n# physics edit\n")
        assert dem_code_version(root) != before, rel
