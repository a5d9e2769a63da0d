"""Prescribed terrain motion: base shaking from an acceleration time series.

The whole terrain translates rigidly with displacement u(t) obtained by integrating
a ground-acceleration record (horizontal a_x, vertical a_y, m/s²).  Contact forces use
the disk velocity relative to the terrain, and the work the moving terrain does on
the disks, W_ext = Σ F_terrain · u̇ dt, is accumulated for the energy balance
E_0 + W_ext = E_p + E_k + E_el + E_diss.

Records
-------
* ``record = "path.csv"``: columns ``time, ax, ay`` (s, m/s², m/s²) — or
  ``time, a_ew, a_ns, a_v`` with ``azimuth_deg`` θ (sliding direction, clockwise from
  north): the horizontal component along the sliding direction is
  a_H = a_EW sin θ + a_NS cos θ (as in the Tangjia study).  ``#`` starts a comment.
* ``record = "synthetic"`` (default): band-limited Gaussian noise between
  ``f_min`` and ``f_max`` Hz under a trapezoidal build-up/strong/decay envelope
  (10 % / 50 % / 40 % of ``duration``), scaled so that max |a_x| = ``pga`` and
  a_y = ``vertical_ratio`` × (an independent record of the same kind); reproducible
  from ``seed``.

Integration is exact for a piecewise-linear acceleration; a linear velocity baseline
correction (our choice, standard in strong-motion processing) makes the terrain end
at rest, and after the record the terrain holds its final position.

Settle phase and equilibrium check
----------------------------------
``start`` > 0 holds the terrain still until ``start``: the run first settles under gravity
(the Tangjia study's "primary stress field", then the shaking).  The series
``unbalanced_force_ratio`` (mean |F_net| / mean m g of the mobile disks: PFC's average
ratio with gravity the only applied load) and ``unbalanced_force_ratio_max`` (max |F_net| /
mean m g), with the series ``kinetic``, check that the settled state is in equilibrium when
the shaking begins (:func:`dem.observables.tangjia.equilibrium_check`); the event
``shaking_window`` gives the record's start and end in simulation time.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from dem.effects.base import Effect, Output, Param, SceneError, accumulated


def _shake_state(t, shake):
    """Terrain displacement and velocity (ux, uy, vx, vy) at time ``t`` from the table.

    Plain Python; the module attribute ``shake_state`` is its Numba-compiled form.
    """
    k = shake.shape[0]
    if k == 0:
        return 0.0, 0.0, 0.0, 0.0
    h = shake[1, 0] - shake[0, 0]
    s = (t - shake[0, 0]) / h
    if s <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    i = int(s)
    if i >= k - 1:
        return shake[k - 1, 1], shake[k - 1, 2], 0.0, 0.0
    f = s - i
    g = 1.0 - f
    return (g * shake[i, 1] + f * shake[i + 1, 1], g * shake[i, 2] + f * shake[i + 1, 2],
            g * shake[i, 3] + f * shake[i + 1, 3], g * shake[i, 4] + f * shake[i + 1, 4])


def __getattr__(name: str) -> Any:
    """``shake_state``: :func:`_shake_state` compiled by Numba on first use, so that importing
    the effects (``import dem``, scene loading) does not import Numba.

    Examples
    --------
    >>> from dem.effects.base_shaking import shake_state
    >>> shake_state(0.5, np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 0.0, 4.0, 0.0]]))
    (1.0, 0.0, 2.0, 0.0)
    """
    if name == "shake_state":
        from numba import njit

        fn = njit(cache=True)(_shake_state)
        globals()["shake_state"] = fn
        return fn
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def read_record(path: str | Path, azimuth_deg: float | None = None) -> tuple[np.ndarray, ...]:
    """Read an acceleration record (see module docstring) → (time, ax, ay).

    Raises :class:`SceneError` naming the file, the line and the problem.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "rec.csv")
    >>> _ = open(p, "w").write("time,ax,ay\\n0,0,0\\n0.01,1.0,0.5\\n0.02,0,0\\n")
    >>> t, ax, ay = read_record(p)
    >>> ax.tolist()
    [0.0, 1.0, 0.0]
    """
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"effects.base_shaking.record = {str(path)!r}: file not found")
    rows: list[list[float]] = []
    header: list[str] | None = None
    with path.open() as fh:
        for lineno, raw in enumerate(fh, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            cells = [c.strip() for c in next(csv.reader([line]))]
            if header is None:
                header = [c.lower() for c in cells]
                if header not in (["time", "ax", "ay"], ["time", "a_ew", "a_ns", "a_v"]):
                    raise SceneError(
                        f"{path}:{lineno}: header {cells!r} not understood; expected "
                        "'time,ax,ay' or 'time,a_ew,a_ns,a_v'"
                    )
                continue
            if len(cells) != len(header):
                raise SceneError(
                    f"{path}:{lineno}: expected {len(header)} columns, found {len(cells)}"
                )
            try:
                vals = [float(c) for c in cells]
            except ValueError:
                raise SceneError(f"{path}:{lineno}: not a number in {cells!r}") from None
            if not all(math.isfinite(v) for v in vals):
                raise SceneError(f"{path}:{lineno}: non-finite value in {cells!r}")
            rows.append(vals)
    if header is None or len(rows) < 2:
        raise SceneError(f"{path}: needs a header and at least two samples")
    a = np.array(rows)
    t = a[:, 0]
    dt = np.diff(t)
    if np.any(dt <= 0):
        bad = int(np.argmax(dt <= 0)) + 2
        raise SceneError(f"{path}: time must increase strictly (sample {bad})")
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0):
        raise SceneError(f"{path}: samples must be evenly spaced in time")
    if len(header) == 3:
        return t, a[:, 1], a[:, 2]
    if azimuth_deg is None:
        raise SceneError(
            f"effects.base_shaking.azimuth_deg is missing: needed to project the two "
            f"horizontal components of {path} (valid range [0, 360) deg)"
        )
    th = math.radians(azimuth_deg)
    return t, a[:, 1] * math.sin(th) + a[:, 2] * math.cos(th), a[:, 3]


def synthetic_record(pga: float, duration: float, dt: float, f_min: float, f_max: float,
                     vertical_ratio: float, seed: int) -> tuple[np.ndarray, ...]:
    """Band-limited enveloped noise record (see module docstring) → (time, ax, ay).

    Examples
    --------
    >>> t, ax, ay = synthetic_record(2.0, 10.0, 0.01, 0.5, 10.0, 0.5, 1)
    >>> round(float(abs(ax).max()), 12)
    2.0
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    env = np.interp(t / duration, [0.0, 0.1, 0.6, 1.0], [0.0, 1.0, 1.0, 0.0])

    def one() -> np.ndarray:
        spec = np.fft.rfft(rng.standard_normal(n))
        f = np.fft.rfftfreq(n, dt)
        spec[(f < f_min) | (f > f_max)] = 0.0
        a = np.fft.irfft(spec, n) * env
        peak = np.max(np.abs(a))
        return a / peak if peak > 0 else a

    ax = pga * one()
    ay = vertical_ratio * pga * one()
    return t, ax, ay


def integrate_record(t: np.ndarray, ax: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """Shake table rows (t, ux, uy, vx, vy): exact integration of piecewise-linear a(t)
    with a linear velocity baseline correction so that the terrain ends at rest.

    Examples
    --------
    >>> import numpy as np
    >>> tab = integrate_record(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 0.0]), np.zeros(3))
    >>> float(tab[-1, 3])
    0.0
    """
    h = np.diff(t)
    out = np.zeros((len(t), 5))
    out[:, 0] = t
    for col_u, col_v, a in ((1, 3, ax), (2, 4, ay)):
        v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * h)])
        # linear baseline: subtract c*t so that v(T) = 0 (i.e. a -> a - c)
        c = v[-1] / (t[-1] - t[0])
        v = v - c * (t - t[0])
        acorr = a - c
        u = np.concatenate([[0.0], np.cumsum(v[:-1] * h + (2 * acorr[:-1] + acorr[1:]) * h**2 / 6)])
        out[:, col_u] = u
        out[:, col_v] = v
    return out


def _weight_scale(v: Any) -> float:
    """Mean weight m g of the mobile disks (N); NaN without gravity."""
    grav = v.scene.effects.get("gravity") if hasattr(v.scene, "effects") else None
    g = float(grav.values["g"]) if grav is not None else 0.0
    mob = v.mobile
    if g <= 0.0 or not np.any(mob):
        return math.nan
    return g * float(np.mean(v.m[mob]))


def _net_force(v: Any) -> np.ndarray:
    """|F_net| of each mobile disk (N): the kernel's force sum of the last step."""
    mob = v.mobile
    return np.hypot(v.state["fx"][mob], v.state["fy"][mob])


def unbalanced_force_ratio(v: Any, eff: Any = None) -> float:
    """Mean unbalanced force ratio: mean |F_net| / mean m g over the mobile disks.

    PFC's "average ratio" (mean unbalanced force over mean applied force) with gravity the
    only applied load; the unbalanced moment is not included.  NaN without gravity.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace as NS
    >>> sc = NS(effects={"gravity": NS(values={"g": 10.0})})
    >>> v = NS(scene=sc, mobile=np.array([True, True]), m=np.array([1.0, 1.0]),
    ...        state={"fx": np.array([0.3, 0.0]), "fy": np.array([0.4, 0.0])})
    >>> round(unbalanced_force_ratio(v), 6), round(unbalanced_force_ratio_max(v), 6)
    (0.025, 0.05)
    """
    w = _weight_scale(v)
    if not math.isfinite(w):
        return math.nan
    return float(np.mean(_net_force(v))) / w


def unbalanced_force_ratio_max(v: Any, eff: Any = None) -> float:
    """Maximum unbalanced force ratio: max |F_net| / mean m g over the mobile disks
    (example: :func:`unbalanced_force_ratio`)."""
    w = _weight_scale(v)
    if not math.isfinite(w):
        return math.nan
    return float(np.max(_net_force(v))) / w


def _shaking_window(v: Any, eff: Any) -> dict[str, float]:
    tab = eff.table()
    return {"start": float(tab[0, 0]), "end": float(tab[-1, 0])}


class BaseShaking(Effect):
    """Rigid translation of the terrain from a ground-acceleration record.

    Parameters (``[effects.base_shaking]``): ``pga`` (m/s², synthetic record peak,
    default 2.0), ``duration`` (s, default 45), ``dt_record`` (s, default 0.01),
    ``f_min``/``f_max`` (Hz, default 0.5/10), ``vertical_ratio`` (default 0.5),
    ``seed`` (default 1), ``start`` (s, default 0: time at which shaking begins),
    ``azimuth_deg`` (sliding azimuth for three-component files); option ``record``
    ("synthetic" or a CSV path, relative paths resolved from the scene file).

    Examples
    --------
    >>> eff = BaseShaking.from_table({"duration": 2.0})
    >>> eff.table().shape[1]
    5
    """

    name: ClassVar[str] = "base_shaking"
    params: ClassVar[dict[str, Param]] = {
        "pga": Param("m/s^2", "peak horizontal acceleration of the synthetic record",
                     default=2.0, lo=0.0),
        "duration": Param("s", "synthetic record duration", default=45.0, lo=0.0, lo_open=True),
        "dt_record": Param("s", "synthetic record sampling interval", default=0.01, lo=0.0,
                           lo_open=True),
        "f_min": Param("Hz", "lower corner of the synthetic spectrum", default=0.5, lo=0.0),
        "f_max": Param("Hz", "upper corner of the synthetic spectrum", default=10.0, lo=0.0,
                       lo_open=True),
        "vertical_ratio": Param("-", "vertical/horizontal peak ratio", default=0.5, lo=0.0),
        "seed": Param("-", "random seed of the synthetic record", default=1.0, lo=0.0),
        "start": Param("s", "time at which the shaking starts", default=0.0, lo=0.0),
    }
    needs: ClassVar[tuple[str, ...]] = ("terrain",)
    outputs: ClassVar[tuple[Output, ...]] = (
        Output("w_ext", "accumulator", "J", "work done by the moving terrain on the disks"),
        Output("w_ext", "series", "J", "work done by the moving terrain on the disks",
               accumulated("w_ext")),
        Output("unbalanced_force_ratio", "series", "-",
               "mean |F_net| / mean m g of the mobile disks (PFC average ratio; NaN without "
               "gravity): the equilibrium check before the shaking", unbalanced_force_ratio),
        Output("unbalanced_force_ratio_max", "series", "-",
               "max |F_net| / mean m g of the mobile disks (PFC maximum ratio)",
               unbalanced_force_ratio_max),
        Output("shaking_window", "event", "s",
               "start and end of the shaking record in simulation time (start, end)",
               _shaking_window),
    )
    # azimuth_deg is an option without a default: a three-component record without it is
    # refused (read_record) instead of silently projected with theta = 0
    options_allowed: ClassVar[tuple[str, ...]] = ("record", "base_dir", "azimuth_deg")
    moves_terrain: ClassVar[bool] = True
    doc: ClassVar[str] = __doc__ or ""

    @classmethod
    def from_scene_table(cls, table: dict[str, Any], base_dir: str | None) -> Effect:
        # a record path is read relative to the scene file's folder
        table = dict(table)
        if base_dir is not None:
            table.setdefault("base_dir", str(base_dir))
        return cls.from_table(table)

    def hash_inputs(self) -> bytes:
        return self.table().tobytes()

    def engine_arrays(self, scene: Any) -> dict[str, np.ndarray]:
        return {"shake": self.table()}

    @classmethod
    def placeholder_arrays(cls) -> dict[str, np.ndarray]:
        return {"shake": np.zeros((0, 5))}

    def validate_options(self) -> None:
        rec = self.options.get("record", "synthetic")
        if not isinstance(rec, str):
            raise SceneError(f"effects.base_shaking.record = {rec!r}: expected 'synthetic' or a path")
        az = self.options.get("azimuth_deg")
        if az is not None:
            Param("deg", "", lo=0.0, hi=360.0, hi_open=True).check("effects.base_shaking.azimuth_deg", az)
        if self.values["f_max"] <= self.values["f_min"]:
            raise SceneError(
                f"effects.base_shaking.f_max = {self.values['f_max']}: must exceed f_min = "
                f"{self.values['f_min']} Hz"
            )
        self.table()  # parse the record now: errors surface when the scene is built

    def to_table(self) -> dict[str, Any]:
        out = super().to_table()
        out.pop("base_dir", None)
        return out

    def record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The acceleration record (time s, a_x, a_y m/s²), before the start offset."""
        rec = self.options.get("record", "synthetic")
        v = self.values
        if rec == "synthetic":
            return synthetic_record(v["pga"], v["duration"], v["dt_record"], v["f_min"],
                                    v["f_max"], v["vertical_ratio"], int(v["seed"]))
        path = Path(rec)
        if not path.is_absolute() and self.options.get("base_dir"):
            path = Path(self.options["base_dir"]) / path
        az = self.options.get("azimuth_deg")
        return read_record(path, None if az is None else float(az))

    def table(self) -> np.ndarray:
        """Shake table (rows t, ux, uy, vx, vy) in simulation time."""
        cached = getattr(self, "_table", None)
        if cached is not None:
            return cached
        t, ax, ay = self.record()
        tab = integrate_record(t - t[0], ax, ay)
        tab[:, 0] += self.values["start"]
        self._table = tab
        return tab

    def kernel_params(self, scene: Any) -> dict[str, float]:
        return {}

    def code(self, scene: Any) -> dict[str, str]:
        return {
            "imports": "from dem.effects.base_shaking import shake_state\n",
            "terrain_motion": "tux, tuy, tvx, tvy = shake_state(t, shake)\n",
            "terrain_offset": "ux, uy, vx_, vy_ = shake_state(t, shake)\nreturn ux, uy\n",
        }
