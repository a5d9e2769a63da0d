"""What accuracy costs in time: throughput and accuracy of the boost closed forms.

Prints one table: vectorised evaluations per second (best of several repeats, one process,
one thread) of

* ``boost.boost_ratio`` -- fused Numba kernel (the public path for large arrays) and the NumPy
  reference path, on ``n_points`` random inputs;
* ``boost.lab_frame_boost_ratio`` (lab-frame model, ours) by each method: ``exact`` on
  ``n_points`` inputs, ``quad`` on fewer (with the sector boundaries passed as ``points``, and
  adaptive without them at several tolerances), ``mc`` at several sample counts;
* ``boost.powerlaw_moment(n, K, alpha, A, gamma, m_min, m_max)`` (skipped, with a message, while
  it raises ``NotImplementedError``),

each with the accuracy it reached: for the closed forms the max relative error against a
50-digit mpmath evaluation on a subsample; for ``quad`` and ``mc`` the max / median relative
error against ``method="exact"``, and for ``mc`` also the median reported standard error.

Inputs of the lab-frame rows: slope 1-89 deg, U 5-50 m/s, r = U_x / v uniform in 0.01-0.99
(all fragments faster than the mass, well-conditioned), restitution 0-1.

Run ``python benchmarks/bench_boost.py [--quick] [--n N]``; reuse with :func:`run`.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import mpmath as mp
import numpy as np
from _common import best_time, describe_machine

import boost
from boost import sectors

N_REF = 200  # subsample size of the 50-digit accuracy checks


def _inputs(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    b = rng.uniform(1.0, 89.0, n)
    u = rng.uniform(5.0, 50.0, n)
    r = rng.uniform(0.01, 0.99, n)
    v = u * np.sin(np.deg2rad(90.0 - b)) / r
    return {"slope": b, "v": v, "u": u, "eps": rng.uniform(0.0, 1.0, n),
            "mf": rng.uniform(0.0, 1.0, n)}


def _mp_boost_ratio(b: float, v: float, u: float, mf: float, eps: float) -> mp.mpf:
    x = mp.mpf(b) * mp.pi / 180
    s = mp.sin(x)
    return mp.mpf(mf) * mp.mpf(v) * (1 + mp.mpf(eps)) * s * (1 + s) / (2 * mp.pi * mp.mpf(u)
                                                                       * mp.cos(x))


def _mp_lab(b: float, v: float, u: float, eps: float) -> mp.mpf:
    x = mp.mpf(b) * mp.pi / 180
    s = mp.sin(x)
    r = mp.mpf(u) * mp.cos(x) / mp.mpf(v)
    a = mp.asin(r * s)
    bb = mp.acos(r) + x
    integral = mp.cos(a) - mp.cos(bb) - r * s * (bb - a)
    return (1 + mp.mpf(eps)) * s * integral / (2 * mp.pi * r)


def _mp_moment(n: float, k: float, alpha: float, a: float, gam: float, c: float,
               cc: float) -> mp.mpf:
    s = 1 - mp.mpf(alpha) - mp.mpf(n) * mp.mpf(gam)
    pref = mp.mpf(k) * mp.mpf(a) ** mp.mpf(n)
    if s == 0:
        return pref * mp.log(mp.mpf(cc) / mp.mpf(c))
    return pref * (mp.mpf(cc) ** s - mp.mpf(c) ** s) / s


def _max_rel_vs_mp(got: np.ndarray, ref: list[mp.mpf]) -> float:
    with mp.workdps(50):
        return float(max(abs(mp.mpf(float(g)) / r - 1) for g, r in zip(got, ref, strict=True)))


def _row(function: str, method: str, n_points: int, n_samples: int | None, seconds: float,
         error: float, error_kind: str) -> dict[str, Any]:
    return {"function": function, "method": method, "n_points": n_points,
            "n_samples": n_samples, "seconds": seconds, "evals_per_s": n_points / seconds,
            "error": error, "error_kind": error_kind}


def run(n_points: int = 1_000_000, quick: bool = False, seed: int = 0) -> list[dict[str, Any]]:
    """Measure throughput and accuracy; return one dict per table row.

    Parameters
    ----------
    n_points : int
        Array size of the vectorised closed-form rows (``quad`` uses ``n_points/500``, at least
        50, at most 2000; ``mc`` keeps ``points x samples`` near 2e7, 2e6 if ``quick``).
    quick : bool
        Fewer repeats, smaller Monte-Carlo and quadrature batches (for tests and CI).
    seed : int
        Seed of the random inputs and of the Monte-Carlo draws.

    Returns
    -------
    list of dict
        Keys ``function, method, n_points, n_samples, seconds`` (best wall time of one
        vectorised call), ``evals_per_s``, ``error``, ``error_kind``.

    Examples
    --------
    >>> rows = run(n_points=20_000, quick=True)
    >>> sorted({r["method"].split()[0] for r in rows if r["function"] == "lab_frame_boost_ratio"})
    ['exact', 'mc', 'quad']
    >>> all(r["evals_per_s"] > 0 for r in rows)
    True
    """
    repeats = 3 if quick else 7
    x = _inputs(n_points, seed)
    idx = np.linspace(0, n_points - 1, min(N_REF, n_points)).astype(int)
    rows: list[dict[str, Any]] = []

    # --- sector formula -------------------------------------------------------------------
    args = (x["slope"], x["v"], x["u"], x["mf"], x["eps"])
    boost.boost_ratio(*args)                                 # compile / warm up the kernel
    with mp.workdps(50):
        ref = [_mp_boost_ratio(*(float(a[i]) for a in args)) for i in idx]
    for method, fn in (("numba kernel", boost.boost_ratio),
                       ("numpy", sectors._boost_ratio_numpy)):
        got = np.asarray(fn(*args))
        t = best_time(lambda fn=fn: fn(*args), repeats, 0.2)
        rows.append(_row("boost_ratio", method, n_points, None, t,
                         _max_rel_vs_mp(got[idx], ref), "max rel err vs mpmath-50"))

    # --- lab-frame model, exact -----------------------------------------------------------
    largs = (x["slope"], x["v"], x["u"], x["eps"])
    exact = np.asarray(boost.lab_frame_boost_ratio(*largs))
    with mp.workdps(50):
        ref = [_mp_lab(*(float(a[i]) for a in largs)) for i in idx]
    t = best_time(lambda: boost.lab_frame_boost_ratio(*largs), repeats, 0.2)
    rows.append(_row("lab_frame_boost_ratio", "exact", n_points, None, t,
                     _max_rel_vs_mp(exact[idx], ref), "max rel err vs mpmath-50"))

    # --- lab-frame model, quad ------------------------------------------------------------
    nq = int(min(2000, max(50, n_points // 500)))
    if quick:
        nq = min(nq, 200)
    q_args = tuple(a[:nq] for a in largs)
    boost.lab_frame_boost_ratio(*(a[:2] for a in q_args), method="quad")   # warm up (import)
    quad_cases = [(True, 1e-12)] + [(False, tol) for tol in (1e-3, 1e-6, 1e-10)]
    for use_points, rtol in quad_cases:
        kw = {"method": "quad", "rtol": rtol, "quad_points": use_points}
        q = np.asarray(boost.lab_frame_boost_ratio(*q_args, **kw))
        t = best_time(lambda kw=kw: boost.lab_frame_boost_ratio(*q_args, **kw), 1)
        err = float(np.max(np.abs(q / exact[:nq] - 1.0)))
        label = f"quad rtol={rtol:g}" + (" +points" if use_points else " adaptive")
        rows.append(_row("lab_frame_boost_ratio", label, nq, None, t, err,
                         "max rel err vs exact"))

    # --- lab-frame model, Monte Carlo -----------------------------------------------------
    budget = 2_000_000 if quick else 20_000_000
    sample_counts = (100, 1_000, 10_000) if quick else (100, 1_000, 10_000, 100_000)
    for ns in sample_counts:
        npts = int(max(20, min(n_points, budget // ns)))
        m_args = tuple(a[:npts] for a in largs)
        rng = np.random.default_rng(seed + ns)
        t0 = time.perf_counter()
        est = boost.lab_frame_boost_ratio(*m_args, method="mc", n_samples=ns, rng=rng,
                                          return_error=True)
        t = time.perf_counter() - t0
        rel = np.abs(est.value / exact[:npts] - 1.0)
        rse = np.median(est.error / exact[:npts])
        rows.append(_row("lab_frame_boost_ratio", "mc", npts, ns, t, float(np.median(rel)),
                         f"median rel err vs exact (median rel std err {rse:.2g})"))

    # --- power-law moment ---------------------------------------------------------------
    rng = np.random.default_rng(seed + 1)
    alpha = rng.uniform(0.0, 2.0, n_points)
    alpha[: n_points // 10] = 0.8 + rng.uniform(-1e-9, 1e-9, n_points // 10)  # s ~ 0
    pw = (1.0, 1.0, alpha, 10.0, 0.2, 1.0, 1e6)   # n, K, alpha, A, gamma, m_min, m_max
    try:
        got = np.asarray(boost.powerlaw_moment(*pw))
    except NotImplementedError as exc:
        print(f"[skip] boost.powerlaw_moment raises NotImplementedError ({exc}); row omitted")
    else:
        with mp.workdps(50):
            ref = [_mp_moment(1.0, 1.0, float(alpha[i]), 10.0, 0.2, 1.0, 1e6) for i in idx]
        t = best_time(lambda: boost.powerlaw_moment(*pw), repeats, 0.2)
        rows.append(_row("powerlaw_moment", "closed form", n_points, None, t,
                         _max_rel_vs_mp(got[idx], ref), "max rel err vs mpmath-50"))
    return rows


def format_table(rows: list[dict[str, Any]]) -> str:
    """Render :func:`run`'s rows as a fixed-width text table.

    Examples
    --------
    >>> print(format_table([_row("f", "m", 10, None, 1e-3, 1e-16, "max rel err")]))
    ... # doctest: +NORMALIZE_WHITESPACE
    function  method  N  samples  evals/s  s/call  error  (kind)
    f  m  10  -  1.00e+04  1.00e-03  1.0e-16  max rel err
    """
    head = ("function", "method", "N", "samples", "evals/s", "s/call", "error", "(kind)")
    body = [(r["function"], r["method"], str(r["n_points"]),
             "-" if r["n_samples"] is None else f"{r['n_samples']:g}",
             f"{r['evals_per_s']:.2e}", f"{r['seconds']:.2e}", f"{r['error']:.1e}",
             r["error_kind"]) for r in rows]
    widths = [max(len(str(c)) for c in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(line, widths, strict=True)).rstrip()
             for line in (head, *body)]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point: print the machine, N and the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000, help="array size (default 1e6)")
    p.add_argument("--quick", action="store_true", help="smaller batches, fewer repeats")
    a = p.parse_args(argv)
    print(describe_machine())
    print(f"N = {a.n:,} points per vectorised call; single process, single thread; "
          f"best of repeats (quad/mc: one call)")
    rows = run(n_points=a.n, quick=a.quick)
    print(format_table(rows))


if __name__ == "__main__":
    main()
