"""The validation framework: what a case is, what it returns, and how verdicts are reached.

A **case** (:class:`Case`) is one claim of rockboost (one module under
:mod:`validation.cases`).  It may declare independent DEM runs (:class:`RunSpec`) that the
sweep runner (:mod:`validation.sweep`) executes and caches; it then *evaluates* the run
results into one or more :class:`Outcome` rows, each with a verdict:

``"agrees"``
    within a tolerance that is stated, with its reason, in ``Outcome.reason``, of an
    **independent** value (source ``published``, ``peer_code`` or ``closed_form``);
``"trend agrees"``
    the paper gives a trend only (or 2D is compared with 3D) and the trend is reproduced;
``"consistent"``
    an internal check passes (source ``internal``: a Monte Carlo estimate of our own
    formula, a symbolic vs numeric evaluation of our own code, an energy balance, a finer
    run of our own DEM): it shows the code does what it says, not that it matches nature;
``"measured"``
    a value we report without any reference to compare it with;
``"disagrees"``
    outside the tolerance; the reason says by how much and, where known, why;
``"error"``
    the case (or one of its runs) raised; the message is kept in the reason;
``"not run"``
    a prerequisite the case declares (:class:`Requirement`) is not available yet — e.g. the
    bonded-particle DEM when it is not installed.  The case's declared reference values are still
    listed, so nothing is silently skipped.

Every outcome carries its **source** (:data:`SOURCES`), what the reference is:

``"published"``
    a number, table, figure or trend printed in a paper (``citation``: paper + table,
    figure, equation or section, e.g. ``"Zhao 2017 Table 2"``);
``"peer_code"``
    another code run on the same problem (e.g. LAMMPS);
``"closed_form"``
    a formula evaluated independently of the code under test (``citation`` names it);
``"internal"``
    a self-consistency check, or a value we measure with no independent reference.

:func:`run_case` writes a passing verdict of an ``internal`` row as ``"consistent"``: an
internal row never "agrees".

Every outcome carries ``expected_to_agree`` (by default its case's).  The job fails
(non-zero exit status) when an outcome that is expected to agree has a verdict other than
``"agrees"`` or ``"trend agrees"``, and on any ``"error"`` — see :func:`failing`.

Units are SI throughout; ``Outcome.unit`` names the unit of ``value`` and ``reference``.
"""

from __future__ import annotations

import contextvars
import hashlib
import json
import math
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

Verdict = Literal["agrees", "trend agrees", "consistent", "measured", "disagrees", "error", "not run"]
Tier = Literal["fast", "full"]
Source = Literal["published", "peer_code", "closed_form", "internal"]

VERDICTS: tuple[str, ...] = ("agrees", "trend agrees", "consistent", "measured", "disagrees", "error",
                             "not run")
PASSING: frozenset[str] = frozenset({"agrees", "trend agrees", "consistent", "measured"})
#: What a row's reference is (see the module docstring); ``INDEPENDENT`` may "agree".
SOURCES: tuple[str, ...] = ("published", "peer_code", "closed_form", "internal")
INDEPENDENT: frozenset[str] = frozenset({"published", "peer_code", "closed_form"})
#: Labels of the sources in the report.
SOURCE_LABELS: dict[str, str] = {"published": "published values", "peer_code": "peer code",
                                 "closed_form": "closed form", "internal": "internal"}
TIERS: tuple[str, ...] = ("fast", "full")
COMPARES: tuple[str, ...] = (
    "analytic vs paper",
    "analytic vs analytic",
    "analytic vs Monte Carlo",
    "symbolic vs numeric",
    "DEM vs analytic",
    "DEM vs paper",
    "DEM vs DEM at higher resolution",
    "DEM reported (no published values)",
    "DEM self-consistency",
)

DEFAULT_SEED = 20170605
_SEED: contextvars.ContextVar[int] = contextvars.ContextVar("validation_seed", default=DEFAULT_SEED)


# --------------------------------------------------------------------------------------------
# Run specifications
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunSpec:
    """One independent DEM run a case needs: a named scene plus parameter overrides.

    Parameters
    ----------
    scene : str
        Scene name or path understood by ``dem.load_scene`` (e.g. ``"s1_kink"``).
    overrides : Mapping[str, Any]
        Keyword overrides passed to ``dem.load_scene(scene, **overrides)``; values must be
        JSON-able (numbers, strings, booleans, lists).  Stored as a sorted tuple so that a
        ``RunSpec`` is hashable and two specs with the same content are equal.

    Examples
    --------
    >>> a = RunSpec("s1_kink", {"slope_deg": 60, "n_particles": 200})
    >>> b = RunSpec("s1_kink", {"n_particles": 200, "slope_deg": 60})
    >>> a == b, a.overrides["slope_deg"]
    (True, 60)
    >>> a.label()
    's1_kink(n_particles=200, slope_deg=60)'
    """

    scene: str
    overrides: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.scene, str) or not self.scene:
            raise ValueError(f"RunSpec: scene must be a non-empty string, got {self.scene!r}")
        items = dict(self.overrides)
        try:
            json.dumps(items, sort_keys=True)
        except TypeError as exc:
            raise ValueError(
                f"RunSpec: overrides must be JSON-able, got {items!r} ({exc})"
            ) from None
        object.__setattr__(self, "overrides", _FrozenDict(sorted(items.items())))

    def canonical(self) -> str:
        """Canonical JSON text of the spec (sorted keys): equal specs give equal text.

        Examples
        --------
        >>> RunSpec("burst_kink", {"n_particles": 64}).canonical()
        '{"overrides": {"n_particles": 64}, "scene": "burst_kink"}'
        """
        return json.dumps(
            {"scene": self.scene, "overrides": dict(self.overrides)}, sort_keys=True
        )

    def label(self) -> str:
        """Short human-readable label, ``scene(key=value, ...)``.

        Examples
        --------
        >>> RunSpec("burst_kink").label()
        'burst_kink()'
        """
        args = ", ".join(f"{k}={v!r}" for k, v in self.overrides.items())
        return f"{self.scene}({args})"


class _FrozenDict(dict):
    """A hashable, read-only dict (for :class:`RunSpec` overrides)."""

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(json.dumps(self, sort_keys=True))

    def _readonly(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("RunSpec overrides are read-only")

    __setitem__ = __delitem__ = update = pop = popitem = clear = setdefault = _readonly  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        return (_FrozenDict, (list(self.items()),))


# --------------------------------------------------------------------------------------------
# Outcomes
# --------------------------------------------------------------------------------------------
@dataclass
class Outcome:
    """One row of the validation report.

    Parameters
    ----------
    name : str
        Name of the case that produced the row.
    quantity : str
        What is compared, e.g. ``"v_p of the bonded packing"``.
    value : float | str | None
        rockboost's value (in ``unit``); a string for non-numeric values (e.g. a ratio list).
    reference : float | str | None
        The value it is compared with (paper, closed form, finer run), in ``unit``.
    unit : str
        SI unit of ``value`` and ``reference`` (``"-"`` for dimensionless).
    verdict : str
        One of :data:`VERDICTS`.
    reason : str
        The tolerance and why it is appropriate, or the explanation of a disagreement, or
        the error message.
    seconds : float | None
        Wall time spent producing the row (rows computed together share their case's time;
        filled in by :func:`run_case` when left ``None``).
    expected_to_agree : bool | None
        Overrides the case's flag for this row; ``None`` means "as the case".
    table : list of dict, optional
        Extra detail table for the report (rows of column → value).
    plot : callable, optional
        ``plot(path)`` writes a PNG figure to ``path`` (called by the report).
    source : str
        One of :data:`SOURCES`, what ``reference`` is; ``""`` means "as the case"
        (filled in by :func:`run_case`).
    citation : str
        Where the reference comes from (paper + table/figure/equation, the code, the
        formula, or the internal route); ``""`` means "as the case".
    caption : str
        Caption of ``table`` in the report (what it lists, units).

    Examples
    --------
    >>> o = Outcome("demo", "x", 1.0, 1.0, "m", "agrees", "exact", source="closed_form",
    ...             citation="x = 1")
    >>> o.passed, o.source
    (True, 'closed_form')
    """

    name: str
    quantity: str
    value: float | str | None
    reference: float | str | None
    unit: str
    verdict: str
    reason: str
    seconds: float | None = None
    expected_to_agree: bool | None = None
    table: list[dict[str, Any]] | None = None
    plot: Callable[[Path], None] | None = None
    source: str = ""
    citation: str = ""
    caption: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(
                f"Outcome.verdict must be one of {VERDICTS}, got {self.verdict!r} "
                f"(case {self.name!r}, quantity {self.quantity!r})"
            )
        if self.source and self.source not in SOURCES:
            raise ValueError(
                f"Outcome.source must be one of {SOURCES}, got {self.source!r} "
                f"(case {self.name!r}, quantity {self.quantity!r})"
            )
        self.verdict = verdict_for_source(self.verdict, self.source)

    @property
    def passed(self) -> bool:
        """True when the verdict is ``"agrees"`` or ``"trend agrees"``.

        Examples
        --------
        >>> Outcome("d", "x", 2.0, 1.0, "m", "disagrees", "off").passed
        False
        """
        return self.verdict in PASSING

    def to_json(self) -> dict[str, Any]:
        """JSON-safe dict with the keys of ``cases.json`` (see :func:`json_safe`).

        Examples
        --------
        >>> Outcome("d", "F", float("inf"), float("inf"), "-", "agrees", "both infinite",
        ...         seconds=0.5, expected_to_agree=True).to_json()["value"]
        'inf'
        """
        return {
            "name": self.name,
            "quantity": self.quantity,
            "value": json_safe(self.value),
            "reference": json_safe(self.reference),
            "unit": self.unit,
            "verdict": self.verdict,
            "source": self.source,
            "citation": self.citation,
            "reason": self.reason,
            "seconds": json_safe(self.seconds),
            "expected_to_agree": bool(self.expected_to_agree),
        }


def verdict_for_source(verdict: str, source: str) -> str:
    """The verdict a row of ``source`` may carry: an internal row's pass is ``"consistent"``.

    Only an independent reference (``published``, ``peer_code``, ``closed_form``) can be
    "agreed" with; an ``internal`` row that passes is *consistent*; ``""`` (source not set
    yet) and every other verdict pass through.

    Examples
    --------
    >>> verdict_for_source("agrees", "internal"), verdict_for_source("agrees", "published")
    ('consistent', 'agrees')
    >>> verdict_for_source("disagrees", "internal")
    'disagrees'
    """
    if source == "internal" and verdict in ("agrees", "trend agrees"):
        return "consistent"
    return verdict


def json_safe(x: Any) -> Any:
    """Convert a value to JSON-safe form.

    Finite numbers become Python ``int``/``float``; ``inf``, ``-inf`` and ``NaN`` become the
    strings ``"inf"``, ``"-inf"`` and ``"nan"`` (strict JSON has no such numbers); numpy
    scalars and arrays become Python numbers and lists; strings and ``None`` pass through.

    Examples
    --------
    >>> json_safe(np.float64(1.5)), json_safe(float("nan")), json_safe(-np.inf)
    (1.5, 'nan', '-inf')
    >>> json_safe(np.array([1.0, np.inf]))
    [1.0, 'inf']
    """
    if x is None or isinstance(x, (str, bool)):
        return x
    if isinstance(x, np.ndarray):
        return [json_safe(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    return str(x)


# --------------------------------------------------------------------------------------------
# Comparisons with stated tolerances
# --------------------------------------------------------------------------------------------
def rounding_tolerance(text: str) -> float:
    """Half a unit in the last printed digit of a number as printed in a paper.

    A value a paper prints as ``"40.8"`` is reproduced when ours rounds to it, i.e. lies
    within ±0.05.  Trailing zeros of an integer are taken as significant (``"1132"`` → 0.5).

    Parameters
    ----------
    text : str
        The number as printed (``"3.45e6"``, ``"0.077"``, ``"1132"``).

    Returns
    -------
    float
        The absolute rounding half-width, in the unit of the number.

    Examples
    --------
    >>> rounding_tolerance("40.8"), rounding_tolerance("1132"), rounding_tolerance("3.45e6")
    (0.05, 0.5, 5000.0)
    """
    t = text.strip().lower()
    mantissa, _, exponent = t.partition("e")
    try:
        exp = int(exponent) if exponent else 0
        float(mantissa)
    except ValueError:
        raise ValueError(f"rounding_tolerance: text must be a decimal number, got {text!r}") from None
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (exp - decimals)


def compare(
    name: str,
    quantity: str,
    value: float,
    reference: float,
    unit: str,
    *,
    rtol: float | None = None,
    atol: float | None = None,
    why: str,
    explain: str = "",
    expected_to_agree: bool | None = None,
    seconds: float | None = None,
    source: str = "",
    citation: str = "",
) -> Outcome:
    """Compare a value with a reference under a stated tolerance and return an :class:`Outcome`.

    The verdict is ``"agrees"`` when ``|value − reference| ≤ atol + rtol·|reference|``
    (both infinite with the same sign also agree), else ``"disagrees"``.  The reason states
    the difference, the tolerance and ``why`` that tolerance; ``explain`` is appended when
    the values disagree.

    Parameters
    ----------
    name, quantity, unit : str
        As in :class:`Outcome`.
    value, reference : float
        Ours and the reference, in ``unit``.
    rtol, atol : float, optional
        Relative and absolute tolerance (at least one must be given, both ≥ 0).
    why : str
        Why this tolerance (e.g. "the paper prints 3 significant digits").
    explain : str, optional
        The explanation shown when the values disagree.
    expected_to_agree : bool, optional
        Row-level override of the case's flag.
    seconds : float, optional
        Wall time of the row.
    source, citation : str, optional
        As in :class:`Outcome` (default: the case's).  With ``source="internal"`` a pass is
        written ``"consistent"``.

    Returns
    -------
    Outcome

    Examples
    --------
    >>> compare("demo", "g", 9.81, 9.8, "m/s^2", atol=0.05, why="printed to 0.1").verdict
    'agrees'
    >>> compare("demo", "g", 10.0, 9.8, "m/s^2", rtol=0.01, why="1 %").verdict
    'disagrees'
    """
    if rtol is None and atol is None:
        raise ValueError(f"compare({name!r}, {quantity!r}): give rtol and/or atol")
    rtol = 0.0 if rtol is None else float(rtol)
    atol = 0.0 if atol is None else float(atol)
    if rtol < 0 or atol < 0:
        raise ValueError(f"compare: tolerances must be >= 0, got rtol={rtol}, atol={atol}")
    v, r = float(value), float(reference)
    tol = atol + rtol * abs(r) if math.isfinite(r) else math.inf
    if math.isinf(v) or math.isinf(r):
        ok = v == r
        diff_txt = f"value {v}, reference {r}"
    elif math.isnan(v) or math.isnan(r):
        ok = False
        diff_txt = f"value {v}, reference {r} (NaN)"
    else:
        d = abs(v - r)
        ok = d <= tol
        rel = d / abs(r) if r != 0 else math.inf
        diff_txt = f"|diff| = {d:.4g} {unit} (rel {rel:.3g})"
    tol_txt = []
    if rtol:
        tol_txt.append(f"rtol {rtol:g}")
    if atol:
        tol_txt.append(f"atol {atol:g} {unit}")
    reason = f"{diff_txt} {'<=' if ok else '>'} tol ({' + '.join(tol_txt) or '0'}): {why}"
    if not ok and explain:
        reason += f". {explain}"
    return Outcome(
        name=name,
        quantity=quantity,
        value=v,
        reference=r,
        unit=unit,
        verdict="agrees" if ok else "disagrees",
        reason=reason,
        seconds=seconds,
        expected_to_agree=expected_to_agree,
        source=source,
        citation=citation,
    )


# --------------------------------------------------------------------------------------------
# Requirements and cases
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Requirement:
    """A prerequisite of a case (a package feature the case needs).

    Parameters
    ----------
    name : str
        Short name, e.g. ``"bonded-particle DEM"``.
    check : callable
        ``check() -> str | None``: ``None`` when available, else why not (e.g. the missing
        attribute).  Must be cheap and must not raise.
    provided_by : str
        Where it comes from, e.g. ``"the bonded DEM"``.
    missing_verdict : str
        Verdict of the case's rows while it is missing: ``"not run"`` (a declared future
        feature) or ``"error"`` (it should exist and its absence is a fault).

    Examples
    --------
    >>> r = Requirement("answer", lambda: None, "a test")
    >>> r.missing() is None
    True
    >>> Requirement("x", lambda: "no x", "a test").missing()
    'needs x (a test): no x'
    """

    name: str
    check: Callable[[], str | None]
    provided_by: str
    missing_verdict: str = "not run"

    def missing(self) -> str | None:
        """Return ``None`` when available, else the reason shown in the report.

        Examples
        --------
        >>> Requirement("y", lambda: 1 / 0, "a test").missing()
        'needs y (a test): check raised ZeroDivisionError: division by zero'
        """
        try:
            why = self.check()
        except Exception as exc:  # a check must never crash the job
            why = f"check raised {type(exc).__name__}: {exc}"
        if why is None:
            return None
        return f"needs {self.name} ({self.provided_by}): {why}"


@dataclass(frozen=True)
class Declared:
    """A row a case will produce, declared up front (shown when the case cannot run).

    Examples
    --------
    >>> Declared("damage ratio at 40 deg", 0.396, "-").quantity
    'damage ratio at 40 deg'
    """

    quantity: str
    reference: float | str | None
    unit: str


def _no_runs(tier: str) -> list[RunSpec]:
    return []


@dataclass(frozen=True)
class Case:
    """One validated claim.

    Parameters
    ----------
    name : str
        Unique identifier (``--case NAME``), lowercase with underscores/dots.
    claim : str
        One sentence: what rockboost claims.
    compares : str
        One of :data:`COMPARES` (e.g. ``"analytic vs paper"``).
    evaluate : callable
        ``evaluate(results, tier) -> list[Outcome]``; ``results`` maps each
        :class:`RunSpec` returned by ``runs(tier)`` to its :class:`validation.sweep.RunRecord`
        (``record.payload`` is the run's result, e.g. a ``dem.Result``).
    expected_to_agree : bool
        Whether every row should agree; if so, a row that does not fails the job.
    tier : {"fast", "full"}
        ``"fast"``: runs in both tiers; ``"full"``: only with ``--full``.
    runs : callable, optional
        ``runs(tier) -> list[RunSpec]``: independent DEM runs the case needs (default none).
    requires : tuple of Requirement
        Prerequisites; when one is missing the case is not evaluated and its ``declared``
        rows (or one row) get the requirement's ``missing_verdict``.
    declared : tuple of Declared
        Rows shown while the case cannot run.
    note : str
        Extra text for the report (assumptions, sources).
    source : str
        Default source of the case's rows (:data:`SOURCES`; a row may set its own).  The
        default ``"internal"`` is the one that never claims agreement.
    citation : str
        Default citation of the rows (paper + table/figure/equation, code, formula).

    Examples
    --------
    >>> c = Case("demo", "1 equals 1.", "analytic vs analytic",
    ...          lambda results, tier: [compare("demo", "one", 1.0, 1.0, "-", atol=0,
    ...                                         why="exact")], source="closed_form")
    >>> [o.verdict for o in run_case(c, {}, "fast")]
    ['agrees']
    >>> [o.verdict for o in run_case(replace(c, source="internal"), {}, "fast")]
    ['consistent']
    """

    name: str
    claim: str
    compares: str
    evaluate: Callable[[Mapping[RunSpec, Any], str], list[Outcome]]
    expected_to_agree: bool = True
    tier: str = "fast"
    runs: Callable[[str], list[RunSpec]] = _no_runs
    requires: tuple[Requirement, ...] = ()
    declared: tuple[Declared, ...] = ()
    note: str = ""
    source: str = "internal"
    citation: str = ""

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"Case {self.name!r}: source must be one of {SOURCES}, got {self.source!r}")
        if self.tier not in TIERS:
            raise ValueError(f"Case {self.name!r}: tier must be one of {TIERS}, got {self.tier!r}")
        if self.compares not in COMPARES:
            raise ValueError(
                f"Case {self.name!r}: compares must be one of {COMPARES}, got {self.compares!r}"
            )

    def in_tier(self, tier: str) -> bool:
        """Whether the case runs in ``tier`` (fast cases run in both tiers).

        Examples
        --------
        >>> Case("d", "c.", "analytic vs paper", lambda r, t: [], tier="full").in_tier("fast")
        False
        """
        if tier not in TIERS:
            raise ValueError(f"tier must be one of {TIERS}, got {tier!r}")
        return self.tier == "fast" or tier == "full"

    def missing(self) -> list[tuple[Requirement, str]]:
        """Requirements not met, with their reasons.

        Examples
        --------
        >>> Case("d", "c.", "analytic vs paper", lambda r, t: []).missing()
        []
        """
        out = []
        for req in self.requires:
            why = req.missing()
            if why is not None:
                out.append((req, why))
        return out


def rows_for_unavailable(case: Case, verdict: str, reason: str, seconds: float = 0.0) -> list[Outcome]:
    """Rows of a case that could not be evaluated (requirement missing, run failed, raised).

    One row per declared quantity, or a single row naming the case's claim.

    Examples
    --------
    >>> c = Case("d", "A claim.", "DEM vs paper", lambda r, t: [],
    ...          declared=(Declared("boost at 50 deg", 0.019, "-"),))
    >>> rows_for_unavailable(c, "not run", "needs the DEM")[0].reference
    0.019
    """
    rows = case.declared or (Declared(case.claim, None, "-"),)
    return [
        Outcome(
            name=case.name,
            quantity=d.quantity,
            value=None,
            reference=d.reference,
            unit=d.unit,
            verdict=verdict,
            reason=reason,
            seconds=seconds,
            expected_to_agree=case.expected_to_agree,
            source=case.source,
            citation=case.citation,
        )
        for d in rows
    ]


def run_case(case: Case, results: Mapping[RunSpec, Any], tier: str, run_seconds: float = 0.0) -> list[Outcome]:
    """Evaluate a case safely: never raises; failures become ``"error"`` rows.

    Requirements are checked first (missing → their ``missing_verdict``); the evaluation
    is timed; rows whose ``seconds`` is ``None`` get the case's time (evaluation plus
    ``run_seconds``, the wall time of its DEM runs); ``expected_to_agree``, ``source`` and
    ``citation`` are filled from the case where the row leaves them unset, and a passing
    ``internal`` row becomes ``"consistent"`` (:func:`verdict_for_source`).

    Parameters
    ----------
    case : Case
    results : Mapping[RunSpec, RunRecord]
        The records of the runs the case declared.
    tier : {"fast", "full"}
    run_seconds : float
        Wall time of the case's runs (added to each row's time).

    Returns
    -------
    list of Outcome

    Examples
    --------
    >>> def boom(results, tier):
    ...     raise NotImplementedError("boost_ratio")
    >>> rows = run_case(Case("b", "c.", "analytic vs paper", boom), {}, "fast")
    >>> rows[0].verdict, rows[0].reason
    ('error', 'NotImplementedError: boost_ratio')
    """
    missing = case.missing()
    if missing:
        verdict = "error" if any(r.missing_verdict == "error" for r, _ in missing) else "not run"
        return rows_for_unavailable(case, verdict, "; ".join(why for _, why in missing))
    t0 = time.perf_counter()
    try:
        rows = list(case.evaluate(results, tier))
        if not rows:
            raise RuntimeError("evaluate returned no outcome")
        for o in rows:
            if not isinstance(o, Outcome):
                raise TypeError(f"evaluate returned {type(o).__name__}, not Outcome")
    except Exception as exc:
        dt = time.perf_counter() - t0 + run_seconds
        msg = f"{type(exc).__name__}: {exc}"
        tb = traceback.extract_tb(exc.__traceback__)
        if tb and not isinstance(exc, NotImplementedError):
            last = tb[-1]
            msg += f" (at {Path(last.filename).name}:{last.lineno})"
        return rows_for_unavailable(case, "error", msg, dt)
    dt = time.perf_counter() - t0 + run_seconds
    out = []
    for o in rows:
        o = replace(o, name=o.name or case.name)
        if o.seconds is None:
            o.seconds = dt
        if o.expected_to_agree is None:
            o.expected_to_agree = case.expected_to_agree
        if not o.source:
            o.source = case.source
        if not o.citation:
            o.citation = case.citation
        o.verdict = verdict_for_source(o.verdict, o.source)
        out.append(o)
    return out


def failing(outcomes: Iterable[Outcome]) -> list[Outcome]:
    """Rows that make the job fail: expected to agree but not agreeing, and every ``"error"``.

    An error fails the job even in a case not expected to agree: a known disagreement is
    only documented when the comparison actually ran.  (``"not run"`` rows of a case not
    expected to agree do not fail: their prerequisite is missing.)

    Examples
    --------
    >>> rows = [Outcome("a", "x", 1, 2, "-", "disagrees", "r", expected_to_agree=False),
    ...         Outcome("b", "x", 1, 2, "-", "disagrees", "r", expected_to_agree=True),
    ...         Outcome("c", "x", None, 2, "-", "error", "boom", expected_to_agree=False)]
    >>> [o.name for o in failing(rows)]
    ['b', 'c']
    """
    return [o for o in outcomes if o.verdict == "error" or (o.expected_to_agree and not o.passed)]


# --------------------------------------------------------------------------------------------
# Reproducible randomness
# --------------------------------------------------------------------------------------------
def set_seed(seed: int) -> contextvars.Token[int]:
    """Set the job's base seed (``--seed``); returns a token for :func:`reset_seed`.

    Examples
    --------
    >>> tok = set_seed(7); get_seed()
    7
    >>> reset_seed(tok); get_seed() == DEFAULT_SEED
    True
    """
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return _SEED.set(int(seed))


def reset_seed(token: contextvars.Token[int]) -> None:
    """Undo :func:`set_seed`.

    Examples
    --------
    >>> reset_seed(set_seed(3))
    """
    _SEED.reset(token)


def get_seed() -> int:
    """The job's base seed.

    Examples
    --------
    >>> isinstance(get_seed(), int)
    True
    """
    return _SEED.get()


def rng(label: str) -> np.random.Generator:
    """A generator seeded from the job's base seed and ``label`` (independent streams per case).

    Examples
    --------
    >>> float(rng("demo").random()) == float(rng("demo").random())
    True
    """
    digest = hashlib.sha256(f"{get_seed()}:{label}".encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    """Call ``fn()`` and return ``(result, wall seconds)``.

    Examples
    --------
    >>> value, seconds = timed(lambda: 2 + 2)
    >>> value, seconds >= 0
    (4, True)
    """
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def fmt(x: Any, digits: int = 4) -> str:
    """Format a value for a report table (``digits`` significant digits; strings as is).

    Examples
    --------
    >>> fmt(1132.0381), fmt(0.0771234), fmt(float("inf")), fmt(None), fmt("1 : 2")
    ('1132', '0.07712', 'inf', '—', '1 : 2')
    """
    if x is None:
        return "—"
    if isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    v = float(x)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.{digits}g}"


def wall_text(seconds: float | None) -> str:
    """A duration as people write it: ``"0.4 s"``, ``"850 s"``, ``"14 min"``, ``"2.1 h"``.

    Examples
    --------
    >>> wall_text(0.0123), wall_text(3.46), wall_text(850.0), wall_text(None)
    ('0.01 s', '3.5 s', '850 s', '—')
    >>> wall_text(1000.0), wall_text(7560.0)
    ('17 min', '2.1 h')
    """
    if seconds is None or not math.isfinite(float(seconds)):
        return "—"
    s = float(seconds)
    if s < 0.095:
        return f"{s:.2f} s"
    if s < 10:
        return f"{s:.1f} s"
    if s < 999.5:
        return f"{s:.0f} s"
    if s < 5940:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


__all__: Sequence[str] = [
    "Case",
    "Declared",
    "Outcome",
    "Requirement",
    "RunSpec",
    "SOURCES",
    "VERDICTS",
    "compare",
    "failing",
    "fmt",
    "get_seed",
    "json_safe",
    "rng",
    "rounding_tolerance",
    "run_case",
    "rows_for_unavailable",
    "set_seed",
    "reset_seed",
    "timed",
    "verdict_for_source",
    "wall_text",
]
