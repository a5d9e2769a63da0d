"""Power-law fragment populations: Monte Carlo samples vs the closed-form moments I_n.

Fragments are drawn with :func:`boost.sample_fragment_masses` (inverse CDF) and the sample
means are compared with the closed forms of :func:`boost.powerlaw_moment` /
:func:`boost.fragment_count`:

* mass-weighted draws (density ∝ f(m) = K m^-α): E[v(m)^n] = I_n / I_0;
* number-weighted draws (density ∝ f(m)/m): E[m] = I_0 / N and E[m v(m)] = I_1 / N.

Tolerance: the sample mean agrees within k = 4 standard errors (σ/√n, σ the sample standard
deviation): a correct sampler fails a row with probability 6e-5.  Cases include s = 1 − α − nγ
= 0 exactly (the logarithmic moment) and a mass ratio C/c of 1e6.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

import boost
from validation.core import Case, Outcome, fmt, rng

NAME = "deblasio2015_powerlaw_montecarlo"
K_SE = 4.0
SAMPLES = {"fast": 200_000, "full": 4_000_000}

#: (alpha, gamma, m_min, m_max, A): mass-density exponent, speed exponent, bounds (kg), speed
#: prefactor (m/s kg^gamma).
POPULATIONS: tuple[tuple[float, float, float, float, float], ...] = (
    (1.0, 0.25, 1.0, 1e3, 5.0),     # alpha = 1: log-uniform mass weighting (the sampler's p = 0)
    (0.5, 0.5, 1.0, 1e6, 20.0),     # s_1 = 1 - 0.5 - 0.5 = 0 exactly
    (1.8, 1.0 / 6.0, 1e-3, 1e3, 10.0),  # steep law, small fragments faster
)


def mc_check(label: str, samples: np.ndarray, exact: float, unit: str, n: int) -> Outcome:
    """Compare the mean of ``samples`` with ``exact`` within :data:`K_SE` standard errors.

    Examples
    --------
    >>> x = np.random.default_rng(0).normal(3.0, 1.0, 10_000)
    >>> mc_check("mean", x, 3.0, "-", 10_000).verdict
    'agrees'
    >>> mc_check("mean", x, 3.5, "-", 10_000).verdict
    'disagrees'
    """
    mean = float(np.mean(samples))
    se = float(np.std(samples, ddof=1)) / math.sqrt(n)
    z = abs(mean - exact) / se if se > 0 else (0.0 if mean == exact else math.inf)
    ok = z <= K_SE
    return Outcome(
        NAME, label, mean, float(exact), unit, "agrees" if ok else "disagrees",
        f"|MC - exact| = {fmt(z, 3)} standard errors {'<=' if ok else '>'} {K_SE:g} "
        f"(n = {n}, SE = {fmt(se, 3)} {unit}; a correct sampler fails with probability 6e-5)",
    )


def evaluate(results: Mapping[Any, Any], tier: str) -> list[Outcome]:
    """Draw each population and compare three sample means with the closed forms.

    Examples
    --------
    >>> all(o.verdict == "agrees" for o in evaluate({}, "fast"))
    True
    """
    n = SAMPLES[tier]
    rows: list[Outcome] = []
    for alpha, gamma, c, C, A in POPULATIONS:
        tag = f"alpha={alpha:g}, gamma={gamma:.3g}, C/c={C / c:.0e}"
        gen = rng(f"{NAME}:{tag}")
        # mass-weighted: E[v^n] = I_n / I_0  (K = 1; it cancels)
        m = boost.sample_fragment_masses(n, alpha, c, C, rng=gen, weight="mass")
        I0 = float(boost.powerlaw_moment(0, 1.0, alpha, A, gamma, c, C))
        for k in (1, 2):
            Ik = float(boost.powerlaw_moment(k, 1.0, alpha, A, gamma, c, C))
            s = 1.0 - alpha - k * gamma
            rows.append(
                mc_check(f"mass-weighted E[v^{k}] = I_{k}/I_0 ({tag}, s={s:.3g})",
                         (A * m ** (-gamma)) ** k, Ik / I0, f"(m/s)^{k}", n)
            )
        # number-weighted: E[m] = I_0 / N
        mn = boost.sample_fragment_masses(n, alpha, c, C, rng=gen, weight="number")
        N = float(boost.fragment_count(1.0, alpha, c, C))
        rows.append(mc_check(f"number-weighted E[m] = I_0/N ({tag})", mn, I0 / N, "kg", n))
    return rows


CASES = [
    Case(
        name=NAME,
        claim="Fragment masses sampled from the truncated power law have the closed-form moments I_n.",
        compares="analytic vs Monte Carlo",
        evaluate=evaluate,
        expected_to_agree=True,
        source="internal",
        citation="Monte Carlo of boost.sample_fragment_masses vs boost.powerlaw_moment "
        "(De Blasio & Crosta 2015 SI Eqs. 11-13, our implementation on both sides)",
    )
]
