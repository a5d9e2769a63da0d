"""Study runs: a scene family over values × seeds × disk sizes, cached, with its tables.

``python -m validation study FAMILY`` runs the study-size S2 / S3 / S4 scenes (or their CI
versions) for the chosen values (slopes or joint configurations), seeds (packings) and disk
sizes on the sweep runner of the validation job (:func:`validation.sweep.sweep`): a dask
``LocalCluster`` of one single-thread worker per core by default, an existing scheduler with
``--scheduler tcp://HOST:PORT``.  What is specific to a study run:

* **checkpointed and resumed**: each run writes ``checkpoint.npz`` every
  ``checkpoint_every`` output samples into ``CACHE/.work-<key>/``; when a worker dies (or
  the command is stopped) the next attempt — dask reschedules it at once, or the next
  command — resumes from there (``dem.run(..., resume=True)``: bit-identical on one
  thread) instead of starting again; the folder goes when the run is in the cache;
* **cached by content hash**: the cache key is :func:`validation.sweep.cache_key` of the
  scene's content hash (which holds the value, the seed and the disk size) and the DEM's
  code version, so a rerun, a larger study or another machine sharing the cache folder
  runs only what is missing;
* **observables in the worker**: the worker writes ``observables.json`` (this module's
  :func:`observables`) beside ``result.npz``; an entry without it, or made by an older
  analysis (:func:`analysis_version`), is observed again from ``result.npz`` when read —
  the run is never repeated for that;
* **tables from whatever is finished**: per value and disk size the mean, the sample
  standard deviation and the min–max over the finished seeds, their number against the
  number asked for, and with ≥ 3 disk sizes the value extrapolated to zero disk size;
  ``--table-only`` builds them without running anything (e.g. from another shell while
  a study runs).
* ``--boost-only``: the runs end when the momentum boost has settled
  (:data:`BOOST_STOP`, a ``[run] stop`` rule of :mod:`dem.stop_rules`), ~2 ms after the
  first floor contact instead of the scene's 30 ms, and only the boost is tabulated.
* ``--front`` (S3): the short run of Zhao et al. 2018's front measure
  (:data:`validation.cases.zhao2018_s3_dem.FRONT_RUN`: 0.6 ms, snapshots every 2 μs) and
  only that measure (:func:`dem.observables.force_front_paper.paper_front`): the near-field
  speed (``wave_speed``), the speed per subdomain between joints and the crossing time and
  delay at each joint.

Disk sizes are factors on the tier scene's radii (``r_min`` and ``r_max`` of its block):
``--sizes 1 0.8 0.64`` runs the scene as shipped and with disks 0.8 and 0.64 times as large
(1.6 and 2.4 times as many disks; a run costs ~ size⁻³ particle-steps: N ∝ size⁻², dt ∝ size).

Output (``--out DIR``): ``DIR/<family>_study.md`` and ``.csv`` (the statistics; one
section per observable), ``DIR/<family>_summary.md`` and ``.csv`` (one row per value and
size, one column per observable, "mean ± sd (n)"; :data:`LABELS` names the columns),
``DIR/<family>_runs.csv`` (one row per run: value, seed, size, status, cache folder,
observables); the runs themselves are in the cache (``DIR/.rockboost_cache`` unless
``--cache``), as for ``python -m validation``; ``DIR/<scene>/<value>`` links to the runs of
the scene as shipped (:func:`link_runs`: what ``python -m paper_figures --study DIR`` reads).

Examples
--------
>>> pts = study_points("s2", ["70"], seeds=2, sizes=[1.0, 0.5], tier="ci")
>>> [(p.value, p.seed, p.size) for p in pts]
[('70', 1, 1.0), ('70', 1, 0.5), ('70', 2, 1.0), ('70', 2, 0.5)]
>>> pts[1].spec.overrides["particles__block__r_max"]
0.001125
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import functools
import hashlib
import inspect
import json
import math
import os
import shutil
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from validation.core import RunSpec
from validation.sweep import Runner, RunRecord, cache_key, check_scheduler, dem_runner, sweep

__all__ = [
    "BOOST_STOP",
    "FAMILIES",
    "FRONT_OBSERVABLES",
    "LABELS",
    "front_observables",
    "s5_observables",
    "summary_table",
    "Family",
    "StudyPoint",
    "analysis_version",
    "PointResult",
    "build_parser",
    "extrapolated_rows",
    "finished_points",
    "link_runs",
    "longest_first",
    "main",
    "observables",
    "run_study",
    "stats_rows",
    "study_points",
    "study_runner",
    "work_dir",
    "write_tables",
]


@dataclass(frozen=True)
class Family:
    """A scene family of the study: its scenes per tier and the override that varies.

    Parameters
    ----------
    name : str
        Command-line name (``"s2"``).
    scenes : mapping
        Tier (``"study"``, ``"ci"``) → shipped scene name.
    key : str
        The scene override the values set (``"slope_deg"``, ``"config"``).
    numeric : bool
        True when the values are numbers (passed as float).
    values : tuple of str
        The valid values.
    observables : tuple of str
        The observables tabulated by default (keys of :func:`observables`).

    Examples
    --------
    >>> FAMILIES["s3"].scene("ci"), FAMILIES["s2"].override("70")
    ('s3_zhao2018', {'slope_deg': 70.0})
    """

    name: str
    scenes: Mapping[str, str]
    key: str
    numeric: bool
    values: tuple[str, ...]
    observables: tuple[str, ...]

    def scene(self, tier: str) -> str:
        """The scene name of ``tier`` (``"study"`` or ``"ci"``).

        Examples
        --------
        >>> FAMILIES["s2"].scene("study")
        's2_zhao2017_study'
        """
        if tier not in self.scenes:
            raise ValueError(f"--tier {tier!r}: valid tiers are {', '.join(self.scenes)}")
        return self.scenes[tier]

    def normalise(self, value: str) -> str:
        """``value`` spelled as in :attr:`values`, or a ValueError naming the valid ones.

        Examples
        --------
        >>> FAMILIES["s2"].normalise("70.0"), FAMILIES["s3"].normalise("tj1")
        ('70', 'TJ1')
        """
        text = str(value).strip()
        if self.numeric:
            try:
                text = f"{float(text):g}"
            except ValueError:
                pass
        else:
            text = text.upper()
        if text not in self.values:
            raise ValueError(f"study {self.name}: --values {value}: valid {self.key} values are "
                             f"{' '.join(self.values)}")
        return text

    def override(self, value: str) -> dict[str, Any]:
        """The scene override of ``value``.

        Examples
        --------
        >>> FAMILIES["s4"].override("T2")
        {'config': 'T2'}
        """
        return {self.key: float(value) if self.numeric else value}


_COMMON = ("boost", "damage", "fragments", "E_frag_over_E0", "E_diss_over_E0", "L_s")

#: the study families (``python -m validation study FAMILY``)
FAMILIES: dict[str, Family] = {
    "s2": Family("s2", {"study": "s2_zhao2017_study", "ci": "s2_zhao2017"}, "slope_deg", True,
                 ("40", "50", "60", "70", "80", "90"), _COMMON),
    "s3": Family("s3", {"study": "s3_zhao2018_study", "ci": "s3_zhao2018"}, "config", False,
                 ("T1", "T2", "T3", "T4", "T5", "T6", "TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6"),
                 (*_COMMON, "front_speed", "front_over_eq2")),
    "s4": Family("s4", {"study": "s4_lin2022_study", "ci": "s4_lin2022"}, "config", False,
                 ("T1", "T2", "T3", "T4", "T5", "T6"),
                 ("boost", "damage", "front_phi_v", "rear_phi_v", "whole_phi_v",
                  "whole_phi_E", "t_separation", "cracked", "sub_blocks.front.phi_v",
                  "sub_blocks.rear.phi_v", "sub_blocks.whole.phi_v")),
    "s5": Family("s5", {"study": "s5_tangjia", "ci": "s5_tangjia_ci"}, "pga", True,
                 ("2", "5", "10"),
                 ("equilibrium_ratio", "equilibrium_ok", "stop_time", "mean_speed_phase1",
                  "mean_speed_phase2", "mean_speed_phase3", "peak_max_speed",
                  "broken_shaking", "broken_after_shaking", "damage_end", "friction_share",
                  "collision_share", "other_damping_share", "runout", "front_advance",
                  "balance_relative")),
}

#: the numbered front observables (prefix -> plain label with {} for k, how many tabulated)
_FRONT_NUMBERED = {
    "wave_speed_sub": ("speed in subdomain {} (m/s)", 3),
    "crossing_time_j": ("joint {} crossing time (s)", 2),
    "delay_j": ("joint {} delay (s)", 2),
    "wave_speed_layer": ("speed in layer {} (m/s)", 3),
}

#: observables of an S3 ``--front`` run (per subdomain, joint and layer: ``wave_speed_sub<k>``,
#: ``crossing_time_j<k>``, ``delay_j<k>``, ``wave_speed_layer<k>`` as well)
FRONT_OBSERVABLES = ("wave_speed", "wave_speed_over_eq2", "wave_speed_2.5N", "wave_speed_10N",
                     *(f"{pre}{k}" for pre, (_, n) in _FRONT_NUMBERED.items()
                       for k in range(1, n + 1)))

#: plain column names of the summary tables (an observable not here is named as itself)
LABELS: dict[str, str] = {
    "boost": "boost", "damage": "damage", "fragments": "fragments",
    "E_frag_over_E0": "E_frag/E0", "E_diss_over_E0": "E_diss/E0", "L_s": "L_s (m)",
    "L95": "L95 (m)", "L_c": "L_c (m)", "H_over_L": "H/L",
    "front_speed": "earlier front speed (m/s)",
    "wave_speed": "wave speed (m/s)", "wave_speed_over_eq2": "wave speed / Eq. 2",
    "wave_speed_2.5N": "wave speed at 2.5 N (m/s)", "wave_speed_10N": "wave speed at 10 N (m/s)",
    **{f"{pre}{k}": label.format(k) for pre, (label, n) in _FRONT_NUMBERED.items()
       for k in range(1, n + 1)},
    "front_phi_v": "front phi_v", "rear_phi_v": "rear phi_v", "whole_phi_v": "whole phi_v",
    "front_phi_E": "front phi_E", "rear_phi_E": "rear phi_E", "whole_phi_E": "whole phi_E",
    "t_separation": "separation time (s)", "cracked": "joint cracked (share of seeds)",
    "equilibrium_ratio": "unbalanced force ratio at shaking start",
    "equilibrium_ratio_max": "max unbalanced force ratio at shaking start",
    "equilibrium_ek_per_mass": "E_k/M at shaking start (J/kg)",
    "equilibrium_ok": "equilibrium check passed (share of seeds)",
    "stop_time": "stop time (s)", "mean_speed_phase1": "mean speed phase 1 (m/s)",
    "mean_speed_phase2": "mean speed phase 2 (m/s)",
    "mean_speed_phase3": "mean speed phase 3 (m/s)", "peak_max_speed": "peak max speed (m/s)",
    "broken_shaking": "broken bonds during shaking",
    "broken_after_shaking": "broken bonds after shaking", "damage_end": "damage ratio at end",
    "friction_share": "friction share", "collision_share": "collision share",
    "other_damping_share": "other damping share", "runout": "runout (m)",
    "front_advance": "front advance (m)",
    "balance_relative": "energy residual since shaking start",
    "t_shaking_start": "shaking start (s)",
    "dissipated_since_start": "total dissipated since shaking start (J)", "w_ext": "W_ext (J)",
    "sub_blocks.front.phi_v": "arc-window front phi_v",
    "sub_blocks.rear.phi_v": "arc-window rear phi_v",
    "sub_blocks.whole.phi_v": "arc-window whole phi_v",
}

#: the stop rule of ``--boost-only``: the running momentum boost has varied by at most
#: 0.1 % over 2 ms (it is set ~0.2 ms after the first floor contact in S2 at 70°; the
#: impact's duration is fixed by the block's length and speed, not by the disk size)
BOOST_STOP: dict[str, Any] = {"rule": "settled", "series": "boost", "rel_tol": 1e-3,
                              "window": 2e-3}

#: output samples between checkpoints of a run (S2: one per simulated millisecond)
CHECKPOINT_EVERY = 50


@dataclass(frozen=True)
class StudyPoint:
    """One run of a study: value, seed, disk-size factor and its :class:`RunSpec`.

    Examples
    --------
    >>> study_points("s2", ["70"], 1, [1.0], "ci")[0].spec
    RunSpec(scene='s2_zhao2017', overrides={'slope_deg': 70.0})
    """

    value: str
    seed: int
    size: float
    spec: RunSpec
    h: float = math.nan  # mean disk radius (m)


@functools.cache
def _seed(scene: str) -> int:
    """The scene's own seed (from the scene file; no packing is made)."""
    import tomllib
    from importlib import resources

    raw = tomllib.loads((resources.files("dem.scenes") / f"{scene}.toml").read_text())
    return int(raw.get("run", {}).get("seed", 1))


@functools.cache
def _sized(scene: str, factor: float, value_override: tuple[tuple[str, Any], ...]
           ) -> tuple[tuple[tuple[str, float], ...], float]:
    """:func:`validation.resolution.size_overrides`, once per scene, factor and value."""
    from validation.resolution import size_overrides

    ov, h = size_overrides(scene, factor, dict(value_override))
    return tuple(ov.items()), h


def study_points(family: str, values: Sequence[str], seeds: int, sizes: Sequence[float],
                 tier: str = "study", boost_only: bool = False,
                 extra: Mapping[str, Any] | None = None, front: bool = False
                 ) -> list[StudyPoint]:
    """The runs of a study: every value × seed × disk-size factor.

    Parameters
    ----------
    family : str
        A key of :data:`FAMILIES`.
    values : sequence of str
        Values of the family's key (validated: :meth:`Family.normalise`).
    seeds : int
        Number of seeds: the scene's own seed and the next ``seeds - 1`` (≥ 1); the seed
        makes the packing (and any perturbation drawn from it).
    sizes : sequence of float
        Disk-size factors on the tier scene's radii, in (0, 10] (1 = as shipped), applied
        by :func:`validation.resolution.size_overrides` (the resolution series' own
        overrides: their runs share the cache).
    tier : {"study", "ci"}
    boost_only : bool
        Add :data:`BOOST_STOP` to every run.
    extra : mapping, optional
        More scene overrides for every run (e.g. ``{"duration": 0.002}`` in tests).
    front : bool
        S3 only: the short run of the paper's front measure
        (:data:`validation.cases.zhao2018_s3_dem.FRONT_RUN`) instead of the whole run.

    Returns
    -------
    list of StudyPoint
        Seed-major order (every value and size of the first seed first): the tables'
        order; :func:`run_study` hands them to the workers costliest first
        (:func:`longest_first`).

    Examples
    --------
    >>> len(study_points("s3", ["T1", "TJ1"], 3, [1.0], "ci"))
    6
    >>> study_points("s2", ["70"], 0, [1.0], "ci")
    Traceback (most recent call last):
    ...
    ValueError: study s2: --seeds 0: valid range [1, 1000]
    >>> study_points("s3", ["T1"], 1, [1.0], "ci", front=True)[0].spec.overrides["duration"]
    0.0006
    """
    if family not in FAMILIES:
        raise ValueError(f"study {family!r} is not known: valid studies are "
                         f"{' '.join(FAMILIES)}")
    fam = FAMILIES[family]
    scene = fam.scene(tier)
    if not isinstance(seeds, int) or not 1 <= seeds <= 1000:
        raise ValueError(f"study {family}: --seeds {seeds}: valid range [1, 1000]")
    if not values:
        raise ValueError(f"study {family}: --values: give at least one of {' '.join(fam.values)}")
    for f in sizes:
        if not (isinstance(f, int | float) and math.isfinite(f) and 0.0 < f <= 10.0):
            raise ValueError(f"study {family}: --sizes {f}: valid range (0, 10]")
    if len(set(sizes)) != len(sizes) or not sizes:
        raise ValueError(f"study {family}: --sizes {' '.join(map(str, sizes))}: give distinct "
                         "factors (at least one)")
    if front and family != "s3":
        raise ValueError(f"study {family}: --front is the S3 front measure: valid for s3 only")
    if boost_only and family == "s5":
        raise ValueError("study s5: --boost-only is the kink's boost: S5 has no kink")
    if front and boost_only:
        raise ValueError(f"study {family}: --front and --boost-only are different runs: "
                         "give one of them")
    front_run: dict[str, Any] = {}
    if front:
        from validation.cases.zhao2018_s3_dem import FRONT_RUN

        front_run = dict(FRONT_RUN)
    vals = list(dict.fromkeys(fam.normalise(v) for v in values))
    seed0 = _seed(scene)
    points = []
    for k in range(seeds):
        for v in vals:
            for f in sizes:
                ov: dict[str, Any] = fam.override(v)
                sized, h = _sized(scene, float(f), tuple(ov.items()))
                if k:
                    ov["seed"] = seed0 + k
                if f != 1.0:
                    ov.update(sized)
                if boost_only:
                    ov["run__stop"] = dict(BOOST_STOP)
                ov.update(front_run)
                ov.update(extra or {})
                points.append(StudyPoint(v, seed0 + k, float(f), RunSpec(scene, ov), h))
    return points


# --------------------------------------------------------------------------------------------
# Observables of one run (computed in the worker, re-derived when the analysis changes)
# --------------------------------------------------------------------------------------------
def _flat(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in tree.items():
        if isinstance(v, Mapping):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _family_of(scene_name: str) -> str:
    for f in FAMILIES.values():
        if scene_name in f.scenes.values():
            return f.name
    raise ValueError(f"scene {scene_name!r} is not a study scene; study scenes: "
                     f"{', '.join(s for f in FAMILIES.values() for s in f.scenes.values())}")


def observables(result: Any) -> dict[str, Any]:
    """The study observables of one run (SI; fractions of E_0, the energy at release).

    All runs: ``n_particles``, ``steps``, ``t_end`` (s), ``stop`` (the stop rule's record
    or None); S3 ``--front`` runs then the front measure (:func:`front_observables`), S5
    runs the Tangjia measures (:func:`s5_observables`), and the others ``boost``
    (Δp_h/p_h0).  A run that went its whole duration (no
    ``--boost-only``) also: final ``damage``, ``fragments`` (≥ 10 disks), their
    mass-weighted Weibull fit (``weibull_d_c``, ``weibull_nu``, ``weibull_r2``),
    ``E_frag_over_E0``, ``E_diss_over_E0``, the runouts of :meth:`dem.Result.runout`
    (``L_s``, ``L95``, ``L_c``, ``H_over_L``) and the largest energy-balance ``residual``;
    S3 also ``front_speed`` (m/s) with ``front_speed_ci``, ``front_over_eq2`` (over Zhao
    2018 Eq. 2 from the paper's constants, 1132 m/s), ``damage_layers``, ``boost_fragments``; S4 the sub-block
    changes across the arc as ``sub_blocks.<group>.<quantity>``
    (:func:`dem.observables.sub_blocks.transition_changes`).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s2_zhao2017", duration=2e-3, run__stop=BOOST_STOP,
    ...                            particles__block__r_min=1.5e-3,
    ...                            particles__block__r_max=4.5e-3), progress=False)
    >>> o = observables(r)
    >>> o["boost"] > 0, o["stop"] is None, "damage" in o
    (True, True, False)
    """
    family = _family_of(str(result.scene["scene"]["name"]))
    stop_rule = result.scene.get("run", {}).get("stop")
    t_end = float(result.series["t"][-1])
    out: dict[str, Any] = {
        "n_particles": int(result.meta.get("n_particles", len(result.snapshots[0]["x"]))),
        "steps": int(result.meta.get("steps", 0)),
        "t_end": t_end,
        "stop": result.meta.get("stop"),
    }
    if family == "s3" and _is_front_run(result):
        out.update(front_observables(result))  # 0.6 ms: no boost (it has not settled)
        return out
    if family == "s5":
        out.update(s5_observables(result))  # no kink: no boost
        return out
    out["boost"] = float(result.momentum_boost())
    if stop_rule:
        return out  # ended on the boost: later observables are not final
    from boost.fragments import fit_weibull

    eb = result.energy_balance()
    e0 = float(eb["e0"][0])
    s = result.series
    frags = result.fragments()
    fit = fit_weibull(frags.size, masses=frags.mass) if len(frags) >= 3 else None
    out.update({
        "damage": float(s["damage"][-1]),
        "fragments": len(frags),
        "weibull_d_c": fit.d_c if fit else math.nan,
        "weibull_nu": fit.nu if fit else math.nan,
        "weibull_r2": fit.r_squared if fit else math.nan,
        "E_frag_over_E0": float(s["fragmentation_energy"][-1]) / e0,
        "E_diss_over_E0": float(s["dissipated"][-1]) / e0,
        "residual": float(max(abs(float(v)) for v in eb["residual"])),
    })
    out.update({k: float(v) for k, v in result.runout().items()})
    if family == "s3":
        from dem.observables.force_front_paper import eq2_p_wave_speed
        from validation.cases.zhao2018_s3_dem import observe

        o = observe(result)
        # Zhao 2018 Eq. 2 from the paper's constants (E_b, n from its section 2; nu, rho
        # from Table 1), not from our packing: the front is compared with the paper's value
        vp = eq2_p_wave_speed(1.67e9, 0.25, 0.41, 2650.0)
        out.update(front_speed=float(o["front_speed"]),
                   front_speed_ci=[float(x) for x in o["front_speed_ci"]],
                   front_over_eq2=float(o["front_speed"]) / vp, v_p_eq2=vp,
                   damage_layers=o["damage_layers"], boost_fragments=o["boost_fragments"])
    elif family == "s4":
        from validation.cases.lin2022_s4_dem import observe as s4_observe

        o4 = s4_observe(result, str(result.param("particles__block__joints")))
        arc = o4["arc"]
        out.update(_flat({"sub_blocks": {str(g): {k: float(v) for k, v in ch.as_dict().items()}
                                         for g, ch in arc["changes"].items()}}))
        out.update(t_before=arc["t_before"], t_after=arc["t_after"])
        for part in ("whole", "front", "rear"):
            out[f"{part}_phi_v"] = float(o4[f"phi_v {part}"])
            out[f"{part}_phi_E"] = float(o4[f"phi_E {part}"])
        out.update(t_separation=float(o4["t_sep"]), cracked=float(bool(o4["cracked"])),
                   t_first_break=float(o4["t_first_break"]),
                   separation_window=float(o4["window"]), separation_late=bool(o4["late"]))
    return out


def s5_observables(result: Any) -> dict[str, Any]:
    """The S5 (Tangjia 2020) measures of one run, flat (SI; times in s after the start of
    the shaking): the equilibrium check at the start of the shaking, the stop time, the
    mean speed of each of the paper's three phases, the broken bonds during and after the
    shaking, the final damage ratio, the shares of the energy dissipated since the start of
    the shaking (friction, collisions = dashpots, other damping), runout, front advance and
    the energy residual since the start (:func:`validation.cases.tangjia2020_s5_dem.observe`,
    :mod:`dem.observables.tangjia`).

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s5_tangjia_ci"), progress=False)  # doctest: +SKIP
    >>> 0 <= s5_observables(r)["friction_share"] <= 1                 # doctest: +SKIP
    True
    """
    from validation.cases.tangjia2020_s5_dem import observe as s5_observe

    o = s5_observe(result)
    eq, part, bonds = o["eq"], o["partition"], o["bonds"]
    out: dict[str, Any] = {
        "t_shaking_start": float(o["t_start"]), "equilibrium_ratio": float(eq.ratio_mean),
        "equilibrium_ratio_max": float(eq.ratio_max),
        "equilibrium_ek_per_mass": float(eq.kinetic_per_mass),
        "equilibrium_ok": float(eq.ok), "stop_time": float(o["stop_time"]),
        "peak_max_speed": float(o["peak_max_speed"]),
        "broken_shaking": float(bonds["broken_shaking"]),
        "broken_after_shaking": float(bonds["broken_after_shaking"]),
        "damage_end": float(bonds["damage_end"]),
        "friction_share": float(part["friction_share"]),
        "collision_share": float(part["collision_share"]),
        "other_damping_share": float(part["other_damping_share"]),
        "dissipated_since_start": float(part["total"]), "w_ext": float(part["w_ext"]),
        "runout": float(o["runout"]), "front_advance": float(o["front_advance"]),
        "balance_relative": float(o["balance"]["relative"]),
    }
    for k, ph in enumerate(o["phases"]):
        out[f"mean_speed_phase{k + 1}"] = float(ph.mean_speed)
    return out


def _is_front_run(result: Any) -> bool:
    """True for a run with snapshots dense enough for the paper's front curves (≤ half
    their 10 μs spacing): the ``--front`` runs."""
    from dem.observables.force_front_paper import PAPER_CURVE_SPACING_S

    dt_snap = float(result.scene.get("run", {}).get("snapshot_interval", 0.0) or 0.0)
    return 0.0 < dt_snap <= 0.5 * PAPER_CURVE_SPACING_S


def front_observables(result: Any) -> dict[str, Any]:
    """Zhao et al. 2018's front measure of one S3 ``--front`` run (SI).

    ``wave_speed`` (m/s): the near-field speed of the 5 N, 10 μs first-wave front
    (:func:`dem.observables.force_front_paper.paper_front`, joint cuts of the run's
    configuration, bands 3 mm wide); ``wave_speed_over_eq2`` over Zhao 2018 Eq. 2 from the
    paper's constants (1132 m/s); ``wave_speed_2.5N`` and ``wave_speed_10N`` at half and twice
    the threshold (the sensitivity to the per-contact mapping of the 5 N);
    ``wave_speed_sub<k>`` the speed in subdomain k from the impact end;
    ``crossing_time_j<k>`` and ``delay_j<k>`` (s) at joint k (NaN where the first wave does
    not cross it); ``n_cuts``; with longitudinal joints ``wave_speed_layer<k>``, the
    near-field speed read in layer k from the base
    (:func:`dem.observables.force_front_paper.paper_front_layers`), and ``n_layers``.

    Examples
    --------
    >>> import dem
    >>> r = dem.run(dem.load_scene("s3_zhao2018", config="T2", duration=2e-4,
    ...                            front_cadence=2e-6), progress=False)  # doctest: +SKIP
    >>> front_observables(r)["wave_speed"] > 0                          # doctest: +SKIP
    True
    """
    from dem.observables.force_front_paper import (
        eq2_p_wave_speed,
        paper_front_layers,
        run_joint_cuts,
        run_joint_layers,
        threshold_sensitivity,
    )
    from validation.cases.zhao2018_s3_dem import EQ2_CONSTANTS, JOINT_WIDTH

    cuts = run_joint_cuts(result)  # the joints the scene drew (TJ sets: from its seed)
    sens = threshold_sensitivity(result, (2.5, 5.0, 10.0), cuts, cut_width=JOINT_WIDTH)
    f = sens[5.0]
    vp = eq2_p_wave_speed(*EQ2_CONSTANTS)
    out: dict[str, Any] = {
        "wave_speed": float(f.near_field_speed), "wave_speed_over_eq2": f.near_field_speed / vp,
        "v_p_eq2": vp, "wave_speed_2.5N": float(sens[2.5].near_field_speed),
        "wave_speed_10N": float(sens[10.0].near_field_speed), "n_cuts": len(f.cuts),
    }
    for k, seg in enumerate(f.segments):
        out[f"wave_speed_sub{k + 1}"] = float(seg.speed)
    for k in range(len(f.cuts)):
        out[f"crossing_time_j{k + 1}"] = float(f.crossing_times[k])
        out[f"delay_j{k + 1}"] = float(f.delays[k])
    layers = run_joint_layers(result)
    if layers:
        fl = paper_front_layers(result, layers, cuts, cut_width=JOINT_WIDTH)
        out["n_layers"] = len(fl)
        for k, lf in enumerate(fl):
            out[f"wave_speed_layer{k + 1}"] = float(lf.near_field_speed)
    return out


@functools.cache
def analysis_version() -> str:
    """Version of the analysis: a hash of this module, the Weibull fit
    (:mod:`boost.fragments`), the S3 and S4 cases' measures and dem's measuring code
    (:func:`validation.sweep.dem_analysis_sources`: ``dem/observe.py``,
    ``dem/observables/``); cached observables made by another version are derived again
    from ``result.npz``.

    Examples
    --------
    >>> len(analysis_version())
    12
    """
    import boost.fragments
    import validation.cases.lin2022_s4_dem as s4
    import validation.cases.zhao2018_s3_dem as s3
    from validation.sweep import dem_analysis_sources

    h = hashlib.sha256()
    for mod in (sys.modules[__name__], boost.fragments, s3, s4):
        h.update(inspect.getsource(mod).encode())
    for path in dem_analysis_sources():
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


OBS_NAME = "observables.json"


def _write_observables(result: Any, directory: Path, extra: Mapping[str, Any]) -> dict[str, Any]:
    from dem.io import write_text_atomic

    obs = {**observables(result), **extra, "analysis_version": analysis_version()}
    write_text_atomic(directory / OBS_NAME, json.dumps(obs, indent=1, default=float))
    return obs


# --------------------------------------------------------------------------------------------
# The runner: dem.run checkpointed in CACHE/.work-<key>/, resumed when a checkpoint is there
# --------------------------------------------------------------------------------------------
def work_dir(cache_dir: str | os.PathLike[str], key: str) -> Path:
    """Folder where the run of cache key ``key`` is made and checkpointed.

    Examples
    --------
    >>> work_dir("/c", "abc").as_posix()
    '/c/.work-abc'
    """
    return Path(cache_dir) / f".work-{key}"


@dataclass
class _Finished:
    result: Any
    work: Path
    resumed: bool
    seconds: float


@dataclass(frozen=True)
class _CheckpointedRun:
    """``Runner.run`` of a study (picklable, for the dask workers)."""

    cache_dir: str
    code_version: str
    checkpoint_every: int

    def __call__(self, scene: str, overrides: Mapping[str, Any]) -> _Finished:
        import dem

        s = dem.load_scene(scene, **dict(overrides))
        work = work_dir(self.cache_dir, cache_key(s.content_hash(), self.code_version))
        resume = (work / "checkpoint.npz").is_file()
        t0 = time.perf_counter()
        result = dem.run(s, out=work, progress=False, checkpoint_every=self.checkpoint_every,
                         resume=resume, threads=1)
        return _Finished(result, work, resume, time.perf_counter() - t0)


def _save(fin: _Finished, directory: Path) -> None:
    made = fin.work / "result.npz"
    if made.is_file():
        shutil.copy2(made, directory / "result.npz")
    else:  # pragma: no cover - dem.run with out always writes it
        fin.result.save(directory / "result.npz")
    _write_observables(fin.result, directory, {"resumed": fin.resumed, "wall_s": fin.seconds})


def _load(directory: Path) -> dict[str, Any]:
    """The observables of a cache entry; derived again from ``result.npz`` (and written
    back) when missing or made by another :func:`analysis_version`."""
    f = directory / OBS_NAME
    old: dict[str, Any] = {}
    if f.is_file():
        old = json.loads(f.read_text())
        if old.get("analysis_version") == analysis_version():
            return old
    import dem

    result = dem.load_result(directory / "result.npz")
    keep = {k: old[k] for k in ("resumed", "wall_s") if k in old}
    return _write_observables(result, directory, keep)


#: file under the cache holding the scene content hash of each run asked for
HASH_INDEX = ".scene-hashes.json"


@dataclass(frozen=True)
class _IndexedHash:
    """``Runner.scene_hash`` remembered in ``CACHE/.scene-hashes.json`` per code version
    and spec: a rerun or ``--table-only`` finds its runs without building the packings
    again (tens of seconds each at study size).  The code version covers the scene files,
    so a remembered hash is the one the scene would give."""

    cache_dir: str
    code_version: str

    def _read(self) -> dict[str, str]:
        try:
            return dict(json.loads((Path(self.cache_dir) / HASH_INDEX).read_text()))
        except (OSError, ValueError, TypeError):
            return {}

    def __call__(self, scene: str, overrides: Mapping[str, Any]) -> str:
        import dem
        from dem.io import write_text_atomic

        key = f"{self.code_version} {RunSpec(scene, overrides).canonical()}"
        known = self._read().get(key)
        if isinstance(known, str) and known:
            return known
        h = str(dem.load_scene(scene, **dict(overrides)).content_hash())
        index = self._read()
        index[key] = h
        with contextlib.suppress(OSError):  # an unwritable index only costs time
            Path(self.cache_dir).mkdir(parents=True, exist_ok=True)
            write_text_atomic(Path(self.cache_dir) / HASH_INDEX, json.dumps(index, indent=0))
        return h


def study_runner(cache_dir: str | os.PathLike[str],
                 checkpoint_every: int = CHECKPOINT_EVERY) -> Runner:
    """The DEM runner of :func:`validation.sweep.dem_runner`, checkpointed and resumed.

    Same cache key and entry check as the validation job's runner (entries are shared
    with it); the payload read back is the run's observables (:func:`observables`), the
    run itself is ``result.npz`` in the entry.

    Examples
    --------
    >>> study_runner("/tmp/c").name
    'dem-study'
    """
    if not isinstance(checkpoint_every, int) or checkpoint_every < 1:
        raise ValueError(f"--checkpoint-every {checkpoint_every}: valid range [1, inf) samples")
    base = dem_runner()
    root = str(Path(cache_dir).resolve())
    return dataclasses.replace(
        base, run=_CheckpointedRun(root, base.code_version, checkpoint_every),
        scene_hash=_IndexedHash(root, base.code_version), save=_save, load=_load,
        name="dem-study")


# --------------------------------------------------------------------------------------------
# Running a study
# --------------------------------------------------------------------------------------------
@dataclass
class PointResult:
    """A study point and what is known of its run: observables when finished.

    Examples
    --------
    >>> p = study_points("s2", ["70"], 1, [1.0], "ci")[0]
    >>> PointResult(p, None, "not run").done
    False
    """

    point: StudyPoint
    obs: dict[str, Any] | None
    status: str
    path: Path | None = None
    seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def done(self) -> bool:
        """True when the run finished and its observables are known."""
        return self.obs is not None


def _key(runner: Runner, spec: RunSpec) -> str:
    return cache_key(runner.scene_hash(spec.scene, dict(spec.overrides)), runner.code_version)


def finished_points(points: Sequence[StudyPoint], runner: Runner,
                    cache_dir: str | os.PathLike[str]) -> list[PointResult]:
    """What the cache holds of ``points`` (nothing is run): observables of the finished
    ones, ``"not run"`` / ``"in progress (checkpoint at t = … s)"`` for the others.

    Examples
    --------
    >>> import tempfile
    >>> pts = study_points("s2", ["70"], 1, [2.0], "ci")
    >>> [r.status for r in finished_points(pts, study_runner(tempfile.mkdtemp()), tempfile.mkdtemp())]
    ['not run']
    """
    root = Path(cache_dir)
    out = []
    for p in points:
        key = _key(runner, p.spec)
        entry = root / key
        if (entry / "meta.json").is_file():
            try:
                obs = runner.load(entry)
                out.append(PointResult(p, obs, "done", entry,
                                       float(json.loads((entry / "meta.json").read_text())
                                             .get("seconds", 0.0))))
                continue
            except Exception as exc:  # a damaged entry: shown, not fatal
                out.append(PointResult(p, None, f"unreadable ({type(exc).__name__})", entry))
                continue
        ck = work_dir(root, key) / "checkpoint.npz"
        out.append(PointResult(p, None, "in progress (checkpoint)" if ck.is_file() else "not run"))
    return out


def longest_first(points: Sequence[StudyPoint]) -> list[StudyPoint]:
    """``points`` in the order they are handed to the workers: the costliest first (a run
    costs ~ size⁻³ particle-steps: N ∝ size⁻², dt ∝ size), equal costs in their own order.

    Longest-processing-time-first scheduling: the last runs to start are the short ones, so
    the workers finish at nearly the same time instead of one of them running the largest
    run alone at the end (with seeds × sizes in seed-major order the finest run of the last
    seed would start last).

    Examples
    --------
    >>> pts = study_points("s2", ["70"], 2, [1.0, 0.5], "ci")
    >>> [(p.seed, p.size) for p in longest_first(pts)]
    [(1, 0.5), (2, 0.5), (1, 1.0), (2, 1.0)]
    """
    return sorted(points, key=lambda p: -(p.size ** -3.0))


def run_study(points: Sequence[StudyPoint], cache_dir: str | os.PathLike[str], *,
              runner: Runner | None = None, use_dask: bool = True, scheduler: str | None = None,
              n_workers: int | None = None, progress: bool = True,
              checkpoint_every: int = CHECKPOINT_EVERY) -> list[PointResult]:
    """Run the points not yet cached (:func:`validation.sweep.sweep`); return them all.

    Parameters
    ----------
    points : sequence of StudyPoint
    cache_dir : path
        The sweep cache (shared with ``python -m validation``; on a cluster: a folder every
        worker sees at the same path).
    runner : Runner, optional
        Default :func:`study_runner` (checkpointed DEM runs); tests may pass a fake.
    use_dask, scheduler, progress
        As for :func:`validation.sweep.sweep`.
    n_workers : int, optional
        LocalCluster workers (one thread each); default one per core, at most one per run.
    checkpoint_every : int
        Output samples between checkpoints.

    Returns
    -------
    list of PointResult
        In the order of ``points``; failed runs have ``obs`` None and the error as status.

    Examples
    --------
    >>> import tempfile
    >>> pts = study_points("s2", ["70"], 1, [2.0], "ci", extra={"duration": 1e-4})
    >>> [r.status for r in run_study(pts, tempfile.mkdtemp(), use_dask=False, progress=False)]
    ['done']
    """
    root = Path(cache_dir).resolve()  # workers elsewhere see it at the same (absolute) path
    runner = runner or study_runner(root, checkpoint_every)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    workers = n_workers or max(1, min(cores or 1, len(points)))
    records: dict[RunSpec, RunRecord] = sweep(
        [p.spec for p in longest_first(points)], runner, root, use_dask=use_dask,
        scheduler=scheduler, n_workers=workers, progress=progress)
    out = []
    for p in points:
        rec = records[p.spec]
        if rec.ok:
            shutil.rmtree(work_dir(root, rec.key), ignore_errors=True)
            try:
                out.append(PointResult(p, rec.payload, "cached" if rec.cached else "done",
                                       rec.path, rec.seconds))
            except RuntimeError as exc:
                out.append(PointResult(p, None, str(exc), rec.path))
        else:
            out.append(PointResult(p, None, f"failed: {rec.error}"))
    return out


# --------------------------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------------------------
def _stats(xs: Sequence[float]) -> dict[str, float]:
    import statistics

    finite = [x for x in xs if not math.isnan(x)]
    if not finite:
        return {"mean": math.nan, "sd": math.nan, "min": math.nan, "max": math.nan}
    if any(math.isinf(x) for x in finite):
        mean = math.inf if all(x == math.inf for x in finite) else math.nan
        return {"mean": mean, "sd": math.nan, "min": min(finite), "max": max(finite)}
    sd = statistics.stdev(finite) if len(finite) >= 2 else math.nan
    return {"mean": statistics.fmean(finite), "sd": sd, "min": min(finite), "max": max(finite)}


def stats_rows(results: Sequence[PointResult], names: Sequence[str]) -> list[dict[str, Any]]:
    """Per value × disk size × observable: the finished seeds' statistics.

    Each row: ``value``, ``size`` (factor), ``disks`` (mean count of the finished runs,
    None when none finished), ``observable``, ``n`` (finished seeds), ``n_asked``,
    ``mean``, ``sd`` (sample standard deviation, ddof = 1; NaN below 2 seeds), ``min``,
    ``max``.  An observable a finished run lacks (e.g. damage of a ``--boost-only`` run),
    or has as NaN (a measure the run does not allow), is left out of ``n``; ``n_done`` is
    the number of finished runs.

    Examples
    --------
    >>> pts = study_points("s2", ["70"], 3, [1.0], "ci")
    >>> res = [PointResult(pts[0], {"boost": 0.5, "n_particles": 530}, "done"),
    ...        PointResult(pts[1], {"boost": 0.7, "n_particles": 530}, "done"),
    ...        PointResult(pts[2], None, "not run")]
    >>> (row,) = stats_rows(res, ["boost"])
    >>> row["n"], row["n_asked"], round(row["mean"], 3), round(row["sd"], 4), row["max"]
    (2, 3, 0.6, 0.1414, 0.7)
    """
    groups: dict[tuple[str, float], list[PointResult]] = {}
    for r in results:
        groups.setdefault((r.point.value, r.point.size), []).append(r)
    rows = []
    for (value, size), rs in groups.items():
        done = [r for r in rs if r.done]
        disks = (round(sum(r.obs["n_particles"] for r in done) / len(done))  # type: ignore[index]
                 if done and all("n_particles" in r.obs for r in done) else None)  # type: ignore[operator]
        for name in names:
            xs = [float(r.obs[name]) for r in done if name in r.obs  # type: ignore[operator]
                  and isinstance(r.obs[name], int | float)]  # type: ignore[index]
            # n: the seeds with a value (a NaN — e.g. a front line with fewer than two
            # curves — is no value); n_done: the finished runs
            rows.append({"value": value, "size": size, "h_mm": 1e3 * rs[0].point.h,
                         "disks": disks, "observable": name,
                         "n": sum(not math.isnan(x) for x in xs), "n_done": len(done),
                         "n_asked": len(rs), **_stats(xs)})
    return rows


def extrapolated_rows(results: Sequence[PointResult], names: Sequence[str]) -> list[dict[str, Any]]:
    """Per value × observable with finished runs at ≥ 3 disk sizes: the value extrapolated
    to zero disk size, ``q0 + C h^p`` fitted to the per-size means with the seed spread
    propagated (:func:`dem.observables.convergence.extrapolate`; ``h`` = mean disk radius).

    Each row: ``value``, ``observable``, ``q0``, ``u`` (combined standard uncertainty),
    ``u_stat``, ``u_model``, ``p`` (fitted order), ``lo95``, ``hi95``, ``n_sizes``,
    ``n_runs`` and ``text`` (one line); or only ``text`` when the fit is refused.

    Examples
    --------
    >>> pts = study_points("s2", ["70"], 2, [1.0, 0.8, 0.6], "ci")
    >>> q = {1.0: 0.60, 0.8: 0.56, 0.6: 0.53}
    >>> res = [PointResult(p, {"boost": q[p.size] + 0.01 * p.seed}, "done") for p in pts]
    >>> (row,) = extrapolated_rows(res, ["boost"])
    >>> row["n_sizes"], row["n_runs"], bool(row["q0"] < 0.53), row["u"] > 0
    (3, 6, True, True)
    """
    from dem.observables.convergence import extrapolate

    by: dict[str, dict[float, list[PointResult]]] = {}
    for r in results:
        by.setdefault(r.point.value, {}).setdefault(r.point.h, []).append(r)
    out = []
    for value, per_h in by.items():
        for name in names:
            hs, vals = [], []
            for h, rs in sorted(per_h.items(), reverse=True):
                xs = [float(r.obs[name]) for r in rs if r.done  # type: ignore[index]
                      and isinstance(r.obs.get(name), int | float)  # type: ignore[union-attr]
                      and math.isfinite(float(r.obs[name]))]  # type: ignore[index]
                if xs and math.isfinite(h):
                    hs.append(h)
                    vals.append(xs)
            if len(hs) < 3:
                continue
            n_runs = sum(len(v) for v in vals)
            try:
                e = extrapolate(hs, vals)
            except ValueError as exc:
                out.append({"value": value, "observable": name,
                            "text": f"not extrapolated ({exc})"})
                continue
            lo, hi = e.interval95
            out.append({"value": value, "observable": name, "q0": e.q0, "u": e.uncertainty,
                        "u_stat": e.u_stat, "u_model": e.u_model, "p": e.fit.p, "lo95": lo,
                        "hi95": hi, "n_sizes": len(hs), "n_runs": n_runs,
                        "text": f"{e.summary(name)}; 95 % (stat) {_g(lo)} – {_g(hi)}; "
                                f"{len(hs)} sizes, {n_runs} runs"})
    return out


def _g(v: Any, d: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "inf"
        return f"{v:.{d}g}"
    return str(v)


def s2_comparison(means: Mapping[float, Mapping[str, float]]) -> list[str]:
    """Sentences comparing S2 means per slope (deg) with Zhao et al. 2017's 3D DEM.

    Examples
    --------
    >>> s2_comparison({70.0: {"boost": 0.5}})[0]
    '- boost at 70 deg: 0.5 vs 0.341, 2D/3D = 1.47 (same order)'
    """
    from validation.reference import load_table, ref

    def order(value: float, reference: float) -> str:
        ratio = value / reference
        return f"2D/3D = {ratio:.3g} ({'same order' if 0.5 <= ratio <= 2.0 else 'differs'})"

    paper = {float(r["slope_deg"]): float(r["dem_ratio"])
             for r in load_table("zhao2017_table2_momentum_boost").rows}
    rv = "zhao2017_reported_values"
    lines = []
    mid = [b for b in sorted(means) if 50.0 <= b <= 80.0 and "boost" in means[b]]
    if len(mid) >= 2:
        bs = [means[b]["boost"] for b in mid]
        rising = all(b2 > b1 for b1, b2 in zip(bs, bs[1:], strict=False))
        lines.append(f"- boost vs slope over {', '.join(f'{b:g}' for b in mid)} deg: "
                     f"{' : '.join(f'{x:.3g}' for x in bs)} (3D: "
                     f"{' : '.join(f'{paper[b]:.3g}' for b in mid)}) -> "
                     + ("rises with the slope like the 3D row: trend agrees" if rising
                        else "does not rise monotonically: trend differs"))
    for b in mid:
        lines.append(f"- boost at {b:g} deg: {means[b]['boost']:.3g} vs {paper[b]:.3g}, "
                     + order(means[b]["boost"], paper[b]))
    if 90.0 in means and "boost" in means[90.0]:
        lines.append(f"- boost at 90 deg: {means[90.0]['boost']:.3g} (3D: inf, p_h0 = 0 "
                     "before impact)")
    for b in (40.0, 90.0):
        if b in means and "damage" in means[b]:
            z = ref(rv, "damage_ratio", condition=f"slope {b:g} deg").value
            lines.append(f"- damage ratio at {b:g} deg: {means[b]['damage']:.3g} vs {z:.3g}, "
                         + order(means[b]["damage"], z))
    if 70.0 in means and "E_frag_over_E0" in means[70.0]:
        z = ref(rv, "fragmentation_energy_fraction").value
        lines.append(f"- E_frag/E0 at 70 deg: {means[70.0]['E_frag_over_E0']:.3g} vs {z:.3g}, "
                     + order(means[70.0]["E_frag_over_E0"], z))
    return lines


def _cell(r: Mapping[str, Any]) -> str:
    if not r["n"]:
        return "-"
    if not math.isfinite(r["sd"]):
        return f"{_g(r['mean'])} ({r['n']})"
    return f"{_g(r['mean'])} ± {_g(r['sd'], 2)} ({r['n']})"


def summary_table(family: str, rows: Sequence[Mapping[str, Any]], names: Sequence[str]
                  ) -> tuple[list[str], list[dict[str, Any]]]:
    """One row per value × disk size, one column per observable (:data:`LABELS`): the
    markdown lines ("mean ± sd (n seeds)") and the csv rows (``<label> mean``, ``sd``,
    ``n``).  Observables no run has are left out.

    Examples
    --------
    >>> rows = [{"value": "T1", "size": 1.0, "h_mm": 0.17, "disks": 21345,
    ...          "observable": "boost", "n": 3, "mean": 0.52, "sd": 0.011}]
    >>> md, csv_rows = summary_table("s3", rows, ["boost", "damage"])
    >>> md[0], md[2]
    ('| config | size | disks | boost |', '| T1 | 1 | 21345 | 0.52 ± 0.011 (3) |')
    >>> csv_rows[0]["boost sd"]
    0.011
    """
    fam = FAMILIES[family]
    have = [n for n in names if any(r["observable"] == n and r["n"] for r in rows)]
    keys = list(dict.fromkeys((r["value"], r["size"]) for r in rows))
    by = {(r["value"], r["size"], r["observable"]): r for r in rows}
    head = [fam.key, "size", "disks", *(LABELS.get(n, n) for n in have)]
    md = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out = []
    for value, size in keys:
        first = next(r for r in rows if r["value"] == value and r["size"] == size)
        cells = [str(value), f"{size:g}", _g(first["disks"])]
        row: dict[str, Any] = {fam.key: value, "size": size, "h_mm": first["h_mm"],
                               "disks": first["disks"]}
        for n in have:
            r = by.get((value, size, n))
            cells.append(_cell(r) if r else "-")
            label = LABELS.get(n, n)
            row.update({f"{label} mean": r["mean"] if r else math.nan,
                        f"{label} sd": r["sd"] if r else math.nan,
                        f"{label} n": r["n"] if r else 0})
        md.append("| " + " | ".join(cells) + " |")
        out.append(row)
    return md, out


def write_tables(family: str, results: Sequence[PointResult], out: str | os.PathLike[str],
                 names: Sequence[str] | None = None) -> str:
    """Write ``OUT/<family>_study.md``, ``OUT/<family>_study.csv`` (statistics),
    ``OUT/<family>_extrapolated.csv`` (:func:`extrapolated_rows`) and
    ``OUT/<family>_runs.csv`` (one row per run) from ``results``; return the markdown.

    Examples
    --------
    >>> import tempfile
    >>> pts = study_points("s2", ["70"], 2, [1.0], "ci")
    >>> res = [PointResult(pts[0], {"boost": 0.5, "n_particles": 530}, "done"),
    ...        PointResult(pts[1], None, "not run")]
    >>> md = write_tables("s2", res, tempfile.mkdtemp(), ["boost"])
    >>> print(md.splitlines()[8])
    | 70 | 1 | 1.5 | 530 | 1 / 2 | 0.5 | - | 0.5 – 0.5 | 0.341 |
    """
    fam = FAMILIES[family]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(names or fam.observables)
    rows = stats_rows(results, names)
    extra = extrapolated_rows(results, names)
    n_done = sum(r.done for r in results)
    md = [f"# Study {family}: {fam.key} × seeds × disk sizes", "",
          f"{n_done} of {len(results)} runs finished.  mean ± sample sd and min – max over "
          "the finished seeds; size = factor on the scene's disk radii.", ""]
    paper: dict[float, float] = {}
    if family == "s2":
        from validation.reference import load_table

        paper = {float(r["slope_deg"]): float(r["dem_ratio"])
                 for r in load_table("zhao2017_table2_momentum_boost").rows}
    for name in names:
        mine = [r for r in rows if r["observable"] == name]
        if not any(r["n"] for r in mine):
            continue
        head = [fam.key, "size", "h (mm)", "disks", "seeds with a value / asked", "mean", "sd", "min – max"]
        with_paper = family == "s2" and name == "boost"
        if with_paper:
            head.append("3D (Zhao 2017 T2)")
        md += [f"## {name}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in mine:
            cells = [r["value"], f"{r['size']:g}", _g(r["h_mm"], 3), _g(r["disks"]),
                     f"{r['n']} / {r['n_asked']}",
                     _g(r["mean"]), _g(r["sd"], 2), f"{_g(r['min'])} – {_g(r['max'])}"]
            if with_paper:
                cells.append(_g(paper.get(float(r["value"]))))
            md.append("| " + " | ".join(cells) + " |")
        ex = [e for e in extra if e.get("observable") == name]
        if ex:
            md += ["", "Extrapolated to zero disk size (h = mean disk radius; q0 + C h^p fitted "
                   "to the means, seed spread by bootstrap, model uncertainty against p = 1):",
                   ""]
            md += [f"- {fam.key} {e['value']}: {e['text']}" for e in ex]
        md.append("")
    if family == "s2":
        means: dict[float, dict[str, float]] = {}
        for r in sorted((r for r in rows if r["n"]), key=lambda r: -r["size"]):  # finest last
            means.setdefault(float(r["value"]), {})[r["observable"]] = r["mean"]
        lines = s2_comparison(means)
        if lines:
            md += ["2D means at the finest size vs Zhao et al. 2017 (3D DEM; "
                   "`validation/reference`; same order = within a factor 2):", "", *lines, ""]
    text = "\n".join(md)
    (out / f"{family}_study.md").write_text(text)
    cols = ["value", "size", "h_mm", "disks", "observable", "n", "n_done", "n_asked", "mean", "sd",
            "min", "max"]
    with (out / f"{family}_study.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    ex_cols = ["value", "observable", "q0", "u", "u_stat", "u_model", "p", "lo95", "hi95",
               "n_sizes", "n_runs"]
    with (out / f"{family}_extrapolated.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=ex_cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(e for e in extra if "q0" in e)
    smd, srows = summary_table(family, rows, names)
    (out / f"{family}_summary.md").write_text(
        f"# Study {family}: summary\n\nmean ± sample sd (finished seeds) per {fam.key} and "
        "disk size; units in the column names (SI); size = factor on the scene's disk "
        "radii.\n\n" + "\n".join(smd) + "\n")
    if srows:
        with (out / f"{family}_summary.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(srows[0]))
            w.writeheader()
            w.writerows(srows)
    run_cols = ["value", "seed", "size", "status", "seconds", "path", *names]
    with (out / f"{family}_runs.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=run_cols)
        w.writeheader()
        for r in results:
            row = {"value": r.point.value, "seed": r.point.seed, "size": r.point.size,
                   "status": r.status, "seconds": f"{r.seconds:.3f}", "path": r.path or ""}
            row.update({n: (r.obs or {}).get(n, "") for n in names})
            w.writerow(row)
    return text


def link_runs(results: Sequence[PointResult], out: str | os.PathLike[str]) -> list[Path]:
    """Make ``OUT/<scene>/<value>`` a link to the cache entry of each finished run of the
    scene as shipped (its own seed, size 1, no stop rule or other override): the layout
    the figures' full tier reads (``python -m paper_figures --study OUT``).  A real folder
    already there is left alone.

    Examples
    --------
    >>> link_runs([], "/tmp")
    []
    """
    made = []
    for r in results:
        p = r.point
        fam = FAMILIES[_family_of(p.spec.scene)]
        if not r.done or r.path is None or set(p.spec.overrides) != {fam.key}:
            continue
        link = Path(out) / p.spec.scene / p.value
        if link.exists() and not link.is_symlink():
            continue
        link.parent.mkdir(parents=True, exist_ok=True)
        target = Path(os.path.relpath(Path(r.path).resolve(), link.parent.resolve()))
        if link.is_symlink():
            link.unlink()
        link.symlink_to(target, target_is_directory=True)
        made.append(link)
    return made


# --------------------------------------------------------------------------------------------
# Command line: python -m validation study ...
# --------------------------------------------------------------------------------------------
def _known_observables(family: str, boost_only: bool, front: bool = False) -> list[str]:
    """Scalar observables :func:`observables` gives for ``family`` (S4's sub-block
    changes aside)."""
    if family == "s5":
        return [*FAMILIES["s5"].observables, "t_shaking_start", "equilibrium_ratio_max",
                "equilibrium_ek_per_mass", "dissipated_since_start", "w_ext", "t_end", "steps"]
    if boost_only:
        return ["boost", "t_end", "steps"]
    if front:
        return [*FRONT_OBSERVABLES, "v_p_eq2", "n_cuts", "n_layers", "t_end", "steps"]
    out = ["boost", "damage", "fragments", "weibull_d_c", "weibull_nu", "weibull_r2",
           "E_frag_over_E0", "E_diss_over_E0", "residual", "L_s", "L95", "L_c", "H_over_L",
           "t_end", "steps"]
    if family == "s3":
        out += ["front_speed", "front_over_eq2", "v_p_eq2", "boost_fragments"]
    if family == "s4":
        out += ["t_before", "t_after", "t_first_break", "separation_window",
                *(f"{part}_phi_{q}" for part in ("whole", "front", "rear") for q in "vE"),
                "t_separation", "cracked"]
    return out


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # one line, through dem.cli_errors.guarded
        from dem.cli_errors import UsageError

        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m validation study``.

    Examples
    --------
    >>> a = build_parser().parse_args(["s2", "--values", "70", "--sizes", "1", "0.8"])
    >>> a.family, a.values, a.sizes, a.seeds
    ('s2', ['70'], [1.0, 0.8], 3)
    """
    p = _Parser(prog="python -m validation study",
                description="Run a study family over values × seeds × disk sizes (cached, "
                            "checkpointed, on dask) and tabulate whatever is finished.")
    p.add_argument("family", help=f"the study: {', '.join(FAMILIES)}")
    p.add_argument("--values", nargs="+", metavar="V",
                   help="slopes in deg (s2) or joint configurations (s3, s4); default: all")
    p.add_argument("--seeds", type=int, default=3, help="seeds (packings) per value and size "
                   "(default 3)")
    p.add_argument("--sizes", nargs="+", type=float, default=[1.0], metavar="F",
                   help="disk-size factors on the scene's radii (default 1; ≥ 3 for an "
                        "extrapolation to zero disk size)")
    p.add_argument("--tier", choices=("study", "ci"), default="study",
                   help="scene resolution: study (≥ 20,000 disks) or ci (~500; default study)")
    p.add_argument("--boost-only", action="store_true",
                   help="end each run when the boost has settled; tabulate only the boost")
    p.add_argument("--front", action="store_true",
                   help="s3: the short run of Zhao 2018's front measure (0.6 ms, snapshots "
                        "every 2 us); tabulate the front speeds")
    p.add_argument("--observables", nargs="+", metavar="NAME",
                   help="observables tabulated (default: the family's)")
    p.add_argument("--out", default="study_out", help="folder for the tables (default study_out/)")
    p.add_argument("--cache", default=None, help="run cache (default OUT/.rockboost_cache; on a "
                   "cluster a folder every worker sees at the same path)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="dask scheduler, tcp://HOST:PORT (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, default=None,
                   help="LocalCluster workers, one thread each (default: one per core)")
    p.add_argument("--no-dask", action="store_true", help="run in this process, one at a time")
    p.add_argument("--table-only", action="store_true",
                   help="run nothing: tables from the finished runs in the cache")
    p.add_argument("--checkpoint-every", type=int, default=CHECKPOINT_EVERY, metavar="N",
                   help=f"output samples between checkpoints (default {CHECKPOINT_EVERY})")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table on stdout")
    return p


def main(argv: Sequence[str] | None = None, *, runner: Runner | None = None) -> int:
    """``python -m validation study``: exit 0 when every run asked for is finished, 1 when
    some failed or are missing, 2 for a usage error (one line on stderr).

    Examples
    --------
    >>> import contextlib, io
    >>> with contextlib.redirect_stderr(io.StringIO()) as err:
    ...     status = main(["s9"])
    >>> status, err.getvalue().strip()
    (2, "python -m validation study: error: study 's9' is not known: valid studies are s2 s3 s4 s5")
    """
    from dem.cli_errors import guarded

    return guarded("python -m validation study", lambda: _main(argv, runner))


def _main(argv: Sequence[str] | None, runner: Runner | None) -> int:
    from dem.cli_errors import UsageError
    from dem.io import OutputError, check_out_dir

    a = build_parser().parse_args(argv)
    if a.family not in FAMILIES:
        raise UsageError(f"study {a.family!r} is not known: valid studies are {' '.join(FAMILIES)}")
    fam = FAMILIES[a.family]
    if a.workers is not None and not 1 <= a.workers <= 1024:
        raise UsageError(f"--workers {a.workers}: valid range [1, 1024]")
    names = a.observables or (["boost"] if a.boost_only else list(FRONT_OBSERVABLES)
                              if a.front else list(fam.observables))
    known = _known_observables(a.family, a.boost_only, a.front)
    bad = [n for n in names if n not in known and not (
        a.family == "s4" and not a.boost_only and n.startswith("sub_blocks."))
        and not (a.front and n.startswith(("wave_speed_sub", "crossing_time_j", "delay_j")))]
    if bad:
        raise UsageError(f"--observables {' '.join(bad)}: valid for {a.family}"
                         f"{' --boost-only' if a.boost_only else ''}{' --front' if a.front else ''}"
                         f" are {' '.join(known)}"
                         + (" sub_blocks.<front|middle|rear|whole>.<quantity>"
                            if a.family == "s4" and not a.boost_only else ""))
    points = study_points(a.family, a.values or list(fam.values), a.seeds, a.sizes, a.tier,
                          boost_only=a.boost_only, front=a.front)
    out = Path(a.out)
    cache = Path(a.cache) if a.cache else out / ".rockboost_cache"
    for flag, folder in (("--out", out), ("--cache", cache)):
        try:
            check_out_dir(folder)
        except OutputError as err:
            raise UsageError(str(err).replace("--out", flag, 1)) from None
    if a.scheduler and not a.no_dask and not a.table_only:
        check_scheduler(a.scheduler)
    runner = runner or study_runner(cache, a.checkpoint_every)
    t0 = time.perf_counter()
    if a.table_only:
        results = finished_points(points, runner, cache)
    else:
        results = run_study(points, cache, runner=runner, use_dask=not a.no_dask,
                            scheduler=a.scheduler, n_workers=a.workers, progress=not a.quiet)
    wall = time.perf_counter() - t0
    text = write_tables(a.family, results, out, names)
    link_runs(results, out)
    n_done = sum(r.done for r in results)
    if not a.quiet:
        print(text)
        failed = [r for r in results if not r.done]
        for r in failed[:5]:
            print(f"not finished: {fam.key}={r.point.value} seed {r.point.seed} size "
                  f"{r.point.size:g}: {r.status}", file=sys.stderr)
        print(f"{n_done} of {len(results)} runs finished; wall {wall:.1f} s; tables: "
              f"{out / (a.family + '_study.md')}")
    return 0 if n_done == len(results) else 1
