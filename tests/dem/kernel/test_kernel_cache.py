"""The generated-kernel cache: a kernel is reused only while the rockboost modules it
imports are unchanged (Numba's own cache does not look at them)."""

from __future__ import annotations

import hashlib
import importlib.util
from pathlib import Path

import pytest

import dem
from dem.kernel.cache import build_kernel, dependency_stamp


def test_stamp_names_each_imported_module_with_its_source_hash():
    src = ("from dem.neighbours import build_pair_list\n"
           "from dem.effects.base_shaking import shake_state\nimport numpy as np\n")
    stamp = dependency_stamp(src)
    for mod in ("dem.neighbours", "dem.effects.base_shaking"):
        origin = importlib.util.find_spec(mod).origin
        digest = hashlib.sha256(Path(origin).read_bytes()).hexdigest()[:16]
        assert f"# {mod} {digest}" in stamp
    assert "numpy" not in stamp


def test_kernel_file_carries_the_stamp_and_changes_with_it(tmp_path, monkeypatch):
    import dem.kernel.cache as k

    # a private module registry: kernels imported from tmp_path stay out of other tests
    monkeypatch.setattr(k, "_LOADED", {})
    monkeypatch.setenv("ROCKBOOST_KERNEL_CACHE", str(tmp_path))
    scene = dem.load_scene("free_fall")
    _, _, path = build_kernel(scene.effect_list(), scene)
    text = Path(path).read_text()
    assert "# dem.neighbours " in text
    assert Path(path).parent == tmp_path
    # another version of dem.neighbours gives another file name (a fresh compile)
    monkeypatch.setattr(k, "dependency_stamp", lambda src: "\n# dem.neighbours changed\n")
    _, _, path2 = build_kernel(scene.effect_list(), scene)
    assert path2 != path


@pytest.mark.parametrize("threads, sync", [(1, "auto"), (2, "team"), (2, "regions")])
def test_engine_compile_is_the_signature_advance_uses(threads, sync):
    """Engine.compile() compiles the kernel advance() calls, for the types it calls it
    with: stepping afterwards adds no signature (dem.run's run_s is stepping only)."""
    import numba

    from dem.engine import Engine

    if numba.config.NUMBA_NUM_THREADS < threads:
        pytest.skip("needs 2 Numba threads")
    eng = Engine(dem.load_scene("bench_kink", n_particles=200), threads=threads, sync=sync)
    fn = {1: "advance"}.get(threads, "advance_team" if eng.sync == "team" else "advance_parallel")
    eng.compile()
    disp = getattr(eng.mod, fn)
    assert len(disp.signatures) == 1
    eng.advance(50)
    assert eng.step == 50 and len(disp.signatures) == 1
