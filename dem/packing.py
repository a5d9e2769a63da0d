"""Dense polydisperse disk packings of a rectangle, and bonds between touching disks.

Frame and units
---------------
Everything is in the **block frame** (SI, metres): ``u`` runs along the block's
length from its front (u = 0, the downslope end, nearest the kink once the block is
mapped with :func:`dem.geometry.place_on_slope`) to its rear (u = ``length``); ``v``
runs along its height from the base (v = 0, the face lying on the slope) to the top
(v = ``height``).  Every disk lies inside the rectangle [0, length] × [0, height].

Method ``"tangency"`` (default): constructive packing by tangency
-------------------------------------------------------------------
An open-front variant of the constructive "disk packing by tangency" algorithm of
Feng, Han & Owen (2003, *Int. J. Numer. Meth. Eng.* 56): the packing grows upward
from the base.  The *front* is the chain of disks (and the left, right and bottom
walls) forming the upper envelope of the disks placed so far; neighbours in the chain
always touch.  Each new disk, with its radius drawn beforehand, is placed at the
**lowest** position where it touches two neighbouring front elements (disk–disk,
disk–wall or the two corners) without overlapping anything.  When the position
tangent to a pair (a, b) overlaps a front element c, the pair is widened to (a, c) or
(c, b) and the disks in between leave the front (they are buried), as in Feng et al.
Once the next disk fits nowhere below ``height``, the remaining room under the top is
filled with disks of radius ``r_min`` (each draw that does not fit is replaced by one
``r_min`` disk), until not even an ``r_min`` disk fits; this makes the top edge about
as tight as the base, at the price of a slight excess of ``r_min`` disks in the top
layer.  Every disk is placed touching two front elements (disks or walls); the
packing's touching graph is connected (tested), ready for bonding with a small gap
tolerance; overlaps are at the
round-off level (≤ 1e-9 of the smaller radius by construction).

Why this method: it is deterministic given the drawn radii, needs no dynamic
relaxation (so no residual overlaps to remove and no tuning), and runs in
O(N · front length) with a cell grid for the overlap tests.  Its packing is random
(not ordered) for a polydisperse radius distribution, and dense.  Measured
(``benchmarks/bench_packing.py``, one core, after the Numba compile; length/height 2;
porosity over the whole rectangle, wall gaps included):

=====================  ========  ========  ========
r_max / r_min          disks     porosity  time (s)
=====================  ========  ========  ========
3 (Zhao 0.75–2.25 mm)  1,025     0.173     0.01
3                      20,415    0.154     0.6
3                      101,885   0.148     7.0
5 (Lin 0.1–0.5 mm)     1,139     0.156     0.01
5                      21,218    0.138     0.6
5                      104,769   0.131     7.1
1.5                    ~1e3–1e5  0.20–0.175
=====================  ========  ========  ========

(2D random packings of polydisperse disks: porosity ~0.15–0.2; wider radius ranges
pack denser, small disks filling the holes.)  The Lin et al. (2022) block
(94 mm × 45 mm, r 0.1–0.5 mm) gets ~11,700 disks (the paper's PFC2D block: 11,812).

Method ``"hex"``: a hexagonal lattice of spacing 2 ``r_max`` (rows along u), radii
drawn in [r_min, r_max]: ordered; porosity ≈ 0.093 plus the edge gaps when
``r_min == r_max`` (the disks touch), looser with polydispersity (the disks no longer
touch: bond them with a gap tolerance ≥ 2 (r_max − r_min)).

Radii are drawn **uniformly in radius** in [r_min, r_max] (``distribution="uniform"``,
the PFC/ESyS convention for a radius range), or uniformly in area
(``"uniform_area"``, p(r) ∝ r).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from dem.neighbours import build_pair_list

__all__ = ["Packing", "coordination_number", "dense_block", "make_bonds"]

_METHODS = ("tangency", "hex")
_DISTRIBUTIONS = ("uniform", "uniform_area")
#: porosity assumed when inflating radii for ``target_porosity`` (tangency)
_DENSE_REF = {"tangency": 0.16}

# front element ids of the walls (disks are >= 0)
_LW = -1
_RW = -2
_BOT = -3


@dataclass(frozen=True, eq=False)
class Packing:
    """A disk packing of the rectangle [0, length] × [0, height] (block frame, SI).

    Attributes
    ----------
    u, v : ndarray of float64, shape (n,)
        Disk centres (m): ``u`` along the length from the front (u = 0), ``v`` along
        the height from the base (v = 0).
    r : ndarray of float64, shape (n,)
        Radii (m), all in [r_min, r_max].
    length, height : float
        The rectangle (m).
    r_min, r_max : float
        The radius range (m).
    porosity : float
        1 − Σ π r² / (length · height).
    method : str
        ``"tangency"`` or ``"hex"``.
    distribution : str
        Radius distribution (``"uniform"`` in radius or ``"uniform_area"``).
    seed : int or None
        The integer seed when one was given, else None (a Generator was passed).
    rng_state : dict
        ``rng.bit_generator.state`` at entry: ``np.random.default_rng()`` with
        ``bit_generator.state = rng_state`` reproduces the packing.
    target_porosity : float or None
        The requested porosity, if any (the achieved one is ``porosity``).
    """

    u: np.ndarray
    v: np.ndarray
    r: np.ndarray
    length: float
    height: float
    r_min: float
    r_max: float
    porosity: float
    method: str
    distribution: str
    seed: int | None
    rng_state: dict[str, Any] = field(repr=False)
    target_porosity: float | None = None

    @property
    def n(self) -> int:
        """Number of disks."""
        return int(self.u.shape[0])

    @property
    def packing_fraction(self) -> float:
        """Σ π r² / (length · height) = 1 − porosity."""
        return 1.0 - self.porosity

    def __repr__(self) -> str:
        return (f"Packing(n={self.n}, length={self.length:g}, height={self.height:g}, "
                f"r=[{self.r_min:g}, {self.r_max:g}], porosity={self.porosity:.4f}, "
                f"method={self.method!r}, seed={self.seed})")


# ------------------------------------------------------------------ numba kernel
@njit(cache=True)
def _tangent(a, b, rr, u, v, r, length):
    """Centre of a disk of radius rr touching front elements a then b, on the outer
    (left of a → b) side.  Returns (ok, pu, pv)."""
    if a >= 0 and b >= 0:
        ax, ay = u[a], v[a]
        dx = u[b] - ax
        dy = v[b] - ay
        d = math.sqrt(dx * dx + dy * dy)
        da = r[a] + rr
        db = r[b] + rr
        if d <= 0.0 or d > da + db:
            return False, 0.0, 0.0
        ex = dx / d
        ey = dy / d
        xx = (d * d + da * da - db * db) / (2.0 * d)
        hh = da * da - xx * xx
        if hh < 0.0:
            hh = 0.0
        h = math.sqrt(hh)
        return True, ax + xx * ex - h * ey, ay + xx * ey + h * ex
    if a == _LW and b == _BOT:
        return True, rr, rr
    if a == _BOT and b == _RW:
        return True, length - rr, rr
    if a == _LW and b >= 0:
        px = rr
        dx = px - u[b]
        dd = (r[b] + rr) ** 2 - dx * dx
        if dd < 0.0:
            return False, 0.0, 0.0
        return True, px, v[b] + math.sqrt(dd)
    if a >= 0 and b == _RW:
        px = length - rr
        dx = px - u[a]
        dd = (r[a] + rr) ** 2 - dx * dx
        if dd < 0.0:
            return False, 0.0, 0.0
        return True, px, v[a] + math.sqrt(dd)
    if a >= 0 and b == _BOT:
        dy = rr - v[a]
        dd = (r[a] + rr) ** 2 - dy * dy
        if dd < 0.0:
            return False, 0.0, 0.0
        return True, u[a] + math.sqrt(dd), rr
    if a == _BOT and b >= 0:
        dy = rr - v[b]
        dd = (r[b] + rr) ** 2 - dy * dy
        if dd < 0.0:
            return False, 0.0, 0.0
        return True, u[b] - math.sqrt(dd), rr
    return False, 0.0, 0.0


@njit(cache=True)
def _overlap(e, pu, pv, rr, u, v, r, length):
    """Overlap depth (m) of a disk (pu, pv, rr) with front element e (< 0: none)."""
    if e >= 0:
        dx = pu - u[e]
        dy = pv - v[e]
        return rr + r[e] - math.sqrt(dx * dx + dy * dy)
    if e == _LW:
        return rr - pu
    if e == _RW:
        return pu + rr - length
    return rr - pv


@njit(cache=True)
def _deepest(pu, pv, rr, a, b, u, v, r, length, head, nxt, ncx, ncy, cs, tol):
    """The element overlapping a disk (pu, pv, rr) most deeply, ignoring a and b.

    Returns (kind, elem): kind 0 = free, 1 = overlaps elem (a disk or wall id)."""
    best = tol
    elem = 0
    kind = 0
    # walls (the bottom only matters while it is in the front; checked by caller)
    w = rr - pu
    if w > best and a != _LW and b != _LW:
        best = w
        elem = _LW
        kind = 1
    w = pu + rr - length
    if w > best and a != _RW and b != _RW:
        best = w
        elem = _RW
        kind = 1
    w = rr - pv
    if w > best and a != _BOT and b != _BOT:
        best = w
        elem = _BOT
        kind = 1
    cx = int(pu / cs)
    cy = int(pv / cs)
    for gx in range(max(cx - 1, 0), min(cx + 2, ncx)):
        for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            j = head[gx * ncy + gy]
            while j >= 0:
                if j != a and j != b:
                    dx = pu - u[j]
                    dy = pv - v[j]
                    s = rr + r[j]
                    d2 = dx * dx + dy * dy
                    if d2 < (s - best) * (s - best):
                        ov = s - math.sqrt(d2)
                        if ov > best:
                            best = ov
                            elem = j
                            kind = 1
                j = nxt[j]
    return kind, elem


@njit(cache=True)
def _pack_tangency(length, height, rbuf, r_min, r_max, u, v, r):
    """Fill u, v, r; returns (n placed, n draws used, status) — status 1 when the
    radius buffer ran out before the rectangle was full."""
    cap = u.shape[0]
    cs = 2.0 * r_max
    ncx = int(length / cs) + 1
    ncy = int(height / cs) + 1
    head = np.full(ncx * ncy, -1, dtype=np.int64)
    nxt = np.full(cap, -1, dtype=np.int64)
    front = np.empty(cap + 3, dtype=np.int64)
    pos = np.full(cap, -1, dtype=np.int64)
    front[0] = _LW
    front[1] = _BOT
    front[2] = _RW
    nf = 3
    pos_bot = 1
    tol = 1e-10 * r_min
    n = 0
    idraw = 0
    top_mode = False
    while True:
        if n >= cap or idraw >= rbuf.shape[0]:
            return n, idraw, 1
        rr = rbuf[idraw]
        idraw += 1
        placed = False
        for attempt in range(2):
            if attempt == 1:
                if rr <= r_min:
                    break
                rr = r_min
                top_mode = True
            best_v = np.inf
            best_ka = -1
            best_kb = -1
            best_u = 0.0
            for k in range(nf - 1):
                ok, pu, pv = _tangent(front[k], front[k + 1], rr, u, v, r, length)
                if not ok or pv >= best_v or pv + rr > height * (1.0 + 1e-12):
                    continue
                ka = k
                kb = k + 1
                # validate, widening the pair over overlapped front elements: first
                # against the front neighbours of the pair (cheap), then the full grid
                valid = False
                for _it in range(64):
                    dl = -1.0
                    dr = -1.0
                    if ka >= 1:
                        dl = _overlap(front[ka - 1], pu, pv, rr, u, v, r, length)
                    if kb + 1 < nf:
                        dr = _overlap(front[kb + 1], pu, pv, rr, u, v, r, length)
                    if dl > tol or dr > tol:
                        if dl >= dr:
                            ka -= 1
                        else:
                            kb += 1
                    else:
                        kind, e = _deepest(pu, pv, rr, front[ka], front[kb], u, v, r, length,
                                           head, nxt, ncx, ncy, cs, tol)
                        if kind == 0:
                            valid = True
                            break
                        if e == _LW:
                            m = 0
                        elif e == _RW:
                            m = nf - 1
                        elif e == _BOT:
                            m = pos_bot
                        else:
                            m = pos[e]
                        if m < 0:
                            break
                        if m > kb:
                            kb = m
                        elif m < ka:
                            ka = m
                        else:
                            break
                    ok, pu, pv = _tangent(front[ka], front[kb], rr, u, v, r, length)
                    if not ok or pv >= best_v or pv + rr > height * (1.0 + 1e-12):
                        break
                if valid:
                    best_v = pv
                    best_u = pu
                    best_ka = ka
                    best_kb = kb
            if best_ka >= 0:
                # place disk n and splice it into the front between ka and kb
                u[n] = best_u
                v[n] = best_v
                r[n] = rr
                g = int(best_u / cs) * ncy + int(best_v / cs)
                nxt[n] = head[g]
                head[g] = n
                for q in range(best_ka + 1, best_kb):
                    e = front[q]
                    if e >= 0:
                        pos[e] = -1
                    elif e == _BOT:
                        pos_bot = -1
                shift = best_ka + 2 - best_kb
                if shift < 0:
                    for q in range(best_kb, nf):
                        front[q + shift] = front[q]
                elif shift > 0:
                    for q in range(nf - 1, best_kb - 1, -1):
                        front[q + shift] = front[q]
                nf += shift
                front[best_ka + 1] = n
                for q in range(best_ka + 1, nf):
                    e = front[q]
                    if e >= 0:
                        pos[e] = q
                    elif e == _BOT:
                        pos_bot = q
                n += 1
                placed = True
                break
        if not placed:
            if top_mode or rr <= r_min:
                return n, idraw, 0
            top_mode = True


# ------------------------------------------------------------------ helpers
def _check_positive(name: str, value: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected a positive number (m)") from None
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"{name} = {value!r}: must be finite and > 0 (m)")
    return x


def _as_rng(rng: np.random.Generator | int) -> tuple[np.random.Generator, int | None]:
    if isinstance(rng, np.random.Generator):
        return rng, None
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        return np.random.default_rng(int(rng)), int(rng)
    raise ValueError(f"rng = {rng!r}: expected a numpy Generator (np.random.default_rng(seed)) "
                     "or an integer seed")


def _draw(rng: np.random.Generator, n: int, a: float, b: float, dist: str) -> np.ndarray:
    if dist == "uniform":
        return rng.uniform(a, b, n)
    return np.sqrt(rng.uniform(a * a, b * b, n))


def _mean_r2(a: float, b: float, dist: str) -> float:
    if dist == "uniform" or a == b:
        return (a * a + a * b + b * b) / 3.0
    return 0.5 * (a * a + b * b)


def _tangency(length: float, height: float, a: float, b: float, rng: np.random.Generator,
              dist: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # draws: enough for a packing fraction of 1.1 (retried with more if ever short)
    n_est = int(1.1 * length * height / (math.pi * _mean_r2(a, b, dist))) + 64
    state = rng.bit_generator.state
    while True:
        rbuf = _draw(rng, n_est, a, b, dist)
        u = np.empty(n_est)
        v = np.empty(n_est)
        r = np.empty(n_est)
        n, _used, status = _pack_tangency(length, height, rbuf, a, b, u, v, r)
        if status == 0:
            return u[:n].copy(), v[:n].copy(), r[:n].copy()
        n_est *= 2  # pragma: no cover - needs a packing fraction above 1.1
        rng.bit_generator.state = state  # pragma: no cover


def _hex_count(length: float, height: float, s: float) -> int:
    rows = int(math.floor((height - 2.0 * s) / (math.sqrt(3.0) * s))) + 1
    return sum(int(math.floor((length - 2.0 * s - (s if j % 2 else 0.0)) / (2.0 * s))) + 1
               for j in range(rows))


def _hex(length: float, height: float, a: float, b: float, rng: np.random.Generator,
         dist: str, half_spacing: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = half_spacing
    row_h = math.sqrt(3.0) * s
    rows = int(math.floor((height - 2.0 * s) / row_h)) + 1
    us, vs = [], []
    for j in range(rows):
        shift = s if j % 2 else 0.0
        cols = int(math.floor((length - 2.0 * s - shift) / (2.0 * s))) + 1
        us.append(s + shift + 2.0 * s * np.arange(cols))
        vs.append(np.full(cols, s + row_h * j))
    u = np.concatenate(us)
    v = np.concatenate(vs)
    r = np.full(u.shape[0], b) if a == b else _draw(rng, u.shape[0], a, b, dist)
    return u, v, r


# ------------------------------------------------------------------ public API
def dense_block(length: float, height: float, r_min: float, r_max: float, *,
                rng: np.random.Generator | int, target_porosity: float | None = None,
                method: str = "tangency", distribution: str = "uniform") -> Packing:
    """A dense polydisperse packing of disks filling [0, length] × [0, height].

    Parameters
    ----------
    length, height : float
        The rectangle in the block frame (m, > 0; each at least 2 ``r_max``).
        ``u`` runs along the length from the front (u = 0), ``v`` along the height
        from the base (v = 0).
    r_min, r_max : float
        Radius range (m, 0 < r_min ≤ r_max).
    rng : numpy.random.Generator or int
        Source of the radii (an int is used as ``np.random.default_rng(seed)``);
        the same generator state gives the same packing, bit for bit.
    target_porosity : float, optional
        None (default): as dense as the method makes it.  A value in [0.2, 0.9): a
        looser packing of about that porosity (within ~0.01).  ``"tangency"``: radii
        inflated by 1/f are packed and every disk is shrunk by f about its centre,
        f = sqrt((1 − target)/(1 − φ_d)), φ_d the dense porosity (0.16, then the
        value reached by a first pass: the packing is made twice); ``"hex"``: the
        lattice spacing is widened until the site count gives the target.  Radii
        stay in [r_min, r_max] but neighbours no longer touch: bond them with a gap tolerance ≥ 2 r_max (1/f − 1)
        (tangency) or ≥ the lattice gap (hex).
    method : {"tangency", "hex"}
        Constructive packing by tangency (default; random, dense) or a hexagonal
        lattice of spacing 2 r_max (ordered; see the module docstring).
    distribution : {"uniform", "uniform_area"}
        Radii uniform in radius (default) or uniform in r² (p(r) ∝ r).

    Returns
    -------
    Packing
        Disks inside the rectangle, overlaps ≤ 1e-9 of the smaller radius.

    Raises
    ------
    ValueError
        Nonpositive or non-finite sizes, r_min > r_max, a rectangle narrower than
        2 r_max, an unknown method/distribution, a target porosity outside
        [0.2, 0.9).

    Examples
    --------
    >>> p = dense_block(0.03, 0.015, 0.3e-3, 0.9e-3, rng=np.random.default_rng(1))
    >>> bool(0.12 < p.porosity < 0.22), bool(p.r.min() >= 0.3e-3), p.method
    (True, True, 'tangency')
    >>> q = dense_block(0.03, 0.015, 0.3e-3, 0.9e-3, rng=np.random.default_rng(1))
    >>> bool(np.array_equal(p.u, q.u) and np.array_equal(p.r, q.r))
    True
    """
    length = _check_positive("length", length)
    height = _check_positive("height", height)
    r_min = _check_positive("r_min", r_min)
    r_max = _check_positive("r_max", r_max)
    if r_min > r_max:
        raise ValueError(f"r_min = {r_min!r} > r_max = {r_max!r}: need 0 < r_min <= r_max (m)")
    if min(length, height) < 2.0 * r_max:
        raise ValueError(f"length = {length!r}, height = {height!r}: both must be at least "
                         f"2 r_max = {2.0 * r_max!r} m")
    if method not in _METHODS:
        raise ValueError(f"method = {method!r}: valid methods are {', '.join(_METHODS)}")
    if distribution not in _DISTRIBUTIONS:
        raise ValueError(f"distribution = {distribution!r}: valid distributions are "
                         f"{', '.join(_DISTRIBUTIONS)}")
    gen, seed = _as_rng(rng)
    state = gen.bit_generator.state
    t = None
    if target_porosity is not None:
        t = float(target_porosity)
        if not (0.2 <= t < 0.9):
            raise ValueError(f"target_porosity = {target_porosity!r}: valid range [0.2, 0.9) "
                             "(None for the densest packing of the method)")
    if method == "hex":
        # lattice half-spacing: r_max, or the one whose site count gives the target
        # porosity for the mean disk area (bisection; the count is a step function)
        s = r_max
        if t is not None:
            m2 = _mean_r2(r_min, r_max, distribution)

            def excess(half: float) -> float:
                return 1.0 - _hex_count(length, height, half) * math.pi * m2 / (length * height) - t

            if excess(r_max) > 0.0:
                raise ValueError(
                    f"target_porosity = {target_porosity!r}: below what a hex lattice of "
                    f"these radii reaches without overlaps ({excess(r_max) + t:.3f}); valid "
                    "range [that, 0.9)")
            lo, hi = r_max, 0.5 * min(length, height)
            if excess(hi) < 0.0:
                raise ValueError(f"target_porosity = {target_porosity!r}: too loose for a "
                                 "hex lattice in this rectangle (not one row of disks)")
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if excess(mid) < 0.0:
                    lo = mid
                else:
                    hi = mid
            s = hi
        u, v, r = _hex(length, height, r_min, r_max, gen, distribution, s)
    else:
        if t is None:
            u, v, r = _tangency(length, height, r_min, r_max, gen, distribution)
        else:
            # pack radii inflated by 1/f, shrink by f; a second pass corrects f for the
            # dense porosity actually reached at this block size
            dense = _DENSE_REF["tangency"]
            for _pass in range(2):
                gen.bit_generator.state = state
                f = math.sqrt((1.0 - t) / (1.0 - dense))
                u, v, r = _tangency(length, height, r_min / f, r_max / f, gen, distribution)
                dense = 1.0 - float(np.pi * np.sum(r * r)) / (length * height)
            # shrink about the centres; clip the radii back into the range (round-off)
            r = np.clip(r * f, r_min, r_max)
    porosity = 1.0 - float(np.pi * np.sum(r * r)) / (length * height)
    return Packing(u=u, v=v, r=r, length=length, height=height, r_min=r_min, r_max=r_max,
                   porosity=porosity, method=method, distribution=distribution, seed=seed,
                   rng_state=state, target_porosity=target_porosity)


def make_bonds(x: np.ndarray, y: np.ndarray, r: np.ndarray,
               gap_tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Bonds between disks whose surface gap is at most ``gap_tolerance``.

    Parameters
    ----------
    x, y : array_like of float, shape (n,)
        Disk centres (m), in any frame.
    r : array_like of float, shape (n,)
        Radii (m).
    gap_tolerance : float
        Largest surface gap |x_i − x_j| − r_i − r_j bonded (m, ≥ 0; e.g. 0.1 r_min),
        up to a round-off allowance of 1e-12 (r_i + r_j).  Overlapping pairs
        (negative gap) are bonded too.

    Returns
    -------
    bi, bj : ndarray of int64, shape (nb,)
        Bonded pairs, i < j, sorted by (i, j).

    Examples
    --------
    >>> bi, bj = make_bonds(np.array([0.0, 2.05, 5.0]), np.zeros(3), np.ones(3), 0.1)
    >>> bi.tolist(), bj.tolist()
    ([0], [1])
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    r = np.ascontiguousarray(r, dtype=np.float64)
    if not (x.shape == y.shape == r.shape and x.ndim == 1):
        raise ValueError(f"x, y, r: expected 1-D arrays of one length, got shapes "
                         f"{x.shape}, {y.shape}, {r.shape}")
    g = float(gap_tolerance)
    if not math.isfinite(g) or g < 0.0:
        raise ValueError(f"gap_tolerance = {gap_tolerance!r}: must be finite and >= 0 (m)")
    if x.shape[0] < 2:
        z = np.zeros(0, dtype=np.int64)
        return z, z.copy()
    # a slightly wider skin than the tolerance, then the exact test (the list is strict)
    skin = g + 1e-9 * float(r.min()) + 1e-300
    start, nbr = build_pair_list(x, y, r, skin)
    bi = np.repeat(np.arange(x.shape[0], dtype=np.int64), np.diff(start))
    bj = nbr.astype(np.int64)
    gap = np.hypot(x[bi] - x[bj], y[bi] - y[bj]) - r[bi] - r[bj]
    keep = gap <= g + 1e-12 * (r[bi] + r[bj])
    bi, bj = bi[keep], bj[keep]
    order = np.lexsort((bj, bi))
    return bi[order], bj[order]


def coordination_number(n: int, bi: np.ndarray, bj: np.ndarray, *,
                        per_particle: bool = False) -> float | np.ndarray:
    """Mean number of bonds per particle, 2 n_bonds / n (or each particle's count).

    Parameters
    ----------
    n : int
        Number of particles (≥ 1).
    bi, bj : array_like of int
        Bonded pairs.
    per_particle : bool
        If True, return the count of every particle (int64 array of length n).

    Examples
    --------
    >>> coordination_number(3, np.array([0, 0]), np.array([1, 2]))
    1.3333333333333333
    >>> coordination_number(3, np.array([0, 0]), np.array([1, 2]), per_particle=True).tolist()
    [2, 1, 1]
    """
    if int(n) < 1:
        raise ValueError(f"n = {n!r}: expected the number of particles, >= 1")
    bi = np.asarray(bi, dtype=np.int64)
    bj = np.asarray(bj, dtype=np.int64)
    if per_particle:
        return np.bincount(np.concatenate([bi, bj]), minlength=int(n)).astype(np.int64)
    return 2.0 * bi.shape[0] / int(n)

