"""Joints: bands across a bonded block along which bonds are removed or weakened.

Frame
-----
Everything is in the **block frame** of :mod:`dem.packing` (SI, metres): ``u`` along
the block's length from the **front** (u = 0: the downslope end, nearest the kink once
:func:`dem.geometry.place_on_slope` maps the block) to the rear (u = length); ``v``
along its height from the base (v = 0, the face on the slope) to the top.  Positions
given in another frame (e.g. the lab frame after ``place_on_slope``) are mapped back
with a :class:`BlockFrame`; :meth:`BlockFrame.on_slope` is the exact inverse of
``place_on_slope`` (note that there the (u, v) axes are a *mirror* of the lab axes:
u points up the slope, to the upper left, v along the outward normal).

Dip convention (Zhao et al. 2018)
---------------------------------
A joint's orientation is written "αE" or "αW" as in Zhao et al. (2018): α ∈ [0°, 90°] is
the angle between the joint and the block's **normal** (the v axis, perpendicular to
the sliding plane), and E/W is the direction toward which the joint *descends* (toward
the base, v decreasing): **E = toward the front** (downslope, −u; east in the lab,
where the slope rises to the upper left), **W = toward the rear** (upslope, +u).  This
is the reading under which the paper's names hold: a *transversal* joint, cutting
across the block's length, is 0°E (α = 0: along v), a *longitudinal* one, running
along the length, is 90°E (α = 90°: along u).  With θ the angle of the joint line from
the +u axis, counterclockwise in the (u, v) plane, θ ∈ [0°, 180°):

    θ = 90° − α  for "αE",        θ = 90° + α  for "αW"   (90°W ≡ 90°E ≡ θ = 0°).

So 45°E rises from the base at the front toward the top at the rear (θ = 45°), and
45°W the other way (θ = 135°).  The notation is relative to the block (as the
paper's 0°E = transversal requires), not to the lab: on a steep slope the lab dip
direction of a near-transversal "E" joint points into the slope (west), since the
block's "down" (−v) is then mostly horizontal.

Band rule
---------
A joint is a band of ``width`` w centred on its line (and, for a non-persistent joint,
of ``length`` ℓ along it, centred on ``point``).  A bond is **cut** when the segment
joining the two disk centres meets the (closed) band (``select="crossing"``, the
default).  This includes every bond of a disk whose centre lies in the band — so the
band's disks are debonded from all their neighbours and become loose particles, as the
papers' "planes of debonded particles 3 mm thick (≈ one particle diameter)" (Zhao 2018)
and "debonding the particles within the joint plane" (Lin 2022) — and the bonds
straddling it.  With w = 0 it is a plain line crossing test.

``select="contact"`` takes the bonds that lie *within* the band: those whose contact
point (on the centre line, midway across the gap between the two surfaces) is in the
band — the bonds a PFC range on contact positions picks, Lin et al.'s (2022) "bond
cohesion within the joint planes" — and, so that the joint always separates the block
whatever the packing's resolution, every bond whose segment crosses the band's centre
line.  (When every radius plus half the bonding gap is below the band half-width — the
paper's 0.1–0.5 mm disks in a 1.5 mm band — the second set lies inside the first.)  Only
persistent joints take this rule.

A cut bond is *debonded* (``strength=None``), or gets the joint's tensile strength and
cohesion (``strength``, ``cohesion``; cohesion defaults to the strength), or — with
``weakens="cohesion"`` — only the joint's cohesion, its tensile strength kept (Lin
2022: "joints with different tensile strengths are defined by reducing the bond
cohesion within the joint planes").  A bond cut by several joints is debonded if any
of them debonds it, else it takes the smallest strength and cohesion.

Pieces and damage
-----------------
:func:`apply_joints` returns the connected components of the remaining (intact or
weakened) bond graph (``scipy.sparse.csgraph``): ``n_pieces`` counts all of them
(loose disks included) and ``n_fragments`` those of at least 10 particles (the
fragment definition of docs/model.md#fragment-definition; the number to compare with Zhao 2018
Table 2's N); ``initial_damage`` = debonded / all bonds (Table 2's D_ini).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = [
    "LIN2022_CONFIGS",
    "LIN2022_CONSTRUCTIONS",
    "ZHAO2018_CONFIGS",
    "ZHAO2018_TJ_SPACING_FACTOR",
    "BlockFrame",
    "Joint",
    "JointResult",
    "apply_joints",
    "bonds_crossing",
    "joint_set",
    "lin2022_joints",
    "parse_dip",
    "zhao2018_rng",
    "random_joint_set",
    "zhao2018_joints",
]

#: Zhao et al. (2018) configurations: orientations of single joints (T) or joint sets (TJ)
ZHAO2018_CONFIGS: dict[str, tuple[str, ...]] = {
    "T1": (),
    "T2": ("0E",),
    "T3": ("0E", "0E"),
    "T4": ("90E",),
    "T5": ("90E", "90E"),
    "T6": ("0E", "90E"),
    "TJ1": ("75E", "55E", "65W"),
    "TJ2": ("75E", "85E", "45W"),
    "TJ3": ("60E", "40E", "80W"),
    "TJ4": ("55E", "25E", "45W"),
    "TJ5": ("80E", "5E", "65W"),
    "TJ6": ("40E", "20E", "50W"),
}

#: Lin et al. (2022) configurations: (number of joints, joint tensile strength in Pa or
#: None = fully debonded (the paper's strength 0))
LIN2022_CONFIGS: dict[str, tuple[int, float | None]] = {
    "T1": (1, None),
    "T2": (1, 4.39e6),
    "T3": (1, 8.61e6),
    "T4": (2, None),
    "T5": (2, 4.39e6),
    "T6": (2, 8.61e6),
}

#: Spacing of the Zhao 2018 TJ joint sets, in joint widths: s = 10 w (30 mm for the 3 mm
#: joints) for every set of every configuration (see :func:`zhao2018_joints`)
ZHAO2018_TJ_SPACING_FACTOR = 10.0

_DIP_RE = re.compile(r"^\s*(\d+(?:\.\d*)?)\s*°?\s*([EW])\s*$", re.IGNORECASE)


def parse_dip(text: str) -> tuple[float, str]:
    """Parse the papers' orientation notation "αE" / "αW" into (α in degrees, "E"/"W").

    Examples
    --------
    >>> parse_dip("65W"), parse_dip("0E")
    ((65.0, 'W'), (0.0, 'E'))
    """
    m = _DIP_RE.match(str(text))
    if not m:
        raise ValueError(f"dip = {text!r}: expected 'αE' or 'αW' with α in [0, 90] degrees "
                         "(e.g. '75E', '65W')")
    alpha = float(m.group(1))
    if alpha > 90.0:
        raise ValueError(f"dip = {text!r}: α = {alpha:g} outside the valid range [0, 90] degrees")
    return alpha, m.group(2).upper()


# ------------------------------------------------------------------ frame
@dataclass(frozen=True)
class BlockFrame:
    """Affine map between the block frame (u, v) and another frame (x, y).

    ``(x, y) = origin + u · u_axis + v · v_axis`` with unit axes (which may be a
    mirror of the x, y axes, as on a slope).

    Examples
    --------
    >>> f = BlockFrame.on_slope(90.0, 5.0, 0.0)
    >>> x, y = f.to_lab(np.array([1.0]), np.array([1.0]))
    >>> [round(float(x[0]), 12), round(float(y[0]), 12)]
    [1.0, 6.0]
    >>> [round(float(c[0]), 12) for c in f.to_block(x, y)]
    [1.0, 1.0]
    """

    origin: tuple[float, float] = (0.0, 0.0)
    u_axis: tuple[float, float] = (1.0, 0.0)
    v_axis: tuple[float, float] = (0.0, 1.0)

    @classmethod
    def identity(cls) -> BlockFrame:
        """The block frame itself (x = u, y = v)."""
        return cls()

    @classmethod
    def on_slope(cls, slope_deg: float, front_distance: float, gap: float = 0.0) -> BlockFrame:
        """The frame of :func:`dem.geometry.place_on_slope` with the same arguments."""
        b = math.radians(slope_deg)
        t = (-math.cos(b), math.sin(b))
        n = (math.sin(b), math.cos(b))
        o = (front_distance * t[0] + gap * n[0], front_distance * t[1] + gap * n[1])
        return cls(o, t, n)

    def to_lab(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Block-frame (u, v) to (x, y)."""
        u = np.asarray(u, float)
        v = np.asarray(v, float)
        return (self.origin[0] + u * self.u_axis[0] + v * self.v_axis[0],
                self.origin[1] + u * self.u_axis[1] + v * self.v_axis[1])

    def to_block(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) to block-frame (u, v) (the inverse of :meth:`to_lab`)."""
        x = np.asarray(x, float) - self.origin[0]
        y = np.asarray(y, float) - self.origin[1]
        a = np.array([[self.u_axis[0], self.v_axis[0]], [self.u_axis[1], self.v_axis[1]]])
        inv = np.linalg.inv(a)
        return inv[0, 0] * x + inv[0, 1] * y, inv[1, 0] * x + inv[1, 1] * y


# ------------------------------------------------------------------ joints
def _finite(name: str, value: float, *, lo: float | None = None, lo_open: bool = False,
            unit: str = "m") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected a number ({unit})") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {value!r}: must be finite ({unit})")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        op = ">" if lo_open else ">="
        raise ValueError(f"{name} = {value!r}: must be {op} {lo:g} ({unit})")
    return x


@dataclass(frozen=True)
class Joint:
    """A straight joint band in the block frame (see the module docstring).

    Attributes
    ----------
    point : tuple of float
        A point (u, v) on the joint's centre line (m); for a non-persistent joint the
        centre of its trace.
    dip_deg : float
        α ∈ [0, 90] (degrees) from the block normal: 0 = transversal, 90 = longitudinal.
    dip_dir : {"E", "W"}
        The joint descends toward the front ("E", downslope) or the rear ("W").
    width : float
        Band width (m, ≥ 0).
    strength : float or None
        Tensile strength (Pa, > 0) given to the bonds it cuts; None = debonded (or, with
        ``weakens="cohesion"``, unchanged).
    cohesion : float or None
        Cohesion (Pa) of those bonds; None = the same as ``strength``.
    length : float or None
        Trace length (m, > 0) centred on ``point``; None = fully persistent.
    name : str
        A label (e.g. "TJ1 set 2 #3").
    select : {"crossing", "contact"}
        Which bonds the joint takes (module docstring): those whose centre-to-centre
        segment meets the band (default), or those whose contact point lies in it.
    weakens : {"both", "cohesion"}
        "both" (default): the cut bonds get ``strength`` and ``cohesion`` (or are
        debonded when ``strength`` is None); "cohesion": they get ``cohesion`` only
        (required, Pa > 0), keeping their tensile strength (``strength`` must be None).

    Examples
    --------
    >>> j = Joint((0.05, 0.02), 0.0)          # transversal, 0°E
    >>> j.line_angle_deg, Joint((0.0, 0.0), 30.0, "W").line_angle_deg
    (90.0, 120.0)
    >>> Joint.from_notation("90E", (0.0, 0.01)).line_angle_deg
    0.0
    >>> Joint((0.05, 0.02), 0.0, cohesion=4.39e6, select="contact", weakens="cohesion").debonds
    False
    """

    point: tuple[float, float]
    dip_deg: float
    dip_dir: str = "E"
    width: float = 3e-3
    strength: float | None = None
    cohesion: float | None = None
    length: float | None = None
    name: str = ""
    select: str = "crossing"
    weakens: str = "both"

    def __post_init__(self) -> None:
        if len(self.point) != 2:
            raise ValueError(f"point = {self.point!r}: expected (u, v) in m")
        object.__setattr__(self, "point", (_finite("point[0]", self.point[0]),
                                           _finite("point[1]", self.point[1])))
        a = _finite("dip_deg", self.dip_deg, unit="degrees")
        if not 0.0 <= a <= 90.0:
            raise ValueError(f"dip_deg = {self.dip_deg!r}: valid range [0, 90] degrees "
                             "(measured from the block normal)")
        object.__setattr__(self, "dip_deg", a)
        d = str(self.dip_dir).upper()
        if d not in ("E", "W"):
            raise ValueError(f"dip_dir = {self.dip_dir!r}: valid values 'E' (toward the front, "
                             "downslope) or 'W' (toward the rear)")
        object.__setattr__(self, "dip_dir", d)
        object.__setattr__(self, "width", _finite("width", self.width, lo=0.0))
        # a zero strength is a debonded joint: say so (the breakage test divides by it)
        for key in ("strength", "cohesion"):
            val = getattr(self, key)
            if val is not None:
                try:
                    object.__setattr__(self, key, _finite(key, val, lo=0.0, lo_open=True,
                                                          unit="Pa"))
                except ValueError as err:
                    raise ValueError(f"{err}; a joint that debonds its bonds has "
                                     "strength = None") from None
        if self.select not in ("crossing", "contact"):
            raise ValueError(f"select = {self.select!r}: valid values 'crossing' (the bond's "
                             "segment meets the band) or 'contact' (its contact point is in it)")
        if self.weakens not in ("both", "cohesion"):
            raise ValueError(f"weakens = {self.weakens!r}: valid values 'both' (tensile strength "
                             "and cohesion) or 'cohesion' (cohesion only)")
        if self.weakens == "cohesion":
            if self.cohesion is None or self.strength is not None:
                raise ValueError(f"weakens = 'cohesion' with cohesion = {self.cohesion!r}, "
                                 f"strength = {self.strength!r}: give the cohesion (Pa > 0) "
                                 "and no strength (the bonds keep their tensile strength)")
        elif self.cohesion is not None and self.strength is None:
            raise ValueError(f"cohesion = {self.cohesion!r} with strength = None: a "
                             "debonded joint has no cohesion; give a strength too "
                             "(or weakens = 'cohesion')")
        if self.length is not None:
            object.__setattr__(self, "length",
                               _finite("length", self.length, lo=0.0, lo_open=True))
            if self.select == "contact":
                raise ValueError(f"select = 'contact' with length = {self.length!r}: the "
                                 "contact rule takes persistent joints only (length = None)")

    @classmethod
    def from_notation(cls, dip: str, point: tuple[float, float], **kw: object) -> Joint:
        """A joint from the papers' notation ("75E", "65W")."""
        alpha, d = parse_dip(dip)
        return cls(point, alpha, d, **kw)  # type: ignore[arg-type]

    @property
    def persistent(self) -> bool:
        """True for a joint crossing the whole block (no trace length)."""
        return self.length is None

    @property
    def line_angle_deg(self) -> float:
        """θ: angle of the joint line from +u, counterclockwise in (u, v), in [0, 180)."""
        th = 90.0 - self.dip_deg if self.dip_dir == "E" else 90.0 + self.dip_deg
        return th % 180.0

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector along the joint line (block frame)."""
        th = math.radians(self.line_angle_deg)
        return math.cos(th), math.sin(th)

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal of the joint line (block frame), the direction of increasing offset."""
        c, s = self.direction
        return -s, c

    @property
    def debonds(self) -> bool:
        """True when the joint removes the bonds it takes (no strength, no cohesion)."""
        return self.strength is None and self.weakens == "both"

    @property
    def bond_cohesion(self) -> float | None:
        """The cohesion given to cut bonds (None when debonded)."""
        return self.strength if self.cohesion is None else self.cohesion


def _block_coords(x: np.ndarray, y: np.ndarray,
                  frame: BlockFrame | None) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x, y: expected 1-D arrays of one length, got {x.shape}, {y.shape}")
    if frame is None:
        return x, y
    return frame.to_block(x, y)


def _check_bonds(n: int, bi: np.ndarray, bj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    bi = np.asarray(bi, dtype=np.int64)
    bj = np.asarray(bj, dtype=np.int64)
    if bi.shape != bj.shape or bi.ndim != 1:
        raise ValueError(f"bi, bj: expected 1-D arrays of one length, got {bi.shape}, {bj.shape}")
    if bi.size and (min(bi.min(), bj.min()) < 0 or max(bi.max(), bj.max()) >= n):
        raise ValueError(f"bi, bj: particle indices must be in [0, {n - 1}]")
    return bi, bj


def _cut_mask(u: np.ndarray, v: np.ndarray, bi: np.ndarray, bj: np.ndarray,
              joint: Joint, r: np.ndarray | None = None) -> np.ndarray:
    c, s = joint.direction
    nu, nv = -s, c
    pu, pv = joint.point
    du_i, dv_i = u[bi] - pu, v[bi] - pv
    du_j, dv_j = u[bj] - pu, v[bj] - pv
    si = du_i * nu + dv_i * nv
    sj = du_j * nu + dv_j * nv
    hw = 0.5 * joint.width
    if joint.select == "contact":
        if r is None:
            raise ValueError(f"joint {joint.name or joint.point!r}: select = 'contact' needs the "
                             "disk radii (r)")
        d = np.hypot(u[bi] - u[bj], v[bi] - v[bj])
        # contact point: midway across the gap between the surfaces, r_i + g/2 from i
        f = np.where(d > 0.0, (d + r[bi] - r[bj]) / (2.0 * np.where(d > 0.0, d, 1.0)), 0.5)
        sc = si + f * (sj - si)
        return (np.abs(sc) <= hw) | ((np.minimum(si, sj) <= 0.0) & (np.maximum(si, sj) >= 0.0))
    if joint.persistent:
        return (np.minimum(si, sj) <= hw) & (np.maximum(si, sj) >= -hw)
    ai = du_i * c + dv_i * s
    aj = du_j * c + dv_j * s
    hl = 0.5 * joint.length
    # Liang–Barsky: clip the segment i → j against [-hl, hl] x [-hw, hw]
    t0 = np.zeros(bi.shape[0])
    t1 = np.ones(bi.shape[0])
    ok = np.ones(bi.shape[0], bool)
    for p, q in ((-(aj - ai), ai + hl), (aj - ai, hl - ai),
                 (-(sj - si), si + hw), (sj - si, hw - si)):
        zero = p == 0.0
        ok &= ~(zero & (q < 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(zero, 0.0, q / np.where(zero, 1.0, p))
        t0 = np.where(p < 0.0, np.maximum(t0, ratio), t0)
        t1 = np.where(p > 0.0, np.minimum(t1, ratio), t1)
    return ok & (t0 <= t1)


def bonds_crossing(x: np.ndarray, y: np.ndarray, bi: np.ndarray, bj: np.ndarray, joint: Joint,
                   frame: BlockFrame | None = None, *, r: np.ndarray | None = None) -> np.ndarray:
    """Which bonds a joint takes: by its ``select`` rule (module docstring), the
    centre-to-centre segment meets the joint band, or the contact point lies in it.

    Parameters
    ----------
    x, y : array_like of float, shape (n,)
        Disk centres (m), in the block frame, or in the frame ``frame`` maps to.
    bi, bj : array_like of int, shape (nb,)
        Bonded pairs.
    joint : Joint
        The joint (block frame).
    frame : BlockFrame, optional
        Frame of ``x, y``; None (default) = the block frame.
    r : array_like of float, shape (n,), optional
        Disk radii (m); required by ``select="contact"``.

    Returns
    -------
    ndarray of bool, shape (nb,)

    Examples
    --------
    >>> u = np.array([0.0, 1.0, 2.0, 3.0]); v = np.zeros(4)
    >>> j = Joint((1.5, 0.0), 0.0, width=0.2)        # transversal band 1.4 <= u <= 1.6
    >>> bonds_crossing(u, v, np.array([0, 1, 2]), np.array([1, 2, 3]), j).tolist()
    [False, True, False]
    >>> jc = Joint((1.2, 0.0), 0.0, width=0.2, select="contact")   # 1.1 <= u <= 1.3
    >>> bonds_crossing(u, v, np.array([0, 1, 2]), np.array([1, 2, 3]), jc,
    ...                r=np.full(4, 0.5)).tolist()           # contacts at u = 0.5, 1.5, 2.5
    [False, True, False]
    """
    u, v = _block_coords(x, y, frame)
    bi, bj = _check_bonds(u.shape[0], bi, bj)
    if not isinstance(joint, Joint):
        raise ValueError(f"joint = {joint!r}: expected a dem.joints.Joint")
    return _cut_mask(u, v, bi, bj, joint, _radii(r, u.shape[0]))


def _radii(r: np.ndarray | None, n: int) -> np.ndarray | None:
    if r is None:
        return None
    rr = np.asarray(r, float)
    if rr.shape != (n,):
        raise ValueError(f"r: expected shape ({n},), got {rr.shape}")
    return rr


@dataclass(frozen=True, eq=False)
class JointResult:
    """Outcome of :func:`apply_joints` (per bond and per particle arrays).

    Attributes
    ----------
    debonded : ndarray of bool, shape (nb,)
        Bonds removed (broken at t = 0).
    strength_override : ndarray of float, shape (nb,)
        Tensile strength (Pa) of weakened bonds; NaN where unchanged (and where
        debonded).
    cohesion_override : ndarray of float, shape (nb,)
        Cohesion (Pa) of weakened bonds; NaN where unchanged.
    joint_of_bond : ndarray of int64, shape (nb,)
        Index in ``joints`` of the (first) joint cutting each bond; −1 if none.
    labels : ndarray of int64, shape (n,)
        Piece label of each particle (components of the remaining bond graph).
    piece_particles : ndarray of int64
        Number of particles of each piece (indexed by label).
    n_pieces : int
        Number of pieces, loose particles included.
    n_fragments : int
        Number of pieces of at least ``min_particles`` particles.
    min_particles : int
        The fragment threshold (10).
    initial_damage : float
        Debonded / all bonds (0 with no bonds).
    mean_nominal_size : float
        Mean of sqrt(A_f / A_0) over the fragments (A = Σ π r², A_0 over all
        particles), NaN when no radii were given.
    """

    debonded: np.ndarray
    strength_override: np.ndarray
    cohesion_override: np.ndarray
    joint_of_bond: np.ndarray
    labels: np.ndarray
    piece_particles: np.ndarray
    n_pieces: int
    n_fragments: int
    min_particles: int
    initial_damage: float
    mean_nominal_size: float

    @property
    def weakened(self) -> np.ndarray:
        """Bonds kept with a joint's strength or cohesion (bool, shape (nb,))."""
        return ~np.isnan(self.strength_override) | ~np.isnan(self.cohesion_override)

    def __repr__(self) -> str:
        return (f"JointResult(n_bonds={self.debonded.shape[0]}, debonded={int(self.debonded.sum())}, "
                f"weakened={int(self.weakened.sum())}, n_pieces={self.n_pieces}, "
                f"n_fragments={self.n_fragments}, initial_damage={self.initial_damage:.4f})")


def apply_joints(x: np.ndarray, y: np.ndarray, bi: np.ndarray, bj: np.ndarray,
                 joints: list[Joint], frame: BlockFrame | None = None, *,
                 r: np.ndarray | None = None, min_particles: int = 10) -> JointResult:
    """Cut the bonds crossed by the joints; count the pieces and the initial damage.

    Parameters
    ----------
    x, y : array_like of float, shape (n,)
        Disk centres (m), block frame or the frame ``frame`` maps to.
    bi, bj : array_like of int, shape (nb,)
        Bonds (e.g. from :func:`dem.packing.make_bonds`).
    joints : list of Joint
        Joints in the block frame (empty: intact block).
    frame : BlockFrame, optional
        Frame of ``x, y``; None = the block frame.
    r : array_like of float, shape (n,), optional
        Radii (m), for ``mean_nominal_size`` and the joints with ``select="contact"``.
    min_particles : int
        Smallest piece counted in ``n_fragments`` (default 10, ≥ 1).

    Returns
    -------
    JointResult

    Examples
    --------
    >>> from dem.packing import dense_block, make_bonds
    >>> p = dense_block(0.03, 0.015, 0.5e-3, 1.0e-3, rng=np.random.default_rng(0))
    >>> bi, bj = make_bonds(p.u, p.v, p.r, 0.05e-3)
    >>> res = apply_joints(p.u, p.v, bi, bj, [Joint((0.015, 0.0), 0.0, width=1e-3)])
    >>> res.n_fragments, bool(0.0 < res.initial_damage < 0.2)
    (2, True)
    """
    u, v = _block_coords(x, y, frame)
    n = u.shape[0]
    bi, bj = _check_bonds(n, bi, bj)
    mp = int(min_particles)
    if mp < 1:
        raise ValueError(f"min_particles = {min_particles!r}: must be >= 1")
    nb = bi.shape[0]
    rr = _radii(r, n)
    debonded = np.zeros(nb, bool)
    strength = np.full(nb, np.nan)
    cohesion = np.full(nb, np.nan)
    which = np.full(nb, -1, dtype=np.int64)
    for k, joint in enumerate(joints):
        if not isinstance(joint, Joint):
            raise ValueError(f"joints[{k}] = {joint!r}: expected a dem.joints.Joint")
        cut = _cut_mask(u, v, bi, bj, joint, rr)
        which[cut & (which < 0)] = k
        if joint.debonds:
            debonded |= cut
        else:
            if joint.strength is not None:
                strength[cut] = np.fmin(strength[cut], joint.strength)
            cohesion[cut] = np.fmin(cohesion[cut], joint.bond_cohesion)
    strength[debonded] = np.nan
    cohesion[debonded] = np.nan
    keep = ~debonded
    g = coo_matrix((np.ones(int(keep.sum())), (bi[keep], bj[keep])), shape=(n, n))
    n_pieces, labels = connected_components(g, directed=False)
    labels = labels.astype(np.int64)
    sizes = np.bincount(labels, minlength=n_pieces).astype(np.int64)
    frag = sizes >= mp
    mean_size = math.nan
    if rr is not None:
        area = np.bincount(labels, weights=np.pi * rr * rr, minlength=n_pieces)
        if frag.any():
            mean_size = float(np.mean(np.sqrt(area[frag] / area.sum())))
    return JointResult(debonded=debonded, strength_override=strength, cohesion_override=cohesion,
                       joint_of_bond=which, labels=labels, piece_particles=sizes,
                       n_pieces=int(n_pieces), n_fragments=int(frag.sum()), min_particles=mp,
                       initial_damage=float(debonded.mean()) if nb else 0.0,
                       mean_nominal_size=mean_size)


# ------------------------------------------------------------------ generators
def _block_size(length: float, height: float) -> tuple[float, float]:
    return (_finite("length", length, lo=0.0, lo_open=True),
            _finite("height", height, lo=0.0, lo_open=True))


def _offset_range(theta_deg: float, length: float, height: float) -> tuple[float, float]:
    """Range of the offset n·p over the block's corners (n the joint normal)."""
    th = math.radians(theta_deg)
    nu, nv = -math.sin(th), math.cos(th)
    vals = [nu * cu + nv * cv for cu in (0.0, length) for cv in (0.0, height)]
    return min(vals), max(vals)


def _point_at_offset(theta_deg: float, offset: float, length: float,
                     height: float) -> tuple[float, float]:
    """The point of the line {n·p = offset} nearest the block centre."""
    th = math.radians(theta_deg)
    nu, nv = -math.sin(th), math.cos(th)
    cu, cv = 0.5 * length, 0.5 * height
    d = offset - (nu * cu + nv * cv)
    return cu + d * nu, cv + d * nv


def joint_set(dip_deg: float, spacing: float, length: float, height: float,
              rng: np.random.Generator | None, width: float, *, dip_dir: str = "E",
              strength: float | None = None, name: str = "") -> list[Joint]:
    """A set of parallel persistent joints at a regular ``spacing`` across the block.

    The joint lines sit at offsets ``o + k · spacing`` along the set's normal, with
    the phase ``o`` uniform in [0, spacing) from ``rng`` (None: one joint through the
    block centre, the others symmetric about it), every line that crosses the block
    kept, in order of increasing offset.

    Parameters
    ----------
    dip_deg : float
        α ∈ [0, 90] degrees (see :class:`Joint`).
    spacing : float
        Normal distance between neighbouring joints (m, > 0).
    length, height : float
        Block size (m, > 0).
    rng : numpy.random.Generator or None
        Source of the phase.
    width : float
        Band width (m, ≥ 0).
    dip_dir, strength, name
        As in :class:`Joint`.

    Examples
    --------
    >>> js = joint_set(0.0, 0.02, 0.1, 0.05, None, 3e-3)      # transversal, every 20 mm
    >>> sorted(round(j.point[0], 3) for j in js)
    [0.01, 0.03, 0.05, 0.07, 0.09]
    """
    length, height = _block_size(length, height)
    s = _finite("spacing", spacing, lo=0.0, lo_open=True)
    probe = Joint((0.0, 0.0), dip_deg, dip_dir, width, strength)
    th = probe.line_angle_deg
    lo, hi = _offset_range(th, length, height)
    if rng is None:
        mid = 0.5 * (lo + hi)
        o = mid - s * math.floor((mid - lo) / s)
    else:
        o = lo + float(rng.uniform(0.0, s))
    out: list[Joint] = []
    k = 0
    while o + k * s < hi:
        off = o + k * s
        if off > lo:
            out.append(Joint(_point_at_offset(th, off, length, height), probe.dip_deg,
                             probe.dip_dir, probe.width, strength,
                             name=f"{name} #{len(out) + 1}".strip()))
        k += 1
    return out


def random_joint_set(n_joints: int, dip_deg: float, length: float, height: float,
                     rng: np.random.Generator, width: float, *, dip_dir: str = "E",
                     strength: float | None = None,
                     trace_length: float | None = None) -> list[Joint]:
    """``n_joints`` parallel joints at random positions, reproducible from ``rng``.

    Persistent joints (``trace_length=None``) get offsets uniform over the range for
    which the line crosses the block (sorted); joints of a given ``trace_length`` get
    centres uniform in the block.

    Parameters
    ----------
    n_joints : int
        Number of joints (≥ 0).
    dip_deg : float
        α ∈ [0, 90] degrees; ``dip_dir`` "E" or "W" (see :class:`Joint`).
    length, height : float
        Block size (m, > 0).
    rng : numpy.random.Generator
        Source of the positions.
    width : float
        Band width (m, ≥ 0).
    strength : float or None
        Tensile strength of the cut bonds (Pa), None = debonded.
    trace_length : float or None
        Trace length of each joint (m); None = persistent.

    Examples
    --------
    >>> a = random_joint_set(3, 60.0, 0.1, 0.05, np.random.default_rng(7), 1e-3)
    >>> b = random_joint_set(3, 60.0, 0.1, 0.05, np.random.default_rng(7), 1e-3)
    >>> len(a), a == b, a[0].line_angle_deg
    (3, True, 30.0)
    """
    length, height = _block_size(length, height)
    k = int(n_joints)
    if k < 0 or k != n_joints:
        raise ValueError(f"n_joints = {n_joints!r}: expected an integer >= 0")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng = {rng!r}: expected a numpy Generator")
    probe = Joint((0.0, 0.0), dip_deg, dip_dir, width, strength, length=trace_length)
    th = probe.line_angle_deg
    if trace_length is None:
        lo, hi = _offset_range(th, length, height)
        offs = np.sort(rng.uniform(lo, hi, k))
        pts = [_point_at_offset(th, float(o), length, height) for o in offs]
    else:
        pts = [(float(a), float(b)) for a, b in
               zip(rng.uniform(0.0, length, k), rng.uniform(0.0, height, k), strict=True)]
    return [Joint(p, probe.dip_deg, probe.dip_dir, probe.width, strength, length=trace_length,
                  name=f"random #{i + 1}") for i, p in enumerate(pts)]


def zhao2018_rng(seed: int) -> np.random.Generator:
    """The generator a scene draws its random Zhao 2018 joint sets (TJ1–TJ6) from: one
    stream per scene seed, apart from the packing's (``default_rng([seed, 1])``).  The
    bonds effect, the gouge bands and the study's front measure all call it, so that they
    see the same joints.

    Parameters
    ----------
    seed : int
        The scene's ``run.seed`` (≥ 0).

    Returns
    -------
    numpy.random.Generator

    Examples
    --------
    >>> a = zhao2018_joints("TJ1", 0.095, 0.0475, rng=zhao2018_rng(1))
    >>> b = zhao2018_joints("TJ1", 0.095, 0.0475, rng=zhao2018_rng(1))
    >>> [j.point for j in a] == [j.point for j in b]
    True
    """
    return np.random.default_rng([int(seed), 1])


def zhao2018_joints(config: str, length: float, height: float,
                    rng: np.random.Generator | int | None = None, spacing: float | None = None,
                    *, width: float = 3e-3) -> list[Joint]:
    """The joints of a Zhao et al. (2018) configuration (docs/scenes.md#s3-zhao2018), block frame.

    * T1: intact (no joints).
    * T2 / T3: one / two transversal joints (0°E) equally dividing the length
      (u = L/2; u = L/3, 2L/3).
    * T4 / T5: one / two longitudinal joints (90°E) equally dividing the height.
    * T6: one transversal (u = L/2) and one longitudinal (v = H/2) joint.
    * TJ1–TJ6: three joint sets with the paper's dips (e.g. TJ1 75°E, 55°E, 65°W),
      each a family of parallel persistent joints at a regular spacing with a phase
      drawn from ``rng`` (:func:`joint_set`).  The spacing is not given in the paper;
      the default is one rule for every set of every configuration,
      ``spacing = ZHAO2018_TJ_SPACING_FACTOR × width`` = 10 w (30 mm for the 3 mm
      joints).  Reason: a set of bands of width w every s debonds about the area
      fraction w/s, so three sets debond about 1 − (1 − w/s)³ = 0.27 of the block at
      s = 10 w, plus the bonds straddling the bands — the order of the paper's Table 2
      (D_ini 0.27–0.44, mean 0.34); tying s to w rather than to the block keeps
      D_ini independent of the block size.  It is not fitted per configuration; the N
      and D_ini it gives are printed by ``benchmarks/bench_packing.py`` next to the
      paper's (D_ini comes out of the paper's order, N well below it: see there).

    All joints are fully persistent, debonded (strength None), ``width`` wide
    (the paper's 3 mm, ≈ one particle diameter).

    Parameters
    ----------
    config : str
        "T1" … "T6", "TJ1" … "TJ6" (case-insensitive).
    length, height : float
        Block size (m, > 0).
    rng : numpy.random.Generator or int, optional
        Phase of the TJ sets (required for TJ configurations; ignored for T).
    spacing : float, optional
        Joint-set spacing (m, > 0) overriding the rule.
    width : float
        Joint band width (m, ≥ 0; default 3e-3).

    Examples
    --------
    >>> [j.line_angle_deg for j in zhao2018_joints("T6", 0.095, 0.05)]
    [90.0, 0.0]
    >>> js = zhao2018_joints("TJ1", 0.095, 0.05, rng=np.random.default_rng(0))
    >>> sorted({(j.dip_deg, j.dip_dir) for j in js})
    [(55.0, 'E'), (65.0, 'W'), (75.0, 'E')]
    """
    key = str(config).upper()
    if key not in ZHAO2018_CONFIGS:
        raise ValueError(f"config = {config!r}: valid Zhao 2018 configurations are "
                         f"{', '.join(ZHAO2018_CONFIGS)}")
    length, height = _block_size(length, height)
    width = _finite("width", width, lo=0.0)
    dips = ZHAO2018_CONFIGS[key]
    if not key.startswith("TJ"):
        out: list[Joint] = []
        n_t = sum(d == "0E" for d in dips)
        n_l = sum(d == "90E" for d in dips)
        for k in range(n_t):
            out.append(Joint((length * (k + 1) / (n_t + 1), 0.5 * height), 0.0, "E", width,
                             name=f"{key} transversal #{k + 1}"))
        for k in range(n_l):
            out.append(Joint((0.5 * length, height * (k + 1) / (n_l + 1)), 90.0, "E", width,
                             name=f"{key} longitudinal #{k + 1}"))
        return out
    if rng is None:
        raise ValueError(f"rng = None: configuration {key} (random joint sets) needs a numpy "
                         "Generator or an integer seed")
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(int(rng))
    s = ZHAO2018_TJ_SPACING_FACTOR * width if spacing is None else _finite(
        "spacing", spacing, lo=0.0, lo_open=True)
    if s <= 0.0:
        raise ValueError(f"width = {width!r}: the TJ spacing rule 10 × width needs width > 0 "
                         "(or give spacing)")
    out = []
    for k, d in enumerate(dips):
        alpha, dd = parse_dip(d)
        out += joint_set(alpha, s, length, height, gen, width, dip_dir=dd,
                         name=f"{key} set {k + 1} ({d})")
    return out


#: the joint constructions of :func:`lin2022_joints`
LIN2022_CONSTRUCTIONS = ("crossing_strength", "cohesion_band", "cohesion_band_cutoff")


def lin2022_joints(config: str, length: float, height: float, *,
                   width: float = 1.5e-3, construction: str = "crossing_strength",
                   friction_angle_deg: float = 30.0) -> list[Joint]:
    """The joints of a Lin et al. (2022) configuration (docs/scenes.md#s4-lin2022), block frame.

    T1–T3: one transversal joint (0°E, full height) at u = L/2; T4–T6: two, at L/3 and
    2L/3; ``width`` wide (1.5 mm).  Joint tensile strength σ: 0 for T1 and T4, 4.39 MPa
    for T2/T5 and 8.61 MPa for T3/T6.  The joints of strength 0 are debonded in every
    construction ("defined simply by debonding the particles within the joint plane":
    every bond of a disk in the band and every bond straddling it, ``select="crossing"``).
    The joints of strength σ > 0 are made by one of ``construction``:

    * ``"crossing_strength"`` (the default, kept for comparison): the bonds whose segment
      meets the band get tensile strength = cohesion = σ.
    * ``"cohesion_band"`` — as the paper says: "the joints with different tensile
      strengths are defined by reducing the bond cohesion within the joint planes" and
      "the block strength remains unchanged".  The bonds *within* the band (contact point
      in it, :class:`Joint` ``select="contact"``) get cohesion c = σ; their tensile
      strength stays the intact bond's (95 MPa).  Under PFC's linear parallel bond law
      (``criterion = "linearpbond"`` in :mod:`dem.effects.bonds`) the shear strength
      c − σ_n tan φ then vanishes at a mean tensile stress c / tan φ (1.73 σ at
      φ = 30°), so reducing the cohesion weakens the joint in tension too.
    * ``"cohesion_band_cutoff"``: the same band with c = σ tan φ, so that a joint bond in
      pure tension breaks at σ itself (the reading of σ as the bonds' tensile limit).

    The paper does not say which of the last two its σ is (or whether σ is a measured,
    macroscopic strength of the jointed specimen), hence both.

    Parameters
    ----------
    config : str
        "T1" … "T6" (case-insensitive).
    length, height : float
        Block size (m, > 0; the paper's 0.094 × 0.045).
    width : float
        Joint band width (m, ≥ 0; default 1.5e-3).
    construction : str
        One of :data:`LIN2022_CONSTRUCTIONS` (see above).
    friction_angle_deg : float
        Bond friction angle φ (degrees, [0, 90); Table 1: 30), for
        ``"cohesion_band_cutoff"``.

    Examples
    --------
    >>> js = lin2022_joints("T5", 0.094, 0.045)
    >>> [round(j.point[0], 4) for j in js], js[0].strength, js[0].bond_cohesion
    ([0.0313, 0.0627], 4390000.0, 4390000.0)
    >>> j = lin2022_joints("T3", 0.094, 0.045, construction="cohesion_band")[0]
    >>> j.strength, j.bond_cohesion, j.select, j.weakens
    (None, 8610000.0, 'contact', 'cohesion')
    >>> round(lin2022_joints("T2", 0.094, 0.045,
    ...                      construction="cohesion_band_cutoff")[0].bond_cohesion / 1e6, 3)
    2.535
    """
    key = str(config).upper()
    if key not in LIN2022_CONFIGS:
        raise ValueError(f"config = {config!r}: valid Lin 2022 configurations are "
                         f"{', '.join(LIN2022_CONFIGS)}")
    if construction not in LIN2022_CONSTRUCTIONS:
        raise ValueError(f"construction = {construction!r}: valid values are "
                         f"{', '.join(LIN2022_CONSTRUCTIONS)}")
    length, height = _block_size(length, height)
    width = _finite("width", width, lo=0.0)
    phi = _finite("friction_angle_deg", friction_angle_deg, lo=0.0, unit="degrees")
    if phi >= 90.0:
        raise ValueError(f"friction_angle_deg = {friction_angle_deg!r}: valid range [0, 90) "
                         "degrees")
    n_j, strength = LIN2022_CONFIGS[key]
    if strength is None or construction == "crossing_strength":
        kw: dict[str, object] = {"strength": strength}
    else:
        c = strength if construction == "cohesion_band" else strength * math.tan(
            math.radians(phi))
        if c <= 0.0:
            raise ValueError(f"friction_angle_deg = {friction_angle_deg!r}: the cut-off "
                             "construction needs φ > 0 (c = σ tan φ)")
        kw = {"cohesion": c, "select": "contact", "weakens": "cohesion"}
    return [Joint((length * (k + 1) / (n_j + 1), 0.5 * height), 0.0, "E", width,
                  name=f"Lin {key} #{k + 1}", **kw)  # type: ignore[arg-type]
            for k in range(n_j)]
