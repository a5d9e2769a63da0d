"""The run loop: build the kernel, step in compiled chunks, sample, guard, checkpoint.

One chunk of steps (the output interval) runs inside a single compiled call; between
chunks the engine samples the observables, writes snapshots, updates the progress
bar and, if asked, a checkpoint.  A checkpoint holds the complete state — positions,
velocities, forces, neighbour and wall lists *with their contact history*,
accumulators and the samples so far — so that a resumed run is bit-identical to an
uninterrupted one.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects import REGISTRY, outputs, series_units
from dem.effects.base import View
from dem.kernel import (
    CTL_FAILED,
    CTL_SIZE,
    MOTION_COLUMNS,
    ST_CODE,
    ST_FIRST_FLOOR_STEP,
    ST_PART,
    ST_REBUILDS,
    ST_STEP,
    ST_WALL_REBUILDS,
    STATUS_NAN,
    STATUS_OK,
    STATUS_OVERLAP,
    build_kernel,
    uses_pair_list,
)
from dem.neighbours import build_pair_list, build_wall_list, no_pair_list
from dem.observe import Result, new_series
from dem.scene import Scene
from dem.spin_barrier import BAR_SIZE
from dem.stop_rules import check_stop, continuation_hash

STATE_ARRAYS = (
    "x", "y", "vx", "vy", "w", "fx", "fy", "tq", "pf", "nl_start", "nl_j", "nl_xi",
    "ref_x", "ref_y", "ref_t", "wref_x", "wref_y", "ref_c", "wl_start", "wl_seg", "wl_xi",
    "acc", "status", "bst",
)


#: state arrays added after the first checkpoint format, rebuilt from what it holds
_LEGACY_STATE = {
    "wref_x": lambda z: z["state/ref_x"].copy(),
    "wref_y": lambda z: z["state/ref_y"].copy(),
    "ref_c": lambda z: np.zeros(2),
}


class SimulationError(RuntimeError):
    """A run stopped on a guard (NaN/inf, excessive overlap); what was written is kept."""


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (SIGINT) at the end of an output interval; ``checkpoint``
    is the checkpoint written there (``None`` without an output folder)."""

    def __init__(self, message: str, checkpoint: Path | None = None):
        super().__init__(message)
        self.checkpoint = checkpoint


#: state arrays with one row per disk
_PER_DISK = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq", "pf", "ref_x", "ref_y", "wref_x",
             "wref_y")
#: state arrays that must be finite in a checkpoint
_FINITE = ("x", "y", "vx", "vy", "w", "fx", "fy", "tq", "pf", "nl_xi", "wl_xi", "acc")


def versions() -> dict[str, str]:
    """Versions of Python, numpy, numba and rockboost (recorded in every output)."""
    import numba

    try:
        from importlib.metadata import version

        rb = version("rockboost")
    except Exception:  # pragma: no cover - not installed
        rb = "unknown"
    return {"python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "rockboost": rb, "platform": platform.platform()}


def _cores_available() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Engine:
    """Holds the state of one run of a :class:`~dem.scene.Scene`.

    Use :func:`dem.run` for the common case.

    Examples
    --------
    >>> import dem
    >>> eng = Engine(dem.load_scene("free_fall"))
    >>> eng.advance(10)
    10
    >>> eng.step
    10
    """

    #: how threads synchronise (``sync``): see :class:`Engine`
    SYNC_MODES = ("auto", "team", "regions")
    #: ``sync = "auto"`` uses the team kernel up to this many disks
    TEAM_AUTO_MAX_DISKS = 5000

    def __init__(self, scene: Scene, threads: int = 1, sync: str = "auto"):
        """
        Parameters
        ----------
        scene : Scene
            A validated scene.
        threads : int
            Threads for the step (1 = serial kernel), at most ``NUMBA_NUM_THREADS``.
        sync : {"auto", "team", "regions"}
            With ``threads > 1``: ``"regions"`` opens two Numba parallel regions per
            step (``advance_parallel``); ``"team"`` keeps one region open between
            neighbour rebuilds, the threads meeting at spin barriers
            (``advance_team``, :mod:`dem.spin_barrier`): the same arithmetic in the same
            order, so bit-identical results, with less overhead per step — it needs
            ``threads`` cores free (spinning threads on a shared core are slow) and a
            scene without a post slot (local damping, stress proxy). ``"auto"`` picks
            ``"team"`` when the kernel has it, the scene has at most
            :attr:`TEAM_AUTO_MAX_DISKS` disks and the process may use at least
            ``threads`` cores, else ``"regions"`` (with more disks a step is long
            enough that two region starts cost ~2 %, and the regions kernel was as fast
            or faster: ``docs/performance.md``). When the team threads do not meet (they
            are not running concurrently) the engine warns and falls back to
            ``"regions"`` for the rest of the run.
        """
        import numba

        if not isinstance(threads, int) or not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
            raise ValueError(
                f"threads = {threads!r} is out of range: valid range [1, "
                f"{numba.config.NUMBA_NUM_THREADS}] (NUMBA_NUM_THREADS)"
            )
        if sync not in self.SYNC_MODES:
            raise ValueError(f"sync = {sync!r} is not one of {self.SYNC_MODES}")
        self.threads = threads
        self.scene = scene
        self.effect_names = tuple(scene.effects)
        self.mod, self.layout, self.kernel_path = build_kernel(scene.effect_list(), scene)
        p = scene.particles
        n = p.n
        m = scene.mass
        self.r = p.radius.copy()
        self.m = m
        self.inv_m = np.where(p.mobile, 1.0 / m, 0.0)
        self.inv_I = np.where(p.mobile, 2.0 / (m * p.radius**2), 0.0)
        self.mobile = p.mobile.copy()
        self.group = p.group.copy()
        self.seg = scene.segment_table().copy()
        # the kernel's effect-owned arguments (shake table, bond tables and state): from
        # the declared effects, the empty placeholders of the others
        arrays: dict[str, np.ndarray] = {}
        for cls in REGISTRY.values():
            if cls.name not in scene.effects:
                arrays.update(cls.placeholder_arrays())
        for eff in scene.effect_list():
            arrays.update(eff.engine_arrays(scene))
        self.prm = np.zeros(max(len(self.layout.prm), 1))
        for eff in scene.effect_list():
            for key, val in eff.kernel_params(scene).items():
                self.prm[self.layout.prm[f"P_{eff.name}_{key}"]] = val
        self.dt = scene.dt
        self.skin = scene.skin
        st: dict[str, np.ndarray] = {
            "x": p.x.copy(), "y": p.y.copy(), "vx": p.vx.copy(), "vy": p.vy.copy(),
            "w": p.omega.copy(), "fx": np.zeros(n), "fy": np.zeros(n), "tq": np.zeros(n),
            "pf": np.zeros((n, max(len(self.layout.pf), 1))),
            "acc": np.zeros(len(self.layout.acc)),
            "status": np.zeros(8, dtype=np.int64),
            "ref_t": np.zeros(2),
        }
        # a disk with mobile = false is kinematic: forces do not move it (inv_m = inv_I = 0),
        # it keeps its initial velocity (fixed when that is zero)
        st["status"][ST_FIRST_FLOOR_STEP] = -1
        pairs = build_pair_list if uses_pair_list(scene.effect_list()) else no_pair_list
        st["nl_start"], st["nl_j"] = pairs(st["x"], st["y"], self.r, self.skin)
        # contact history: previous dashpot force (N) and, with friction, the tangential
        # spring (m); columns named by the kernel layout
        st["nl_xi"] = np.zeros((st["nl_j"].shape[0], len(self.layout.pair_history)))
        st["wl_start"], st["wl_seg"] = build_wall_list(st["x"], st["y"], self.r, self.skin,
                                                       self.seg)
        st["wl_xi"] = np.zeros((st["wl_seg"].shape[0], len(self.layout.wall_history)))
        # positions at the last pair-list build (and the drift estimate of the skin check,
        # dem.kernel.snippets.REBUILD_SRC) and at the last wall-list build
        st["ref_x"], st["ref_y"] = st["x"].copy(), st["y"].copy()
        st["wref_x"], st["wref_y"] = st["x"].copy(), st["y"].copy()
        st["ref_c"] = np.zeros(2)
        for key in [k for k in arrays if k in STATE_ARRAYS]:
            st[key] = arrays.pop(key)
        #: the effects' kernel arguments that are not state (see Effect.engine_arrays)
        self.arrays = arrays
        self.shake = arrays["shake"]
        self.bnd_i, self.bnd_j, self.bprm = arrays["bnd_i"], arrays["bnd_j"], arrays["bprm"]
        self.n_bonds = int(self.bnd_i.shape[0])
        self.state = st
        # the spin barriers yield by POSIX sched_yield (dem.spin_barrier)
        if sync == "team" and threads > 1 and not hasattr(os, "sched_yield"):
            raise ValueError("sync = 'team' needs a POSIX system (sched_yield); use sync = "
                             "'regions' or 'auto'")
        has_team = hasattr(self.mod, "advance_team") and hasattr(os, "sched_yield")
        if sync == "team" and threads > 1 and not has_team:
            raise ValueError(
                f"sync = 'team' is not available for effects {sorted(self.effect_names)}: "
                "a post slot (local_damping, stress_proxy) needs the total forces between "
                "the force phase and the next kick; use sync = 'regions' or 'auto'")
        #: the synchronisation in use ("serial" with one thread)
        self.sync = ("serial" if threads == 1 else
                     "team" if has_team and (sync == "team" or (
                         sync == "auto" and n <= self.TEAM_AUTO_MAX_DISKS
                         and _cores_available() >= threads)) else "regions")
        if self.sync == "team":
            # the values the threads write each step, one 64-byte row per disk; the state
            # arrays of these names become views of its columns (dem.kernel.layout.MOTION_COLUMNS)
            mb = np.zeros((n, len(MOTION_COLUMNS)))
            for k, name in enumerate(MOTION_COLUMNS):
                mb[:, k] = st[name]
                st[name] = mb[:, k]
            self._team = (np.zeros(BAR_SIZE, dtype=np.int64),
                          np.zeros((2, threads), dtype=np.int64),
                          np.zeros(CTL_SIZE, dtype=np.int64), mb)
        if threads > 1:
            npf = st["pf"].shape[1] if self.layout.pf else 0
            self._buf = (np.zeros((threads, n)), np.zeros((threads, n)), np.zeros((threads, n)),
                         np.zeros((threads, n, npf)), np.zeros((threads, st["acc"].shape[0])))
        self.step = 0
        self.t = 0.0
        # forces at t = 0 (dt = 0: no history increment, no work accumulated)
        self._forces(0.0)
        self.series = new_series(scene.name, self.effect_names)
        self.snapshots: list[dict[str, np.ndarray]] = []

    # ------------------------------------------------------------------ kernel calls
    def _forces(self, dt: float) -> None:
        s = self.state
        self.mod.compute_forces(
            self.r.shape[0], self.step, self.t, dt, s["x"], s["y"], s["vx"], s["vy"], s["w"],
            s["fx"], s["fy"], s["tq"], self.r, self.m, s["pf"], s["nl_start"], s["nl_j"],
            s["nl_xi"], self.seg, s["wl_start"], s["wl_seg"], s["wl_xi"], s["acc"], self.prm,
            s["status"], self.shake, self.scene.run.max_overlap, self.bnd_i, self.bnd_j,
            self.bprm, s["bst"])

    def _advance_args(self, n_steps: int) -> tuple[Any, ...]:
        """The stepping kernels' arguments, in their order (serial ``advance``; the
        parallel kernels take the same plus the thread count and the chunk buffers)."""
        s = self.state
        return (
            n_steps, self.step, self.t, self.dt, s["x"], s["y"], s["vx"], s["vy"], s["w"],
            s["fx"], s["fy"], s["tq"], self.r, self.m, self.inv_m, self.inv_I, self.mobile,
            s["pf"], s["nl_start"], s["nl_j"], s["nl_xi"], s["ref_x"], s["ref_y"], s["ref_t"],
            s["wref_x"], s["wref_y"], s["ref_c"], self.skin, self.seg, s["wl_start"], s["wl_seg"], s["wl_xi"], s["acc"], self.prm,
            s["status"], self.shake, self.scene.run.max_overlap, self.bnd_i, self.bnd_j,
            self.bprm, s["bst"])

    def compile(self) -> None:
        """Compile (or load from Numba's cache) the stepping kernel this engine will call,
        without stepping, so that the time of the first :meth:`advance` is stepping only.

        Examples
        --------
        >>> import dem
        >>> eng = Engine(dem.load_scene("free_fall"))
        >>> eng.compile()
        >>> eng.step
        0
        """
        import numba

        fn, args = self._kernel_call(1)
        fn.compile(tuple(numba.typeof(a) for a in args))

    def _kernel_call(self, n_steps: int) -> tuple[Any, tuple[Any, ...]]:
        """The stepping kernel for this engine's threads and sync mode, and its arguments."""
        args = self._advance_args(n_steps)
        if self.threads == 1:
            return self.mod.advance, args
        tail = (self.threads, *self._buf)
        if self.sync == "team":
            return self.mod.advance_team, (*self._team, *args, *tail)
        return self.mod.advance_parallel, (*args, *tail)

    def advance(self, n_steps: int) -> int:
        """Advance up to ``n_steps`` steps in one compiled call; returns steps done."""
        s = self.state
        if self.threads > 1:
            import numba

            numba.set_num_threads(self.threads)
        fn, args = self._kernel_call(n_steps)
        out = fn(*args)
        if self.threads > 1 and self.sync == "team" and self._team[2][CTL_FAILED]:
            # nothing was changed: the threads did not run concurrently
            warnings.warn(
                f"the {self.threads} team threads did not meet (they are not "
                "running concurrently); continuing with sync = 'regions'",
                RuntimeWarning, stacklevel=2)
            self.sync = "regions"
            for name in MOTION_COLUMNS:  # separate arrays again, as the regions kernel has
                s[name] = s[name].copy()
            fn, args = self._kernel_call(n_steps)
            out = fn(*args)
        (s["nl_start"], s["nl_j"], s["nl_xi"], s["wl_start"], s["wl_seg"], s["wl_xi"]) = out
        done = int(s["status"][5])
        self.step += done
        self.t = self.step * self.dt
        return done

    # ------------------------------------------------------------------ observables
    def view(self) -> View:
        """The state now, as the outputs' value functions read it (:class:`View`).

        Examples
        --------
        >>> import dem
        >>> eng = Engine(dem.load_scene("free_fall"))
        >>> v = eng.view()
        >>> float(v.state["y"][0]), v.counters["first_floor_step"]
        (10.0, -1)
        """
        s = self.state
        st = s["status"]
        return View(
            t=self.t, state=s, layout=self.layout, m=self.m, r=self.r, inv_I=self.inv_I,
            mobile=self.mobile, group=self.group, scene=self.scene, arrays=self.arrays,
            elastic=self._elastic_energy,
            counters={"neighbour_rebuilds": int(st[ST_REBUILDS]),
                      "wall_rebuilds": int(st[ST_WALL_REBUILDS]),
                      "first_floor_step": int(st[ST_FIRST_FLOOR_STEP])})

    def _elastic_energy(self) -> float:
        s = self.state
        return float(self.mod.elastic_energy(
            s["x"], s["y"], self.r, self.m, s["nl_start"], s["nl_j"], s["nl_xi"], self.seg,
            s["wl_start"], s["wl_seg"], s["wl_xi"], self.prm, self.shake, self.t, self.bnd_i,
            self.bnd_j, self.bprm, s["bst"]))

    def sample(self) -> None:
        """Append one sample of every declared series (:func:`dem.effects.series_info`)."""
        v = self.view()
        rec: dict[str, float] = {}
        groups = []
        for out, eff in outputs(self.scene, "series"):
            if out.per_group:
                groups.append((out, eff))
            else:
                rec[out.name] = out.value(v, eff)
        for gname, gid in self.scene.groups.items():
            sel = (self.group == gid) & self.mobile
            for out, eff in groups:
                rec[out.name.replace("<group>", gname)] = out.value(v, eff, sel)
        for k, val in rec.items():
            self.series.setdefault(k, [])
            self.series[k].append(val)  # type: ignore[union-attr]

    def snapshot(self) -> dict[str, np.ndarray]:
        """Per-particle fields now (copies; the declared snapshot outputs)."""
        v = self.view()
        snap: dict[str, np.ndarray] = {}
        for out, eff in outputs(self.scene, "snapshot"):
            val = out.value(v, eff)
            if val is not None:
                snap[out.name] = val
        return snap

    def events(self) -> dict[str, Any]:
        """The declared events of the run so far (entries of the result's ``meta``)."""
        v = self.view()
        ev: dict[str, Any] = {}
        for out, eff in outputs(self.scene, "event"):
            val = out.value(v, eff)
            if val is not None:
                ev[out.name] = val
        return ev

    def check_status(self) -> None:
        st = self.state["status"]
        code = int(st[ST_CODE])
        if code == STATUS_OK:
            return
        step, i = int(st[ST_STEP]), int(st[ST_PART])
        if code == STATUS_NAN:
            cause = ("a non-finite position or velocity; likely cause: dt too large for the "
                     "stiffness (check dt/t_c in `python -m dem info`) or a bad input value")
        elif code == STATUS_OVERLAP:
            cause = (f"an overlap above run.max_overlap = {self.scene.run.max_overlap} x radius; "
                     "likely cause: contact stiffness too low for the impact speed, or dt too large")
        else:  # pragma: no cover
            cause = f"status {code}"
        raise SimulationError(
            f"run of scene {self.scene.name!r} stopped at step {step} (t = {step * self.dt:.6g} s), "
            f"particle {i}: {cause}"
        )

    # ------------------------------------------------------------------ checkpoints
    def checkpoint(self, path: str | Path) -> Path:
        """Write the complete state (with contact history and samples) to ``path``."""
        path = Path(path)
        arrays = {f"state/{k}": v for k, v in self.state.items()}
        arrays.update({f"series/{k}": np.asarray(v) for k, v in self.series.items()})
        for i, snap in enumerate(self.snapshots):
            for k, v in snap.items():
                arrays[f"snap{i:06d}/{k}"] = np.asarray(v)
        arrays["step"] = np.array(self.step)
        arrays["scene_json"] = np.array(json.dumps(self.scene.to_dict(), default=str))
        arrays["scene_hash"] = np.array(self.scene.content_hash())
        arrays["continuation_hash"] = np.array(continuation_hash(self.scene))
        from dem.io import atomic_path

        with atomic_path(path) as tmp:  # a name of this process's own: writers never share it
            np.savez(tmp, **arrays)
        return path

    def restore(self, path: str | Path, *, of_run: bool = False) -> None:
        """Load a checkpoint written by :meth:`checkpoint` for the same scene.

        The checkpoint is verified first: readable, of this scene (content hash), its
        arrays sized for the scene's disks and bonds, finite, its step in
        ``[0, scene.n_steps]`` and (``of_run``: a checkpoint :func:`run` wrote) its samples
        as many as that step implies; otherwise
        :class:`~dem.io.OutputError` names the file and what is wrong, and nothing of the
        engine's state is changed.
        """
        import zipfile

        from dem.io import OutputError

        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
            raise OutputError(f"{path}: damaged checkpoint ({type(err).__name__}: {err}); "
                              "delete it to start the run afresh") from None
        problem = self._checkpoint_problem(data, of_run)
        if problem:
            raise OutputError(f"{path}: {problem}; delete it to start the run afresh")
        self._restore_arrays(path, data)

    def _checkpoint_problem(self, z: dict[str, np.ndarray], of_run: bool) -> str | None:
        """What makes the checkpoint ``z`` unusable for this engine, or ``None``."""
        for key in ("step", "scene_hash", "state/x", *(("series/t",) if of_run else ())):
            if key not in z:
                return f"not a complete checkpoint (no {key!r})"
        if (str(z["scene_hash"]) != self.scene.content_hash()  # nor a run it may continue
                and str(z.get("continuation_hash", "")) != continuation_hash(self.scene)):
            return "it belongs to a different scene (content hash differs)"
        n = self.r.shape[0]
        for k in STATE_ARRAYS:
            a = z.get(f"state/{k}")
            if a is None:
                continue
            if k in _PER_DISK and (a.ndim < 1 or a.shape[0] != n):
                return f"state array {k!r} has {a.shape[0] if a.ndim else 0} rows, the scene {n} disks"
            if k in ("nl_start", "wl_start") and a.shape != (n + 1,):
                return f"state array {k!r} has shape {a.shape}, expected ({n + 1},)"
            if k in ("acc", "status", "bst", "pf") and a.shape[1:] != self.state[k].shape[1:]:
                return f"state array {k!r} has shape {a.shape}, expected {self.state[k].shape}"
            if k in ("acc", "status", "bst") and a.shape != self.state[k].shape:
                return f"state array {k!r} has shape {a.shape}, expected {self.state[k].shape}"
            if k in _FINITE and a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                return f"state array {k!r} holds non-finite values"
        nl_s, wl_s = z.get("state/nl_start"), z.get("state/wl_start")
        for start, j, xi in ((nl_s, "nl_j", "nl_xi"), (wl_s, "wl_seg", "wl_xi")):
            if start is None or f"state/{j}" not in z:
                continue
            m = z[f"state/{j}"].shape[0]
            if int(start[-1]) > m or np.any(np.diff(start) < 0) or z[f"state/{xi}"].shape[0] != m:
                return f"neighbour list {j!r} does not match its index"
        step = z["step"]
        if step.shape != () or step.dtype.kind not in "iu":
            return f"step = {step!r} is not an integer"
        step_i = int(step)
        total = self.scene.n_steps
        if not 0 <= step_i <= total:
            return f"step = {step_i} is outside the run's [0, {total}] steps"
        per = max(1, int(round(self.scene.run.output_interval / self.scene.dt)))
        lens = {k: z[k].shape[0] if z[k].ndim else -1 for k in z if k.startswith("series/")}
        want = 1 + -(-step_i // per)
        if of_run and (lens["series/t"] != want or any(v != want for v in lens.values())):
            return (f"its series hold {lens['series/t']} samples, step {step_i} implies {want}")
        return None

    def _restore_arrays(self, path: Path, z: dict[str, np.ndarray]) -> None:
        """Set the engine's state from the verified checkpoint arrays ``z``."""
        for k in STATE_ARRAYS:
            if f"state/{k}" in z and k in MOTION_COLUMNS and self.sync == "team":
                # a column of the team kernel's motion block: filled, not replaced
                self.state[k][...] = z[f"state/{k}"]
            elif f"state/{k}" in z:
                self.state[k] = z[f"state/{k}"].copy()
            elif k in _LEGACY_STATE:
                # written before the wall list had its own reference positions: both
                # lists were then built together, so the wall reference is the pair one
                self.state[k] = _LEGACY_STATE[k](z)
            else:
                from dem.io import OutputError

                raise OutputError(f"{path}: checkpoint lacks state array {k!r}")
        self.step = int(z["step"])
        self.t = self.step * self.dt
        self.series = new_series(self.scene.name, self.effect_names)
        snaps: dict[str, dict[str, np.ndarray]] = {}
        for key in z:
            if key.startswith("series/"):
                self.series[key[7:]] = list(z[key])
            elif key.startswith("snap"):
                head, name = key.split("/", 1)
                snaps.setdefault(head, {})[name] = z[key].copy()
        self.snapshots = [snaps[k] for k in sorted(snaps)]


def run(scene: Scene, out: str | Path | None = None, progress: bool = True, *,
        checkpoint_every: int | None = None, resume: bool = False,
        formats: tuple[str, ...] = ("npz",), stop_after: int | None = None,
        threads: int = 1, sync: str = "auto") -> Result:
    """Run a scene to its end and return the :class:`~dem.observe.Result`.

    Parameters
    ----------
    scene : Scene
        A validated scene (:func:`dem.load_scene`).
    out : path, optional
        Output folder: ``result.npz`` (series, snapshots, scene, meta), ``scene.json``,
        ``meta.json``, ``checkpoint.npz`` and, per ``formats``, ``trajectory.h5``
        (``"h5"``) and VTK files with a ``.pvd`` series (``"vtk"``).
    progress : bool
        Show a tqdm progress bar.
    checkpoint_every : int, optional
        Write ``out/checkpoint.npz`` every this many output samples (needs ``out``).
    resume : bool
        Continue from ``out/checkpoint.npz`` (bit-identical to an uninterrupted run).  A
        run ended by its scene's stop rule (``[run] stop``, :mod:`dem.stop_rules`; recorded
        in ``meta["stop"]``) leaves a checkpoint too, which continues under a scene that
        differs only in run length or stop rules.
    stop_after : int, optional
        Stop (as if interrupted) after this many output samples; for tests.
    threads : int
        Threads for the step (1 = serial kernel).  A run is bit-reproducible for a
        given thread count; different counts differ by rounding (force sums are
        reduced in another order).
    sync : {"auto", "team", "regions"}
        How 2+ threads synchronise (:class:`Engine`); the results do not depend on it.

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("free_fall"), progress=False)
    >>> round(float(r.series["t"][-1]), 6)
    0.5
    """
    from dem import io
    from dem.formats.runlog import RunLog

    # everything that can be checked is checked before the work starts
    io.check_formats(tuple(formats))
    outdir = Path(out) if out is not None else None
    lock = None
    if outdir is not None:
        io.check_out_dir(outdir)
        lock = io.RunLock(outdir).acquire()  # a second writer is refused here
    elif resume:
        raise ValueError("resume = True needs out (the folder holding checkpoint.npz)")
    try:
        if resume and not (outdir / "checkpoint.npz").is_file():  # type: ignore[operator]
            raise io.OutputError(
                f"{outdir / 'checkpoint.npz'}: no checkpoint to resume from "  # type: ignore[operator]
                "(the run finished or never checkpointed)")
        with RunLog(outdir, scene, resume=resume, formats=tuple(formats), threads=threads) as log:
            return log.finished(_run_locked(scene, outdir, progress, checkpoint_every, resume,
                                            formats, stop_after, threads, sync))
    finally:
        if lock is not None:
            lock.release()


def _run_locked(scene: Scene, outdir: Path | None, progress: bool,
                checkpoint_every: int | None, resume: bool, formats: tuple[str, ...],
                stop_after: int | None, threads: int, sync: str) -> Result:
    """:func:`run` once its inputs are checked and its output folder locked."""
    import signal
    import threading

    from tqdm.auto import tqdm

    from dem import io

    t_wall0 = time.perf_counter()
    eng = Engine(scene, threads=threads, sync=sync)
    eng.compile()  # compile (or load) now: timing["run_s"] is stepping only
    t_build = time.perf_counter() - t_wall0
    if outdir is not None:
        # what `python -m dem resume DIR` needs, written before the first step
        io.write_text_atomic(outdir / "run.json", json.dumps(
            {"scene": scene.to_dict(), "base_dir": scene.base_dir, "formats": list(formats),
             "checkpoint_every": checkpoint_every}, indent=2, default=str))
    if resume:
        eng.restore(outdir / "checkpoint.npz", of_run=True)  # type: ignore[operator]
    total = scene.n_steps
    per = max(1, int(round(scene.run.output_interval / scene.dt)))
    snap_every = (max(1, int(round(scene.run.snapshot_interval / (per * scene.dt))))
                  if scene.run.snapshot_interval > 0 else 0)
    crit = scene.dt_critical()
    if progress:
        ratio = f"{scene.dt / crit:.3g}" if math.isfinite(crit) else "n/a"
        print(f"[dem] {scene.name}: {scene.n_particles} disks, effects "
              f"{', '.join(eng.effect_names)}; dt = {scene.dt:.4g} s, dt/t_c = {ratio}, "
              f"{total} steps")
    if eng.step == 0:
        eng.sample()
        if snap_every:
            eng.snapshots.append(eng.snapshot())
    n_out = len(eng.series["t"])
    bar = tqdm(total=total, initial=eng.step, disable=not progress, unit="step",
               desc=scene.name, leave=False)
    t_run0 = time.perf_counter()
    steps_run = 0
    error: SimulationError | None = None
    # Ctrl-C (SIGINT) is noted and acted on at the end of the output interval in flight:
    # the state is then whole, a checkpoint of it resumes bit-identically
    interrupted: list[bool] = []
    old_handler = None
    if threading.current_thread() is threading.main_thread():
        def _on_sigint(signum: int, frame: Any) -> None:
            interrupted.append(True)
            signal.signal(signal.SIGINT, signal.default_int_handler)  # a second one stops now

        old_handler = signal.signal(signal.SIGINT, _on_sigint)
    try:
        stopped: dict[str, Any] | None = None  # what ended the run by a stop rule
        while eng.step < total:
            if interrupted:
                ck = None
                if outdir is not None:
                    ck = eng.checkpoint(outdir / "checkpoint.npz")
                raise RunInterrupted(
                    f"run of scene {scene.name!r} interrupted at step {eng.step} of {total}",
                    ck)
            hit = check_stop(scene.run.stop, eng.series, eng.events) if scene.run.stop else None
            if hit is not None:
                stopped = {"rule": hit[0].rule, "t": eng.t, "step": eng.step, "reason": hit[1]}
                break
            if stop_after is not None and n_out >= stop_after:
                break
            todo = min(per, total - eng.step)
            try:
                done = eng.advance(todo)
            except (ZeroDivisionError, OverflowError, FloatingPointError) as err:
                error = SimulationError(
                    f"run of scene {scene.name!r} stopped after step {eng.step} "
                    f"(t = {eng.t:.6g} s): {type(err).__name__} in the step ({err}); likely "
                    "cause: a disk flung out of any sensible range (check speeds, dt and "
                    "stiffness with `python -m dem info`)")
                break
            steps_run += done
            bar.update(done)
            eng.sample()
            n_out += 1
            try:
                eng.check_status()
            except SimulationError as err:
                error = err
                eng.snapshots.append(eng.snapshot())
                break
            if snap_every and (n_out - 1) % snap_every == 0:
                eng.snapshots.append(eng.snapshot())
            if checkpoint_every and outdir is not None and (n_out - 1) % checkpoint_every == 0:
                eng.checkpoint(outdir / "checkpoint.npz")
    finally:
        bar.close()
        if old_handler is not None:
            signal.signal(signal.SIGINT, old_handler)
    wall = time.perf_counter() - t_run0
    series = new_series(scene.name, eng.effect_names)
    for k, v in eng.series.items():
        series[k] = np.asarray(v, dtype=float)
    meta: dict[str, Any] = {
        "scene_name": scene.name, "scene_hash": scene.content_hash(),
        "effects": list(eng.effect_names), "seed": scene.run.seed,
        "n_particles": scene.n_particles, "dt": scene.dt, "dt_critical": crit,
        "steps": eng.step, "threads": threads, "sync": eng.sync, "versions": versions(),
        "kernel": eng.kernel_path,
        "timing": {"build_s": t_build, "run_s": wall, "steps_run": steps_run,
                   "particle_steps_per_s": (steps_run * scene.n_particles / wall
                                            if wall > 0 else float("nan"))},
        "complete": (total >= 1 and (eng.step == total or stopped is not None)
                     and error is None),
    }
    meta.update(eng.events())
    from dem.formats.provenance import provenance

    meta.update(provenance())  # package version and, from a checkout, the git commit
    if stopped is not None:
        meta["stop"] = stopped
    meta["series_units"] = {k: series_units(k) for k in series}
    if error is not None:
        meta["error"] = str(error)
    meta["n_bonds"] = eng.n_bonds
    result = Result(series=series, snapshots=eng.snapshots, scene=scene.to_dict(), meta=meta,
                    bonds={"i": eng.bnd_i.copy(), "j": eng.bnd_j.copy()} if eng.n_bonds else {})
    if outdir is not None:
        io.write_outputs(result, outdir, formats)
        if error is not None or not meta["complete"] or stopped is not None:
            eng.checkpoint(outdir / "checkpoint.npz")
    if error is not None:
        raise error
    return result
