"""Zhao et al. 2017 Table 2 "analytical" row vs the SI sector formula and the lab-frame model.

Zhao et al. (2017, Table 2) quote analytical boosts of 7.7 %, 17.9 %, 45.2 %, 129.6 % at
β = 50°–80°, attributed to De Blasio & Crosta (2015) "for an impact velocity of 20 m/s".
docs/model.md#zhao2017-table2-question explains why the SI sector formula cannot reproduce them:
its angular shape sin β (1 + sin β) / cos β is fixed, whatever constant v, M_f/M and ε are chosen.

Assumptions (stated, not fitted per angle): U = 20 m/s along the slope, ejection speed
v = U, M_f/M = 1, ε = 0.  A *single global factor* c (labelled so) is then fitted across the
four angles — least squares in log space, c = exp(mean ln(table/F)), which absorbs any
constant (v/U)(M_f/M)(1+ε) — to show that even the best constant leaves residuals far beyond
the table's rounding.  The same is done for the lab-frame model (ours; exact method).
This case is **not expected to agree** (a known finding); the 90° row (both infinite) is.

Finding: the lab-frame model with the same assumptions (no fitted parameter) comes within a few
per cent of the table at every angle (the rows say how close), so the paper's "analytical"
values behave like fragments ejected in the moving frame of the mass, not like the SI formula.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

import boost
from validation.core import Case, Outcome, compare, fmt, rounding_tolerance
from validation.reference import load_table, ref

NAME = "zhao2017_table2_analytic"
TABLE = "zhao2017_table2_momentum_boost"
IMPACT_SPEED = 20.0  # m/s, "an impact velocity of 20 m/s" (the table's header)
EJECTION_SPEED = IMPACT_SPEED  # assumption v = U
MASS_FRACTION = 1.0  # assumption M_f / M = 1
RESTITUTION = 0.0  # assumption eps = 0 (the SI's printed f(gamma))


def best_global_factor(model: np.ndarray, table: np.ndarray) -> tuple[float, np.ndarray]:
    """The single constant ``c`` minimising the log-space residuals of ``c·model`` vs ``table``.

    Parameters
    ----------
    model, table : ndarray
        Positive, finite values at the same angles.

    Returns
    -------
    c : float
        ``exp(mean(ln(table/model)))``.
    ratio : ndarray
        ``c·model/table`` per angle (1 everywhere would be a perfect shape).

    Examples
    --------
    >>> c, r = best_global_factor(np.array([1.0, 2.0]), np.array([2.0, 4.0]))
    >>> c, r.tolist()
    (2.0, [1.0, 1.0])
    """
    m, t = np.asarray(model, float), np.asarray(table, float)
    if m.shape != t.shape or not (np.all(m > 0) and np.all(t > 0)):
        raise ValueError(f"best_global_factor: need positive arrays of one shape, got {m}, {t}")
    c = float(np.exp(np.mean(np.log(t / m))))
    return c, c * m / t


def shape_text(values: np.ndarray) -> str:
    """Ratios to the first value, formatted ``"1 : 1.54 : ..."``.

    Examples
    --------
    >>> shape_text(np.array([2.0, 3.08, 10.7]))
    '1 : 1.54 : 5.35'
    """
    v = np.asarray(values, float)
    return " : ".join(f"{x:.3g}" for x in v / v[0])


def _models(slopes: np.ndarray) -> dict[str, np.ndarray]:
    sector = np.asarray(
        boost.boost_ratio(slopes, EJECTION_SPEED, IMPACT_SPEED, mass_fraction=MASS_FRACTION,
                          restitution=RESTITUTION),
        dtype=float,
    )
    lab = np.asarray(
        boost.lab_frame_boost_ratio(slopes, EJECTION_SPEED, IMPACT_SPEED, restitution=RESTITUTION,
                                    method="exact"),
        dtype=float,
    )
    return {"sector formula (SI Eq. 7)": sector, "lab-frame model (ours, exact)": lab}


def evaluate(results: Mapping[Any, Any], tier: str) -> list[Outcome]:
    """Compare both models with the table's analytic row, angle by angle, in shape, and scaled.

    Examples
    --------
    >>> rows = evaluate({}, "fast")
    >>> [o.verdict for o in rows if "sector formula (SI Eq. 7)" in o.quantity][:4]
    ['disagrees', 'disagrees', 'disagrees', 'disagrees']
    """
    t = load_table(TABLE)
    finite = [r for r in t.rows if math.isfinite(float(r["analytic_ratio"]))]
    slopes = np.array([float(r["slope_deg"]) for r in finite])
    refs = [ref(TABLE, slope_deg=r["slope_deg"], column="analytic_ratio") for r in finite]
    table = np.array([r.value for r in refs])
    # rounding of the printed ratios (3 digits) -> relative tolerance per angle
    rel_round = np.array([rounding_tolerance(r.text) / r.value for r in refs])
    assumptions = f"U={IMPACT_SPEED:g} m/s, v=U, M_f/M={MASS_FRACTION:g}, eps={RESTITUTION:g}"
    rows: list[Outcome] = []
    detail: list[dict[str, Any]] = []
    models = _models(slopes)
    fits: dict[str, tuple[float, np.ndarray]] = {}
    for label, vals in models.items():
        c, ratio = best_global_factor(vals, table)
        fits[label] = (c, ratio)
        for b, v, r, tol in zip(slopes, vals, refs, rel_round, strict=True):
            rows.append(
                compare(
                    NAME, f"{label}: boost at {b:g} deg", float(v), r.value, "-",
                    rtol=float(tol),
                    why=f"table rounding (3 digits); {assumptions}; ref {r.cite()}",
                    explain=f"factor {fmt(v / r.value, 3)} off; see the shape rows",
                    expected_to_agree=False,
                )
            )
        # angular shape: the 80/50 ratio, tolerance = the table's rounding, propagated
        worst_raw = float(np.max(np.abs(vals / table - 1.0)))
        if label.startswith("sector"):
            shape_note = ("Independent of any constant v, M_f/M, eps (they scale F, not its shape): no "
                          "constant choice reproduces the table (docs/model.md#zhao2017-table2-question)")
        else:
            shape_note = (f"With no fitted parameter this model is within {fmt(100 * worst_raw, 2)} % of the "
                          "table at every angle: the paper's main-text numbers behave like fragments ejected "
                          "in the moving frame at v = U, not like the SI formula; the remaining few-% "
                          "differences exceed the table's rounding (their v, eps or rounding of inputs may differ)")
        rows.append(
            Outcome(
                NAME, f"{label}: shape F(80)/F(50) [ratios at 50:60:70:80 deg]",
                float(vals[-1] / vals[0]), float(table[-1] / table[0]), "-",
                "agrees" if abs(vals[-1] / vals[0] / (table[-1] / table[0]) - 1)
                <= rel_round[0] + rel_round[-1] else "disagrees",
                f"model shape {shape_text(vals)} vs table {shape_text(table)}; tolerance "
                f"{fmt(rel_round[0] + rel_round[-1], 2)} (table rounding). {shape_note}",
                expected_to_agree=False,
            )
        )
        worst = float(np.max(np.abs(ratio - 1.0)))
        rows.append(
            Outcome(
                NAME, f"{label} x best single global factor c: worst |c F/table - 1|",
                worst, 0.0, "-",
                "agrees" if worst <= float(np.max(rel_round)) else "disagrees",
                f"ONE global factor c = {fmt(c, 4)} fitted across all four angles (log least "
                f"squares; not per angle): c F/table = {', '.join(fmt(x, 3) for x in ratio)} at "
                f"{', '.join(f'{b:g}' for b in slopes)} deg; rms log residual "
                f"{fmt(float(np.sqrt(np.mean(np.log(ratio) ** 2))), 3)}. "
                + ("Even the best constant misses by far more than the table's rounding: with this "
                   "formula the paper's main text would need angle-dependent inputs"
                   if label.startswith("sector") else
                   "A constant barely helps: the shape, not the scale, carries the residual"),
                expected_to_agree=False,
            )
        )
    for i, b in enumerate(slopes):
        row: dict[str, Any] = {"slope (deg)": f"{b:g}", "table analytic": refs[i].text}
        for label, vals in models.items():
            short = label.split(" (")[0]
            row[short] = fmt(vals[i], 4)
            row[f"c x {short}"] = fmt(fits[label][0] * vals[i], 4)
        detail.append(row)

    # 90 degrees: no horizontal momentum before impact, the ratio is infinite
    r90 = ref(TABLE, slope_deg="90", column="analytic_ratio")
    f90 = float(boost.boost_ratio(90.0, EJECTION_SPEED, IMPACT_SPEED, mass_fraction=MASS_FRACTION,
                                  restitution=RESTITUTION))
    rows.append(
        Outcome(
            NAME, "sector formula: boost at 90 deg (U_x = 0)", f90, r90.value, "-",
            "agrees" if math.isinf(f90) and math.isinf(r90.value) else "disagrees",
            "both infinite: no horizontal momentum before impact (the API must return inf, "
            f"not a huge finite number or NaN); ref {r90.cite()}",
            expected_to_agree=True,
        )
    )

    def plot(path: Path) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(slopes, table, "ko", label="Zhao 2017 Table 2, analytic row")
        for (label, vals), mk in zip(models.items(), ("s", "^"), strict=True):
            c = fits[label][0]
            ax.plot(slopes, vals, mk + "--", label=f"{label}")
            ax.plot(slopes, c * vals, mk + ":", label=f"c x {label.split(' (')[0]}, c={c:.3g} (one global factor)")
        ax.set_yscale("log")
        ax.set_xlabel("slope angle β (deg)")
        ax.set_ylabel("momentum boost ΔP_x / P_x (-)")
        ax.set_title(f"Table 2 analytic row vs models ({assumptions})", fontsize=8)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)

    rows[0].table = detail
    rows[0].caption = ("Zhao 2017 Table 2 analytical row against the sector formula (SI Eq. 7) and "
                       f"the lab-frame model, each also scaled by one global factor c ({assumptions}).")
    rows[0].plot = plot
    return rows


CASES = [
    Case(
        name=NAME,
        claim="The SI sector formula cannot reproduce the angular shape of Zhao et al. 2017's quoted "
        "analytical boosts with any constant inputs; the lab-frame model (v = U, nothing fitted) comes close.",
        compares="analytic vs paper",
        evaluate=evaluate,
        expected_to_agree=False,
        source="published",
        citation="Zhao 2017 Table 2 (analytical row)",
        note="Known finding (docs/model.md#zhao2017-table2-question): the rows disagree by design of the comparison; the "
        "case fails the job only if the 90-degree limit is wrong.",
    )
]
