"""Damaged and unwritable caches heal: the kernel cache (Numba's files of a generated
kernel) and the validation sweep's run cache (the latter is in ``test_faults.py``).

A truncated Numba cache file once made every later run fail with UnpicklingError until
deleted by hand; now it is moved aside with a warning and the kernel compiled again.  A
cache folder that cannot be written falls back to a temporary one with one warning.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

import dem
from dem.kernel import cache as kcache

from .conftest import one_line, run_cli, tiny, write_toml


def _kernel_copy(tmp_path: Path) -> tuple[Path, Path]:
    """A private kernel cache holding the tiny scene's kernel: (cache folder, module)."""
    scene = dem.load_scene(tiny(**{"run.duration": 0.01}))
    dem.run(scene, progress=False)  # the kernel and its Numba files exist
    _mod, _lay, path = kcache.build_kernel(scene.effect_list(), scene)
    src = Path(path)
    dst = tmp_path / "kernels"
    (dst / "__pycache__").mkdir(parents=True)
    shutil.copy(src, dst / src.name)
    for f in (src.parent / "__pycache__").glob(f"{src.stem}.*"):
        shutil.copy(f, dst / "__pycache__" / f.name)
    return dst, dst / src.name


@pytest.mark.parametrize("how", ["truncated", "empty", "garbage"])
def test_damaged_numba_files_are_moved_aside(tmp_path, warm_kernel, how):
    folder, module = _kernel_copy(tmp_path)
    nbc = sorted((folder / "__pycache__").glob(f"{module.stem}.advance-*.nbc"))
    assert nbc, "the kernel has no Numba cache file to damage"
    data = nbc[0].read_bytes()
    nbc[0].write_bytes({"truncated": data[:200], "empty": b"", "garbage": b"\x80\x05junk"}[how])
    with pytest.warns(RuntimeWarning, match="damaged"):
        moved = kcache.verify_numba_cache(module)
    assert moved and all(p.parent == folder / "damaged" for p in moved)
    assert not list((folder / "__pycache__").glob(f"{module.stem}.advance-*"))
    assert list((folder / "__pycache__").glob(f"{module.stem}.compute_forces-*")), \
        "sound entries of other functions were moved too"


def test_sound_numba_files_stay(tmp_path, warm_kernel):
    import warnings

    folder, module = _kernel_copy(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert kcache.verify_numba_cache(module) == []


@pytest.mark.slow
def test_a_run_after_a_truncated_kernel_cache_recompiles(tmp_path, warm_kernel):
    folder, module = _kernel_copy(tmp_path)
    for f in (folder / "__pycache__").glob(f"{module.stem}.advance-*.nbc"):
        f.write_bytes(f.read_bytes()[:100])
    scene = write_toml(tiny(**{"run.duration": 0.01}), tmp_path / "s.toml")
    env = {"ROCKBOOST_KERNEL_CACHE": str(folder)}
    first = run_cli("dem", "run", str(scene), "--out", str(tmp_path / "a"), "--quiet", env=env,
                    timeout=600)
    assert first.returncode == 0, first.stderr
    assert "damaged" in first.stderr and "UnpicklingError" not in first.stderr.split("damaged")[0]
    second = run_cli("dem", "run", str(scene), "--out", str(tmp_path / "b"), "--quiet",
                     env=env, timeout=600)
    assert second.returncode == 0 and "damaged" not in second.stderr, second.stderr


@pytest.mark.slow
def test_an_unwritable_kernel_cache_falls_back_with_one_warning(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(ro)],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a read-only tmpfs here: {r.stderr.strip()}")
    try:
        scene = write_toml(tiny(**{"run.duration": 0.01}), tmp_path / "s.toml")
        res = run_cli("dem", "run", str(scene), "--out", str(tmp_path / "a"), "--quiet",
                      env={"ROCKBOOST_KERNEL_CACHE": str(ro / "k")}, timeout=600)
    finally:
        subprocess.run(["umount", "-l", str(ro)], check=False)
    assert res.returncode == 0, res.stderr
    assert res.stderr.count("not writable") == 1, res.stderr
    assert one_line([ln for ln in res.stderr.splitlines() if "not writable" in ln][0])
