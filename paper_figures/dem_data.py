"""Which DEM runs the figures use, and how they are fetched (cache first) or injected.

S1 figures use exactly the runs of the validation case ``deblasio2015_s1_dem`` (so the main job's
cache serves them); the stress snapshots use one S1 run with a short snapshot interval.  The
bonded scenes are used when ``dem.scene_names()`` lists them.

Injected data (``make(..., data=...)``) is normalised by :func:`normalise` to
``{scene_name: {key: Result}}`` with ``key`` the slope angle (deg) or the configuration name.

Examples
--------
>>> [s.overrides["slope_deg"] for s in s1_specs("fast")]
[40.0, 60.0, 80.0]
>>> stress_spec("fast").overrides["run__snapshot_interval"]
0.05
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from dem.joints import LIN2022_CONFIGS
from paper_figures.core import (
    FigureUnavailable,
    RunLog,
    load_runs,
    require_scene,
    scene_available,
    slope_of,
)
from paper_figures.study_folder import STUDY_FOLDER

__all__ = [
    "S1", "S2", "S3", "S4", "s1_specs", "stress_spec", "s2_specs", "s3_specs", "s4_specs",
    "normalise", "scene_runs", "ordered", "key_label", "stress_run", "S2_SLOPES", "S3_CONFIGS", "S4_CONFIGS",
    "LIN_JOINT_STRENGTH_PA",
]

S1, S2, S3, S4 = "s1_kink", "s2_zhao2017", "s3_zhao2018", "s4_lin2022"
STRESS_SLOPE_DEG = 60.0
STRESS_SNAPSHOT_INTERVAL = 0.05  # s
S2_SLOPES = {"fast": (50.0, 70.0, 90.0), "full": (40.0, 50.0, 60.0, 70.0, 80.0, 90.0)}
S3_CONFIGS = {"fast": ("T1", "T2", "T4", "TJ1"),
              "full": ("T1", "T2", "T3", "T4", "T5", "T6", "TJ1", "TJ2", "TJ3", "TJ4", "TJ5", "TJ6")}
S4_CONFIGS = {"fast": ("T1", "T3", "T4", "T6"), "full": ("T1", "T2", "T3", "T4", "T5", "T6")}
#: Lin et al. 2022 joint tensile strengths (docs/scenes.md#s4-lin2022), Pa (0: debonded), and joints per
#: configuration, from the scene generator's table :data:`dem.joints.LIN2022_CONFIGS`
LIN_JOINT_STRENGTH_PA = {k: float(v[1] or 0.0) for k, v in LIN2022_CONFIGS.items()}
LIN_N_JOINTS = {k: int(v[0]) for k, v in LIN2022_CONFIGS.items()}


def s1_specs(tier: str) -> list[Any]:
    """The S1 runs of the validation case ``deblasio2015_s1_dem`` (one per slope angle).

    Examples
    --------
    >>> len(s1_specs("full"))
    6
    """
    from validation.cases import deblasio2015_s1_dem

    return list(deblasio2015_s1_dem.runs(tier))


def stress_spec(tier: str) -> Any:
    """The S1 run of the stress snapshots and the animation (β = 60°, snapshots every 0.05 s).

    Examples
    --------
    >>> stress_spec("fast").scene
    's1_kink'
    """
    from validation.cases import deblasio2015_s1_dem
    from validation.core import RunSpec

    return RunSpec(S1, {"slope_deg": STRESS_SLOPE_DEG, "n_particles": deblasio2015_s1_dem.N_PARTICLES[tier],
                        "run__snapshot_interval": STRESS_SNAPSHOT_INTERVAL})


def _case_runs(module: str, tier: str) -> list[Any]:
    """The runs the validation case ``module`` declares for ``tier`` (shared cache)."""
    import importlib

    try:
        return list(importlib.import_module(f"validation.cases.{module}").runs(tier))
    except Exception:
        return []


def s2_specs(tier: str) -> list[Any]:
    """S2 runs: those of the validation case ``zhao2017_s2_dem`` (the CI-size scene
    ``s2_zhao2017`` for the fast tier, ``s2_zhao2017_study`` for the full tier), else one per
    slope of :data:`S2_SLOPES` (override ``slope_deg``).

    Examples
    --------
    >>> all(s.scene == "s2_zhao2017" and "slope_deg" in s.overrides for s in s2_specs("fast"))
    True
    >>> {s.scene for s in s2_specs("full")}
    {'s2_zhao2017_study'}
    """
    from validation.core import RunSpec

    return _case_runs("zhao2017_s2_dem", tier) or [
        RunSpec(S2 if tier == "fast" else f"{S2}_study", {"slope_deg": b}) for b in S2_SLOPES[tier]]


def s3_specs(tier: str) -> list[Any]:
    """S3 runs, one per configuration (override ``config``); the full tier
    uses the study-size scene ``s3_zhao2018_study``.

    Examples
    --------
    >>> [s.overrides["config"] for s in s3_specs("fast")]
    ['T1', 'T2', 'T4', 'TJ1']
    >>> {s.scene for s in s3_specs("full")}
    {'s3_zhao2018_study'}
    """
    from validation.core import RunSpec

    return [RunSpec(S3 if tier == "fast" else f"{S3}_study", {"config": c}) for c in S3_CONFIGS[tier]]


def s4_specs(tier: str) -> list[Any]:
    """S4 runs (override ``config``): fast T1, T3, T4, T6 (joint strength 0 and 8.61 MPa, one
    and two joints); full T1-T6 of the study-size scene ``s4_lin2022_study``.

    Examples
    --------
    >>> len(s4_specs("fast")), len(s4_specs("full"))
    (4, 6)
    """
    from validation.core import RunSpec

    return [RunSpec(S4 if tier == "fast" else f"{S4}_study", {"config": c}) for c in S4_CONFIGS[tier]]


def _is_result(x: Any) -> bool:
    return hasattr(x, "series") and hasattr(x, "snapshots")


def normalise(data: Any, default_scene: str) -> dict[str, dict[Any, Any]] | None:
    """Injected data as ``{scene: {key: Result}}``; None when nothing was injected.

    Accepts a single Result (keyed by its slope), ``{key: Result}`` (for ``default_scene``)
    or ``{scene: {key: Result}}``.

    Examples
    --------
    >>> normalise(None, "s1_kink") is None
    True
    >>> from paper_figures.synthetic import kink_result
    >>> normalise(kink_result(50.0, n=3), "s1_kink")["s1_kink"].keys()
    dict_keys([50.0])
    """
    if data is None:
        return None
    if _is_result(data):
        return {default_scene: {slope_of(data): data}}
    if isinstance(data, Mapping):
        if all(_is_result(v) for v in data.values()):
            return {default_scene: dict(data)}
        if all(isinstance(v, Mapping) for v in data.values()):
            return {str(k): dict(v) for k, v in data.items()}
    raise TypeError("data must be a Result, {key: Result} or {scene: {key: Result}}; "
                    f"got {type(data).__name__}")


def ordered(runs: Mapping[Any, Any]) -> list[tuple[Any, Any]]:
    """Items of ``{key: Result}`` with numeric keys ascending, then string keys in given order.

    Examples
    --------
    >>> [k for k, _ in ordered({80.0: 1, 40.0: 2, "T2": 3, "T1": 4})]
    [40.0, 80.0, 'T2', 'T1']
    """
    nums = sorted((k, v) for k, v in runs.items() if isinstance(k, (int, float)))
    return nums + [(k, v) for k, v in runs.items() if not isinstance(k, (int, float))]


def key_label(key: Any) -> str:
    """Legend label of a run key: ``"β = 60°"`` for a slope, the configuration name otherwise.

    Examples
    --------
    >>> key_label(60.0), key_label("TJ1")
    ('β = 60°', 'TJ1')
    """
    return f"β = {key:g}°" if isinstance(key, (int, float)) else str(key)


#: what each scene family is, for panel titles
FAMILY = {S1: "S1 granular", S2: "S2 bonded"}


def run_scene_names(scene: str, runs: Mapping[Any, Any]) -> str:
    """The scene(s) ``runs`` were actually made with (e.g. ``s2_zhao2017_study`` for the
    full tier of family ``s2_zhao2017``), comma-separated; ``scene`` when they do not say.

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> run_scene_names(S1, {60.0: kink_result(60.0, n=3, scene_name="s1_kink_big")})
    's1_kink_big'
    """
    names: list[str] = []
    for r in runs.values():
        table = getattr(r, "scene", None) or {}
        head = table.get("scene", {}) if isinstance(table, Mapping) else {}
        name = str(head.get("name", scene)) if isinstance(head, Mapping) else scene
        if name not in names:
            names.append(name)
    return ", ".join(names) or scene


def family_label(scene: str, runs: Mapping[Any, Any]) -> str:
    """Panel title ``"S2 bonded (s2_zhao2017_study)"``: the family of ``scene`` and the
    scene the runs were made with (:func:`run_scene_names`).

    Examples
    --------
    >>> from paper_figures.synthetic import kink_result
    >>> family_label(S1, {60.0: kink_result(60.0, n=3, scene_name="s1_kink")})
    'S1 granular (s1_kink)'
    """
    inner = run_scene_names(scene, runs)
    fam = FAMILY.get(scene)
    return f"{fam} ({inner})" if fam else inner


def _key(spec: Any) -> Any:
    o = spec.overrides
    if "config" in o:
        return o["config"]
    return float(o["slope_deg"]) if "slope_deg" in o else spec.label()


def _study_value(spec: Any) -> str | None:
    o = spec.overrides
    if set(o) == {"config"}:
        return str(o["config"])
    if set(o) == {"slope_deg"}:
        return f"{float(o['slope_deg']):g}"
    return None


def _from_study(specs: list[Any], log: RunLog) -> tuple[dict[Any, Any], list[Any]]:
    """Study-folder runs of ``specs`` and the specs left to the cache."""
    import json

    from dem.observe import load_result

    found: dict[Any, Any] = {}
    rest = []
    for spec in specs:
        value = _study_value(spec)
        folder = STUDY_FOLDER[0] / spec.scene if STUDY_FOLDER else None
        if value is None or folder is None or not folder.is_dir():
            rest.append(spec)
            continue
        run = folder / value
        if (run / "result.npz").is_file() and (run / "observables.json").is_file():
            found[_key(spec)] = load_result(run / "result.npz")
            obs = json.loads((run / "observables.json").read_text())
            log.study.append((spec.label(), str(STUDY_FOLDER[0]), float(obs.get("wall_s", 0.0)),
                              bool(obs.get("resumed", False))))
        else:
            log.missing.append(spec.label())
    return found, rest


def scene_runs(scene: str, specs: list[Any] | None, data: dict[str, dict[Any, Any]] | None,
               cache: Path | None, log: RunLog, *, tier: str = "fast",
               required: bool = True) -> dict[Any, Any] | None:
    """``{key: Result}`` of ``scene``: injected, or from the cache/sweep.

    With injected data only the injected runs are used (no DEM run).  Without, a missing
    scene raises :class:`FigureUnavailable` when ``required``, else returns None.

    Examples
    --------
    >>> scene_runs("s9_none", [], None, None, RunLog(), required=False) is None
    True
    """
    if data is not None:
        log.injected = True
        runs = data.get(scene)
        if runs is None and required:
            raise FigureUnavailable(f"no data for scene {scene!r} was injected")
        return runs
    if not scene_available(scene):
        if required:
            require_scene(scene)
        return None
    if specs is None:
        raise ValueError("specs needed when no data is injected")
    study: dict[Any, Any] = {}
    if tier == "full" and STUDY_FOLDER:
        study, specs = _from_study(list(specs), log)
    res = load_runs(specs, cache, log, tier=tier) if specs else {}
    out = {_key(s): res[s] for s in specs}
    out.update(study)
    if not out and required:
        raise FigureUnavailable(f"no run of {scene!r} in the study folder {STUDY_FOLDER[0]}")
    return out


def stress_run(tier: str, cache: Path | None, data: Any, log: RunLog) -> Any:
    """The stress-snapshot S1 run (injected Result, or from the cache/sweep).

    Examples
    --------
    >>> class R:
    ...     series, snapshots, scene = {}, [], {}
    >>> r = R(); stress_run("fast", None, r, RunLog()) is r
    True
    """
    if data is not None:
        log.injected = True
        if _is_result(data):
            return data
        d = normalise(data, S1)
        assert d is not None
        return next(iter(d[S1].values()))
    spec = stress_spec(tier)
    return load_runs([spec], cache, log, tier=tier)[spec]
