"""Fault injection in subprocesses: kill -9 and SIGINT mid-run then resume (bit-identical),
damaged files of every kind, two writers, read-only and full output folders, damaged
caches.  Each fault ends in a one-line error with exit status 1 (or 130 for Ctrl-C), never
a traceback, never a lost or silently wrong run.

The fast tier (CI) takes one case of each kind; `-m slow` runs them all.
Read-only and full folders are small tmpfs mounts (root ignores permissions); where
mounting is not permitted those tests are skipped with the reason.
"""

from __future__ import annotations

import contextlib
import json
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.io import OutputError, RunLock, atomic_path
from validation.core import RunSpec
from validation.sweep import dem_runner, sweep

from .conftest import one_line, run_cli, tiny, write_toml

#: a tiny scene of 90 000 steps with a checkpoint every output sample (200 of them)
LONG = tiny(**{"run.duration": 40.0, "run.output_interval": 0.2, "run.max_steps": 10**6})


def _same(a: dem.Result, b: dem.Result) -> None:
    assert a.series.keys() == b.series.keys()
    for k in a.series:
        assert np.array_equal(a.series[k], b.series[k], equal_nan=True), k
    assert len(a.snapshots) == len(b.snapshots)


@pytest.fixture(scope="module")
def long_scene(tmp_path_factory, warm_kernel):
    """(scene file, the uninterrupted result)."""
    path = write_toml(LONG, tmp_path_factory.mktemp("scene") / "long.toml")
    return path, dem.run(dem.load_scene(path), progress=False)


def _start(scene: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "dem", "run", str(scene), "--out", str(out),
                             "--checkpoint-every", "1", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    t0 = time.time()
    while not path.exists():
        assert proc.poll() is None, f"run ended before {path.name}: {proc.communicate()}"
        assert time.time() - t0 < timeout, f"no {path.name} after {timeout} s"
        time.sleep(0.02)


@pytest.mark.parametrize("sig", [pytest.param(signal.SIGKILL, marks=pytest.mark.slow),
                                 signal.SIGINT])
def test_kill_or_ctrl_c_mid_run_then_resume_is_bit_identical(long_scene, tmp_path, sig):
    scene, full = long_scene
    out = tmp_path / "run"
    proc = _start(scene, out)
    _wait_for(out / "checkpoint.npz", proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    if sig == signal.SIGINT:
        assert proc.returncode == 130, err
        assert one_line(err) and f"python -m dem resume {out}" in err, err
    else:
        assert proc.returncode == -signal.SIGKILL
    assert not (out / "result.npz").exists(), "the run finished before the signal"
    res = run_cli("dem", "resume", str(out), "--quiet")
    assert res.returncode == 0, res.stderr
    _same(dem.load_result(out / "result.npz"), full)
    assert not list(out.glob(".*.tmp*")), "temporary files left behind"


def _damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncated":
        path.write_bytes(data[: len(data) // 3])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "flipped":
        b = bytearray(data)
        for k in range(len(b) // 4, len(b) // 4 + 64):
            b[k] ^= 0xFF
        path.write_bytes(bytes(b))


@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory, warm_kernel):
    """A run folder with a checkpoint (stopped after 3 samples) and a finished result."""
    out = tmp_path_factory.mktemp("stopped")
    scene = dem.load_scene(tiny())
    dem.run(scene, out=out, progress=False, checkpoint_every=1, stop_after=3)
    return out


@pytest.mark.parametrize("name, how", [
    ("checkpoint.npz", "truncated"), ("run.json", "flipped"),
    *[pytest.param(n, h, marks=pytest.mark.slow) for n, h in [
        ("checkpoint.npz", "flipped"), ("checkpoint.npz", "empty"), ("run.json", "truncated"),
        ("run.json", "empty")]]])
def test_damaged_files_are_named_in_one_line(stopped_run, tmp_path, name, how):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(stopped_run, out)
    _damage(out / name, how)
    res = run_cli("dem", "resume", str(out), "--quiet")
    if res.returncode == 0:  # a flip that lands in slack bytes: then the resume is sound
        assert how == "flipped"
        assert dem.load_result(out / "result.npz").meta["complete"]
        return
    assert res.returncode == 1, res.stderr
    assert one_line(res.stderr) and name in res.stderr, res.stderr


@pytest.mark.parametrize("how", ["truncated", "flipped", "empty"])
def test_damaged_result_is_named(stopped_run, tmp_path, how):
    """A result.npz damaged after the sweep verified it: its reader names the entry."""
    import shutil

    from validation.sweep import RunRecord, _dem_load

    entry = tmp_path / "entry"
    entry.mkdir()
    shutil.copy(stopped_run / "result.npz", entry / "result.npz")
    _damage(entry / "result.npz", how)
    rec = RunRecord(RunSpec("tiny"), "k", entry, 0.0, True, None, _dem_load)
    try:
        _ = rec.payload
    except RuntimeError as err:
        assert str(entry) in str(err) and "damaged" in str(err) and "\n" not in str(err)
    else:  # a flip in slack bytes leaves a readable result
        assert how == "flipped"


def _tamper(src: Path, dst: Path, change) -> None:
    with np.load(src) as z:
        arrays = {k: z[k] for k in z.files}
    change(arrays)
    np.savez(dst, **arrays)


@pytest.mark.parametrize("what, change", [
    ("10 disks", lambda a: a.update({k: v[:1] for k, v in a.items()
                                     if k.startswith("state/") and v.ndim and v.shape[0] == 3})),
    ("step 1e9", lambda a: a.update(step=np.array(10**9))),
    ("negative step", lambda a: a.update(step=np.array(-5))),
    ("nan position", lambda a: a["state/x"].__setitem__(0, np.nan)),
    ("lost samples", lambda a: a.update({k: v[:1] for k, v in a.items()
                                         if k.startswith("series/")})),
    ("other scene", lambda a: a.update(scene_hash=np.array("0" * 64),
                                       continuation_hash=np.array("0" * 64))),
])
def test_a_checkpoint_is_verified_against_its_scene(stopped_run, tmp_path, what, change):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(stopped_run, out)
    _tamper(stopped_run / "checkpoint.npz", out / "checkpoint.npz", change)
    before = (out / "checkpoint.npz").read_bytes()
    with pytest.raises(OutputError, match="checkpoint.npz") as info:
        dem.run(dem.load_scene(tiny()), out=out, progress=False, resume=True)
    assert "\n" not in str(info.value)
    assert (out / "checkpoint.npz").read_bytes() == before, "the checkpoint was overwritten"


@pytest.mark.slow
def test_a_second_writer_is_refused_and_nothing_is_lost(long_scene, tmp_path):
    scene, full = long_scene
    out = tmp_path / "run"
    with RunLock(out):
        res = run_cli("dem", "run", str(scene), "--out", str(out), "--quiet")
    assert res.returncode == 1 and one_line(res.stderr) and "another run" in res.stderr
    first = _start(scene, out)
    _wait_for(out / "checkpoint.npz", first)
    first.send_signal(signal.SIGSTOP)  # the first writer is surely mid-run while paused
    try:
        second = run_cli("dem", "run", str(scene), "--out", str(out), "--quiet")
    finally:
        first.send_signal(signal.SIGCONT)
    assert second.returncode == 1 and "another run" in second.stderr, second.stderr
    assert first.wait(timeout=240) == 0, first.communicate()
    _same(dem.load_result(out / "result.npz"), full)


def test_temporary_names_differ_between_writers(tmp_path):
    with atomic_path(tmp_path / "x.npz") as a, atomic_path(tmp_path / "x.npz") as b:
        assert a != b and a.suffix == b.suffix == ".npz"
        a.write_bytes(b"1")
        b.write_bytes(b"2")
    assert (tmp_path / "x.npz").read_bytes() in (b"1", b"2")


@pytest.mark.parametrize("args, status, fragment", [
    (["--format", "bogus"], 2, "--format 'bogus'"),
    (["--checkpoint-every", "0"], 2, "--checkpoint-every"),
])
def test_options_are_checked_before_work(long_scene, tmp_path, args, status, fragment):
    scene, _ = long_scene
    t0 = time.time()
    res = run_cli("dem", "run", str(scene), "--out", str(tmp_path / "o"), "--quiet", *args)
    assert res.returncode == status and one_line(res.stderr) and fragment in res.stderr
    assert not (tmp_path / "o" / "run.json").exists()
    assert time.time() - t0 < 60


@pytest.mark.slow
def test_out_naming_a_file_is_refused(long_scene, tmp_path):
    scene, _ = long_scene
    f = tmp_path / "a_file"
    f.write_text("")
    for cmd in (["dem", "run", str(scene), "--out", str(f)],
                ["validation", "--out", str(f), "--case", "multipaper_closedforms_analytic", "--quiet"],
                ["paper_figures", "--out", str(f), "runout_increase"]):
        res = run_cli(*cmd)
        assert res.returncode in (1, 2) and one_line(res.stderr) and str(f) in res.stderr, res


def test_unreachable_scheduler_is_refused_quickly(tmp_path):
    t0 = time.time()
    res = run_cli("validation", "--out", str(tmp_path), "--scheduler", "tcp://127.0.0.1:9",
                  "--case", "multipaper_closedforms_analytic", "--quiet")
    assert res.returncode == 2 and one_line(res.stderr) and "tcp://127.0.0.1:9" in res.stderr
    assert time.time() - t0 < 60


@contextlib.contextmanager
def _tmpfs(where: Path, options: str):
    where.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip() or r.returncode}): "
                    "read-only and full folders are not tested")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)


def test_read_only_output_folder(long_scene, tmp_path):
    scene, _ = long_scene
    with _tmpfs(tmp_path / "ro", "ro,size=1m") as ro:
        res = run_cli("dem", "run", str(scene), "--out", str(ro / "run"), "--quiet")
    assert res.returncode == 1 and one_line(res.stderr) and "not writable" in res.stderr


@pytest.mark.slow
def test_full_disk_keeps_the_last_checkpoint(long_scene, tmp_path):
    scene, full = long_scene
    with _tmpfs(tmp_path / "small", "size=40k") as small:
        out = small / "run"
        res = run_cli("dem", "run", str(scene), "--out", str(out), "--quiet",
                      "--checkpoint-every", "1")
        assert res.returncode == 1 and one_line(res.stderr), res.stderr
        assert "no space left" in res.stderr
        assert not list(out.glob(".*.tmp*")), "temporary files left on the full disk"
        if (out / "checkpoint.npz").exists():  # what was checkpointed resumes once space is back
            import shutil

            room = tmp_path / "room"
            shutil.copytree(out, room)
            assert run_cli("dem", "resume", str(room), "--quiet").returncode == 0
            _same(dem.load_result(room / "result.npz"), full)


def test_damaged_run_cache_entry_heals(tmp_path, warm_kernel):
    spec = RunSpec("free_fall", {"n_steps": 20})
    runner = dem_runner()
    first = sweep([spec], runner, tmp_path, use_dask=False, progress=False)[spec]
    result = next(first.path.glob("result*"))
    _damage(result, "truncated")
    (tmp_path / ".tmp-deadbeef-999999999@nohost-00").mkdir()  # a crashed sweep's folder
    (tmp_path / f".tmp-deadbeef-999999999@{__import__('socket').gethostname()}-01").mkdir()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = sweep([spec], runner, tmp_path, use_dask=False, progress=False)[spec]
    assert again.ok and not again.cached, again.error
    assert any(str(first.path) in str(w.message) and "damaged" in str(w.message)
               for w in caught)
    assert list(tmp_path.glob(".bad-*")), "the bad entry was not kept aside"
    assert again.payload.meta["complete"]
    # the folder of a process of this host that is gone is removed; another host's stays
    assert [p.name for p in tmp_path.glob(".tmp-*")] == [".tmp-deadbeef-999999999@nohost-00"]


def test_meta_records_an_incomplete_run(tmp_path, warm_kernel):
    out = tmp_path / "r"
    res = dem.run(dem.load_scene(tiny()), out=out, progress=False, stop_after=2)
    assert not res.meta["complete"]
    assert json.loads((out / "meta.json").read_text())["complete"] is False
