"""The 2-thread kernels: Numba regions (``advance_parallel``) and the spin-barrier team
(``advance_team``, :mod:`dem.spin_barrier`).

The team kernel performs the same arithmetic in the same order as the regions kernel,
so the two must agree bit for bit, across neighbour rebuilds, wall-list rebuilds, bond
breaks and errors; both must agree with the serial kernel to rounding.
"""

from __future__ import annotations

import warnings

import numba
import numpy as np
import pytest

import dem
from dem.kernel import MOTION_COLUMNS
from dem.spin_barrier import ARRIVED, BAR_SIZE, barrier, rendezvous

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                reason="needs NUMBA_NUM_THREADS >= 2")

STATE = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq", "acc", "status", "nl_xi", "wl_xi",
         "bst", "ref_c")


def _bonded_without_post():
    """The S2 CI scene without local damping: bonds, friction and walls, no post slot."""
    d = dem.load_scene("s2_zhao2017", slope_deg=70).to_dict()
    del d["effects"]["local_damping"]
    d["run"]["skin"] = 0.25 * float(d["run"].get("skin", 1e-3))
    return dem.load_scene(d)


def _run(scene, steps, threads=1, sync="auto", chunk=None):
    eng = dem.Engine(scene, threads=threads, sync=sync)
    chunk = chunk or steps
    done = 0
    while done < steps:
        done += eng.advance(min(chunk, steps - done))
    return eng


def _same(a, b):
    return [k for k in STATE if not np.array_equal(a.state[k], b.state[k], equal_nan=True)]


@pytest.fixture(scope="module")
def kink():
    # a small skin: many pair- and wall-list rebuilds in a short run
    return dem.load_scene("bench_kink", n_particles=400, run__skin=0.01)


def test_team_is_chosen_and_bit_identical_to_regions(kink):
    team = _run(kink, 1500, threads=2, sync="team", chunk=700)
    regions = _run(kink, 1500, threads=2, sync="regions", chunk=700)
    assert team.sync == "team" and regions.sync == "regions"
    assert team.state["status"][3] >= 5 and team.state["status"][6] >= 2  # rebuilds
    assert _same(team, regions) == []
    assert dem.Engine(kink, threads=2).sync in ("team", "regions")
    assert dem.Engine(kink).sync == "serial"


def test_two_threads_agree_with_serial_to_rounding(kink):
    serial = _run(kink, 300)
    team = _run(kink, 300, threads=2, sync="team")
    for k in ("x", "y", "vx", "vy"):
        scale = np.max(np.abs(serial.state[k]))
        assert np.max(np.abs(team.state[k] - serial.state[k])) <= 1e-9 * scale, k
    assert team.state["status"][3] == serial.state["status"][3]


def test_team_state_arrays_are_columns_of_its_motion_block(kink):
    # the team kernel's threads read and write x ... tq in one (n, 8) block (one row per
    # disk); the engine's arrays of those names are its columns, before and after steps
    team = dem.Engine(kink, threads=2, sync="team")
    block = team._team[3]
    assert block.shape == (kink.n_particles, len(MOTION_COLUMNS))
    for _ in range(2):
        for k, name in enumerate(MOTION_COLUMNS):
            assert np.shares_memory(team.state[name], block), name
            assert np.array_equal(team.state[name], block[:, k]), name
        team.advance(50)
    regions = dem.Engine(kink, threads=2, sync="regions")
    assert all(regions.state[name].flags["C_CONTIGUOUS"] for name in MOTION_COLUMNS)


def test_team_resumes_from_a_checkpoint_bit_identically(kink, tmp_path):
    # restore fills the motion block's columns instead of replacing the arrays: a resumed
    # team run is the uninterrupted one, bit for bit
    whole = dem.Engine(kink, threads=2, sync="team")
    whole.advance(300)
    whole.advance(400)
    first = dem.Engine(kink, threads=2, sync="team")
    first.advance(300)
    path = first.checkpoint(tmp_path / "team.npz")
    resumed = dem.Engine(kink, threads=2, sync="team")
    resumed.restore(path)
    assert all(np.shares_memory(resumed.state[name], resumed._team[3])
               for name in MOTION_COLUMNS)
    resumed.advance(400)
    assert resumed.state["status"][3] > first.state["status"][3]  # rebuilt after resuming
    assert _same(resumed, whole) == []


def test_team_with_bonds_breaking_is_bit_identical_to_regions():
    scene = _bonded_without_post()
    team = _run(scene, 2500, threads=2, sync="team", chunk=1000)
    regions = _run(scene, 2500, threads=2, sync="regions", chunk=1000)
    assert team.sync == "team"
    assert np.count_nonzero(team.state["bst"][:, 3]) > 10  # bonds broke
    assert team.state["status"][3] > 5
    assert _same(team, regions) == []


def test_team_stops_at_the_same_step_on_an_error(kink):
    # a disk's velocity turns NaN between two calls: the next step's kick-drift flags it
    # (one thread writes the status, all leave after that step's forces)
    engines = {}
    for sync in ("team", "regions"):
        eng = dem.Engine(kink, threads=2, sync=sync)
        assert eng.advance(100) == 100
        eng.state["vx"][kink.n_particles - 3] = np.nan
        assert eng.advance(300) == 1
        assert eng.state["status"][0] == 1 and eng.state["status"][2] == kink.n_particles - 3
        engines[sync] = eng
    a, b = engines["team"], engines["regions"]
    assert [k for k in STATE if not np.array_equal(a.state[k], b.state[k], equal_nan=True)] == []


def test_team_records_the_first_floor_contact(kink):
    # the block reaches the floor (step 8462): same step, same momentum
    out = {}
    for sync in ("team", "regions"):
        eng = _run(kink, 9000, threads=2, sync=sync, chunk=4000)
        assert eng.state["status"][4] > 0
        out[sync] = eng
    a, b = out["team"], out["regions"]
    assert a.state["status"][4] == b.state["status"][4]
    assert a.state["acc"][a.layout.acc["first_floor_px"]] != 0.0
    assert _same(a, b) == []


def test_team_falls_back_when_threads_do_not_meet(kink, monkeypatch):
    real = numba.set_num_threads
    ref = _run(kink, 200, threads=2, sync="regions")
    eng = dem.Engine(kink, threads=2, sync="team")
    # one thread runs both team chunks in turn: the first never meets the second
    monkeypatch.setattr(numba, "set_num_threads", lambda k: real(1))
    with pytest.warns(RuntimeWarning, match="did not meet"):
        eng.advance(200)
    real(numba.config.NUMBA_NUM_THREADS)
    assert eng.sync == "regions" and eng.step == 200
    assert _same(eng, ref) == []
    # the regions kernel runs on separate arrays, not on the motion block's columns
    assert all(eng.state[name].flags["C_CONTIGUOUS"] for name in MOTION_COLUMNS)


def test_sync_errors():
    with pytest.raises(ValueError, match="sync = 'spin' is not one of"):
        dem.Engine(dem.load_scene("free_fall"), threads=2, sync="spin")
    # the stress proxy has a post slot: no team kernel
    with pytest.raises(ValueError, match="sync = 'team' is not available.*stress_proxy"):
        dem.Engine(dem.load_scene("s1_kink"), threads=2, sync="team")
    assert dem.Engine(dem.load_scene("s1_kink"), threads=2).sync == "regions"


@numba.njit(parallel=True)
def _team_count(bar, out, reps, nth):
    for c in numba.prange(nth):
        if rendezvous(bar, nth, True):
            gen = 0
            for _ in range(reps):
                out[c] += 1
                gen = barrier(bar, nth, gen)
                # after the barrier every thread sees every thread's count
                if out[(c + 1) % nth] != out[c]:
                    out[c] = -10**9
                gen = barrier(bar, nth, gen)
        else:
            out[c] = -1


def test_spin_barrier_orders_the_threads():
    numba.set_num_threads(2)
    bar = np.zeros(BAR_SIZE, dtype=np.int64)
    out = np.zeros(2, dtype=np.int64)
    _team_count(bar, out, 20000, 2)
    assert out.tolist() == [20000, 20000]
    numba.set_num_threads(1)
    bar[:] = 0
    out[:] = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _team_count(bar, out, 10, 2)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    # run in turn on one thread, the region is abandoned by both iterations
    assert out.tolist() == [-1, -1] and bar[ARRIVED] == -1


def test_run_passes_and_records_the_synchronisation():
    scene = dem.load_scene("bench_kink", n_particles=100, n_steps=60)
    r = dem.run(scene, progress=False, threads=2, sync="regions")
    assert r.meta["threads"] == 2 and r.meta["sync"] == "regions"
    assert dem.run(scene, progress=False).meta["sync"] == "serial"


def test_no_team_without_sched_yield(kink, monkeypatch):
    import os

    monkeypatch.delattr(os, "sched_yield")
    with pytest.raises(ValueError, match="needs a POSIX system"):
        dem.Engine(kink, threads=2, sync="team")
    assert dem.Engine(kink, threads=2).sync == "regions"
