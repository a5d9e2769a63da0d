"""Export a rockboost scene to LAMMPS: a data file, an input script and a manifest.

:func:`export_scene` writes, into one folder,

``data.disks``
    LAMMPS data file (``atom_style sphere``, 2D): per disk the id, a type (one per
    rockboost particle group and mobility), the diameter, a density, the position and,
    in ``Velocities``, the velocity and angular velocity.  LAMMPS's ``read_data``
    computes a *sphere's* mass ``4/3 π R³ ρ`` even in 2D, so the density written is
    ``ρ_L = m / (4/3 π R³)`` with rockboost's disk mass ``m = ρ π R² T``: the masses are
    rockboost's to round-off.
``in.scene``
    The input script: ``units si``, ``dimension 2``, ``boundary m m p``, ``comm_modify vel
    yes``, ``pair_style gran/hooke/history`` (scene declares ``friction``) or ``gran/hooke``,
    one ``fix wall/gran/region granular`` per terrain plane (the ``granular`` form: LAMMPS
    22 Jul 2025's classic ``hooke/history`` wall arguments give about half the Coulomb
    force of a sliding disk), ``fix gravity``, ``fix nve/sphere disc``
    (I = ½ m R², as rockboost), ``fix enforce2d``, rockboost's time step, skin and step
    count, and a thermo line at rockboost's output cadence with step, time, total
    momentum (``mass(g)·vcm(g)``), translational kinetic energy (``compute ke``),
    rotational kinetic energy of disks and the mean number of pair contacts per disk;
    ``final.dump`` holds the final state.  ``-var bal 1`` adds static and dynamic load
    balancing (for MPI), ``-var nsteps N`` changes the number of steps.
``export.json``
    What was exported (laws with rockboost's and LAMMPS's parameters, walls, box), the
    unit conventions, warnings, and what was **not** exported.

Law conversion (see :mod:`dem.lammps.laws`)
-------------------------------------------
rockboost's normal force ``F_n = k_n δ + 2ζ sqrt(m* k_n) δ̇``, clamped at ``F_n ≥ 0``, with
``ζ = dem.laws.damping_ratio(e)`` (e the clamped contact's restitution), is LAMMPS's
``F_n = k_n δ − m_eff γ_n v_n`` with ``γ_n = 2ζ sqrt(k_n / m_eff)`` and ``limit_damping``.
Pairs use ``m_eff = m_i m_j/(m_i + m_j)``, walls ``m_eff = m_i``.  ``γ_n`` is one number
per pair style or wall fix, so it is exact for one ``m_eff`` only: for unequal masses the
export uses the median disk mass and reports (``export.json`` and stdout) the range of
restitution that LAMMPS's contacts then have.  Tangential: ``K_t = stiffness_ratio · k_n``,
``γ_t = 2 ζ_t sqrt(K_t / m_eff)`` from ``friction.damping_ratio`` (pairs; ``dampflag`` 1 when
ζ_t > 0) and no tangential dashpot on walls (``γ_t = 0``, as rockboost's terrain).

Effects
-------
``gravity``, ``contact``, ``friction``, ``terrain``, ``local_damping`` (``fix
damping/cundall α α`` after gravity and the walls: ``F (1 − α sign(F·v))`` per component,
rockboost's ``F − α |F| sign(v)``) and ``bonds`` are exported.  ``stress_proxy`` is an
observable that does not act on the disks: it is listed under ``not_exported`` (the LAMMPS
run has no stress proxy).  ``base_shaking`` moves the terrain and changes the dynamics: the
export is refused.  Any other effect is refused (never dropped silently).

Bonded scenes (LAMMPS's BPM package, :mod:`dem.lammps.bpm`)
-----------------------------------------------------------
With ``[effects.bonds]`` the export writes ``atom_style bpm/sphere``, the intact bonds in
the data file's ``Bonds`` section and their ``bond_style bpm/rotational`` coefficients in
``bonds.coeffs`` (one type per distinct bond, or ``bond_types`` bins), ``newton on off``,
``special_bonds lj/coul 1 1 1`` with ``overlay/pair yes`` (the contact law acts between
bonded disks, as in rockboost), ``fix nve/bpm/sphere disc`` and a thermo column
``v_damage`` (fraction of the bonds broken, debonded joints included).  The contact law
becomes ``pair_style granular`` (Hooke, ``damping coeff_restitution`` with each pair's own
m*, so exact for polydisperse disks; ``limit_damping``; linear history tangential) and the
walls ``coeff_restitution`` too.  Only the ``summed`` break criterion has a BPM equivalent:
``pc2004`` and ``linearpbond`` are refused with a one-line :class:`SceneError`.  Where the
laws differ (total-displacement vs incremental bond, the shear lever arm at the bond's
midpoint, the signed normal term of BPM's criterion, break timing, the contact torque
lever, local damping at zero velocity) is listed in :data:`dem.lammps.bpm.LAW_DIFFERENCES`,
written to ``export.json`` and measured in ``docs/lammps.md``.

Terrain
-------
Each straight terrain segment becomes an infinite plane region (``region plane``, normal
towards the disks) with the segment's own stiffness, damping and friction; collinear
neighbouring segments with equal materials share one plane.  This is exact when the
terrain bounds a convex region with concave (valley) corners only, such as an incline
meeting a floor, as long as the wall overlap stays below ``R (1 − cos θ)`` (θ the turn
angle of a corner, recorded in ``export.json``).  Convex breaks, faceted arcs (turn angles
below :data:`MIN_TURN_DEG`) and segments that a plane would extend through are refused with
a :class:`~dem.effects.base.SceneError`.  Open segment ends are extended to infinity in
LAMMPS (a disk passing one slides on instead of falling off): they are listed in
``export.json``.

Examples
--------
>>> import tempfile, dem
>>> scene = dem.load_scene("bench_kink", n_particles=100)
>>> with tempfile.TemporaryDirectory() as d:
...     ex = export_scene(scene, d, quiet=True)
...     ex.manifest["pair"]["style"], len(ex.manifest["walls"])
('gran/hooke/history', 4)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects.base import SceneError
from dem.lammps.bpm import (
    LAW_DIFFERENCES,
    bond_coefficients,
    check_bonds,
    granular_pair_model,
    granular_wall_model,
)
from dem.laws import damping_ratio, restitution
from dem.scene import Scene
from dem.tables import SEG
from dem.terrain_geometry import wall_offsets

__all__ = [
    "EXPORTED_EFFECTS",
    "MIN_TURN_DEG",
    "NOT_EXPORTED_OBSERVABLES",
    "REFUSED_EFFECTS",
    "Export",
    "export_scene",
    "lammps_density",
    "pair_law",
    "terrain_planes",
]

#: Effects that the export reproduces in LAMMPS.
EXPORTED_EFFECTS = ("gravity", "contact", "friction", "terrain", "bonds", "local_damping")
#: Observable-only effects: not exported, listed in ``export.json`` and printed.
NOT_EXPORTED_OBSERVABLES = {
    "stress_proxy": "observable only (does not act on the disks): the LAMMPS run has no "
                    "stress proxy; compare it in rockboost",
}
#: Effects that change the dynamics and that LAMMPS's export cannot express: refused.
REFUSED_EFFECTS = {
    "base_shaking": "moves the terrain (prescribed base acceleration), which changes the "
                    "dynamics; the export writes static walls only",
}
#: Smallest turn angle (deg) of a concave terrain corner that the plane walls reproduce;
#: a smaller one (a faceted arc) is exact only for overlaps below R (1 − cos θ) < 2 % R.
MIN_TURN_DEG = math.degrees(math.acos(0.98))

_FMT = "{:.17g}"


def _f(x: float) -> str:
    return _FMT.format(float(x))


@dataclass
class Export:
    """Paths and manifest of one export (see :func:`export_scene`)."""

    directory: Path
    data_path: Path
    input_path: Path
    manifest_path: Path
    manifest: dict[str, Any]
    warnings: list[str] = field(default_factory=list)


def lammps_density(mass: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Density for LAMMPS's ``read_data`` so that its sphere mass ``4/3 π R³ ρ`` is ``mass``.

    Parameters
    ----------
    mass, radius : ndarray
        rockboost disk masses (kg) and radii (m).

    Returns
    -------
    ndarray
        ``ρ_L = m / (4/3 π R³)`` (kg/m³ of a sphere).

    Examples
    --------
    >>> import numpy as np
    >>> rho = lammps_density(np.array([1.0]), np.array([0.5]))
    >>> float(4.0 / 3.0 * np.pi * 0.5**3 * rho[0])
    1.0
    """
    return np.asarray(mass, float) / (4.0 / 3.0 * math.pi * np.asarray(radius, float) ** 3)


def _gamma(zeta: float, k: float, m_eff: float) -> float:
    """LAMMPS γ (1/s) of the dashpot ``2 ζ sqrt(m_eff k)``: ``2 ζ sqrt(k / m_eff)``."""
    return 2.0 * zeta * math.sqrt(k / m_eff)


def _wall_model(kn: float, gamma_n: float, kt: float, mu: float) -> str:
    """``fix wall/gran granular`` model: Hooke, dashpot ``m_i γ_n v_n`` clamped at F_n >= 0,
    tangential spring with Coulomb cap and no tangential dashpot (rockboost's terrain).

    The ``granular`` form is written rather than the classic ``hooke/history`` arguments: in
    LAMMPS 22 Jul 2025 the classic wall form gives about half the Coulomb force of a sliding
    disk (checked on ``rolling_disk``), while this form reproduces it to round-off.

    Examples
    --------
    >>> _wall_model(1e7, 900.0, 2e6, 0.3)
    'hooke 10000000 900 tangential linear_history 2000000 0 0.29999999999999999 damping mass_velocity limit_damping'
    """
    tang = (f"linear_history {_f(kt)} 0 {_f(mu)}" if mu > 0 else "linear_nohistory 0 0")
    return f"hooke {_f(kn)} {_f(gamma_n)} tangential {tang} damping mass_velocity limit_damping"


def _e_range(gamma: float, k: float, m_effs: list[float]) -> tuple[float, float]:
    es = [restitution(gamma / (2.0 * math.sqrt(k / m))) for m in m_effs]
    return min(es), max(es)


def _reference_masses(scene: Scene) -> tuple[float, float, float, bool]:
    """(median, min, max) mass of the mobile disks and whether they are all equal."""
    m = scene.mass[scene.particles.mobile] if scene.particles.mobile.any() else scene.mass
    lo, hi = float(m.min()), float(m.max())
    return float(np.median(m)), lo, hi, bool(np.isclose(lo, hi, rtol=1e-12, atol=0.0))


def pair_law(scene: Scene) -> dict[str, Any]:
    """LAMMPS pair style and arguments for the scene's ``contact`` (and ``friction``).

    Parameters
    ----------
    scene : Scene
        A scene that declares ``contact``.

    Returns
    -------
    dict
        ``style``, ``args`` (the ``pair_style`` arguments after the style name),
        ``kn``, ``kt``, ``gamma_n``, ``gamma_t``, ``xmu``, ``dampflag``, ``m_eff`` used,
        rockboost's ``restitution``/``zeta``, and ``restitution_range`` (the restitution
        LAMMPS's contacts have over the scene's pairs; one value for equal masses).

    Examples
    --------
    >>> import dem
    >>> law = pair_law(dem.load_scene("bench_kink", n_particles=100))
    >>> law["style"], round(law["gamma_n"], 9), law["args"].endswith("limit_damping")
    ('gran/hooke/history', 200.0, True)
    """
    c = scene.effects["contact"].values
    kn, e = c["stiffness"], c["restitution"]
    zeta = damping_ratio(e)
    med, lo, hi, equal = _reference_masses(scene)
    m_eff = med / 2.0
    gn = _gamma(zeta, kn, m_eff)
    fr = scene.effects.get("friction")
    if fr is not None:
        style = "gran/hooke/history"
        kt = fr.values["stiffness_ratio"] * kn
        zt = fr.values["damping_ratio"]
        gt = _gamma(zt, kt, m_eff)
        xmu = fr.values["mu"]
    else:
        style, kt, zt, gt, xmu = "gran/hooke", 2.0 / 7.0 * kn, 0.0, 0.0, 0.0
    dampflag = 1 if gt > 0.0 else 0
    pairs = [lo / 2.0, hi / 2.0, lo * hi / (lo + hi)]
    args = " ".join([_f(kn), _f(kt), _f(gn), _f(gt), _f(xmu), str(dampflag), "limit_damping"])
    return {
        "style": style, "args": args, "kn": kn, "kt": kt, "gamma_n": gn, "gamma_t": gt,
        "xmu": xmu, "dampflag": dampflag, "m_eff": m_eff, "restitution": e, "zeta": zeta,
        "zeta_t": zt, "restitution_range": list(_e_range(gn, kn, pairs)), "exact": equal,
    }


def _seg_side(scene: Scene, seg: np.ndarray) -> np.ndarray:
    """Unit normal of each segment pointing towards the disks (their centroid)."""
    p = scene.particles
    cx, cy = float(np.mean(p.x)), float(np.mean(p.y))
    normals = np.zeros((len(seg), 2))
    for s, row in enumerate(seg):
        nx, ny = -row[SEG["uy"]], row[SEG["ux"]]
        side = 1.0 if (cx - row[0]) * nx + (cy - row[1]) * ny >= 0.0 else -1.0
        normals[s] = side * np.array([nx, ny]) + 0.0
    return normals


def _segments_cross(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two segments (x0, y0, x1, y1) intersect (touching included)."""
    def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    p1, p2, q1, q2 = a[:2], a[2:4], b[:2], b[2:4]
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    scale = max(1.0, float(np.max(np.abs(np.concatenate([a[:4], b[:4]])))))
    tol = 1e-12 * scale * scale
    return d1 * d2 <= tol and d3 * d4 <= tol


def terrain_planes(scene: Scene) -> tuple[list[dict[str, Any]], list[str]]:
    """The terrain as LAMMPS plane walls, or a :class:`SceneError` where planes differ.

    Parameters
    ----------
    scene : Scene
        A scene with a terrain of straight segments.

    Returns
    -------
    planes : list of dict
        One per plane: ``point`` (x, y), ``normal`` (unit, towards the disks),
        ``segments`` (indices in :meth:`Scene.segment_table`), ``parts`` (terrain part
        names), ``kn``, ``kt``, ``restitution``, ``zeta``, ``mu``.
    notes : list of str
        Where LAMMPS's planes and rockboost's finite segments may differ (open ends,
        the overlap below which a concave corner is exact).

    Raises
    ------
    SceneError
        On a convex break, a faceted arc, a plane that would cut through another part
        of the terrain, or disks on both sides of a segment.

    Examples
    --------
    >>> import dem
    >>> planes, notes = terrain_planes(dem.load_scene("s1_kink", slope_deg=60))
    >>> [p["parts"] for p in planes], [round(c, 6) for c in planes[1]["normal"]]
    ([['slope'], ['floor']], [0.0, 1.0])
    """
    seg = scene.segment_table()
    if len(seg) == 0:
        return [], []
    rest = scene.segment_restitution()
    names = [part.name for part in scene.terrain for _ in range(len(part.points) - 1)]
    nrm = _seg_side(scene, seg)
    p = scene.particles
    rmin = float(p.radius.min())
    notes: list[str] = []
    # disks must all lie on the plane's side (a LAMMPS plane is one-sided)
    for s, row in enumerate(seg):
        # each disk's offset from its nearest point of the segment (the kernel's contact
        # geometry): across the segment the signed distance, along it how far past an end
        dx, dy = wall_offsets(p.x, p.y, seg, s)
        d = dx * nrm[s, 0] + dy * nrm[s, 1]
        past_end = dx * row[SEG["ux"]] + dy * row[SEG["uy"]]
        if np.any((np.abs(past_end) < p.radius) & (d < -p.radius)):
            raise SceneError(
                f"terrain part {names[s]!r} (segment {s}) has disks on both sides; a LAMMPS "
                "wall/gran/region plane is one-sided: the terrain cannot be exported"
            )
    # concave/convex corners at joined vertices
    for s, row in enumerate(seg):
        q = int(row[SEG["next"]])
        if q < 0:
            continue
        u_q = seg[q, SEG["ux"]:SEG["uy"] + 1]
        u_s = row[SEG["ux"]:SEG["uy"] + 1]
        sin_t = float(u_q @ nrm[s])
        turn = math.degrees(math.atan2(abs(sin_t), float(u_q @ u_s)))
        where = f"({row[2]:.6g}, {row[3]:.6g})"
        if sin_t < -1e-12:
            raise SceneError(
                f"terrain has a convex break at {where} between parts {names[s]!r} and "
                f"{names[q]!r} (turn {turn:.3g} deg): LAMMPS plane walls are infinite and "
                "would cut into the disks' side; only concave corners (e.g. incline + floor) "
                "can be exported"
            )
        if abs(sin_t) <= 1e-12:
            continue  # collinear: merged below
        if turn < MIN_TURN_DEG:
            raise SceneError(
                f"terrain corner at {where} between parts {names[s]!r} and {names[q]!r} turns "
                f"by only {turn:.3g} deg (a faceted arc, e.g. terrain.arc_radius > 0): with "
                "infinite LAMMPS planes a disk near it would touch both facets once its overlap "
                f"exceeds R (1 - cos theta) = {rmin * (1 - math.cos(math.radians(turn))):.3g} m; "
                "use a sharp kink (terrain.arc_radius = 0) or a corner of at least "
                f"{MIN_TURN_DEG:.3g} deg"
            )
        lim = rmin * (1.0 - math.cos(math.radians(turn)))
        notes.append(
            f"corner at {where} ({names[s]} -> {names[q]}, turn {turn:.4g} deg) is exact while "
            f"the disk-terrain overlap stays below R (1 - cos theta) = {lim:.4g} m"
        )
    # a plane must not extend through another segment that it does not cross
    for a in range(len(seg)):
        for b in range(len(seg)):
            if a == b or seg[a, SEG["next"]] == b or seg[a, SEG["prev"]] == b:
                continue
            d = [(seg[b, 0] - seg[a, 0]) * nrm[a, 0] + (seg[b, 1] - seg[a, 1]) * nrm[a, 1],
                 (seg[b, 2] - seg[a, 0]) * nrm[a, 0] + (seg[b, 3] - seg[a, 1]) * nrm[a, 1]]
            if min(d) < -1e-9 * max(1.0, seg[b, SEG["length"]]) and not _segments_cross(
                    seg[a], seg[b]):
                raise SceneError(
                    f"the infinite LAMMPS plane of terrain part {names[a]!r} (segment {a}) "
                    f"passes through part {names[b]!r} (segment {b}) without meeting it: a "
                    "convex or disjoint terrain cannot be written as plane walls"
                )
    # open ends: an unjoined end whose extension stays inside every other plane
    for s, row in enumerate(seg):
        u = row[SEG["ux"]:SEG["uy"] + 1]
        for end, link, out in (((row[0], row[1]), SEG["prev"], -u),
                               ((row[2], row[3]), SEG["next"], u)):
            if row[link] >= 0:
                continue
            probe = np.array(end) + 1e-6 * max(1.0, row[SEG["length"]]) * out
            hidden = any(float((probe - seg[b, :2]) @ nrm[b]) < 0.0
                         for b in range(len(seg)) if b != s)
            if not hidden:
                notes.append(
                    f"open end of part {names[s]!r} at ({end[0]:.6g}, {end[1]:.6g}): LAMMPS's "
                    "plane continues past it (a disk passing it slides on in LAMMPS, falls off "
                    "in rockboost)"
                )
    # merge collinear joined segments with equal materials
    mat_cols = [SEG["kn"], SEG["zeta"], SEG["mu"], SEG["kt"]]
    planes: list[dict[str, Any]] = []
    owner = [-1] * len(seg)
    for s in range(len(seg)):
        prev = int(seg[s, SEG["prev"]])
        if prev >= 0 and owner[prev] >= 0:
            pl = planes[owner[prev]]
            same_line = abs(float(seg[s, SEG["ux"]:SEG["uy"] + 1] @ nrm[prev])) <= 1e-12
            if same_line:
                if not np.allclose(seg[s, mat_cols], seg[prev, mat_cols], rtol=1e-12, atol=0):
                    raise SceneError(
                        f"terrain parts {names[prev]!r} and {names[s]!r} are collinear with "
                        "different materials: one infinite LAMMPS plane cannot carry both"
                    )
                pl["segments"].append(s)
                if names[s] not in pl["parts"]:
                    pl["parts"].append(names[s])
                owner[s] = owner[prev]
                continue
        owner[s] = len(planes)
        row = seg[s]
        planes.append({
            "point": [float(row[0]), float(row[1])], "normal": [float(v) for v in nrm[s]],
            "segments": [s], "parts": [names[s]], "kn": float(row[SEG["kn"]]),
            "kt": float(row[SEG["kt"]]), "restitution": float(rest[s]),
            "zeta": float(row[SEG["zeta"]]), "mu": float(row[SEG["mu"]]),
        })
    # an unjoined segment collinear with another plane would double the wall force
    for a in range(len(planes)):
        for b in range(a + 1, len(planes)):
            na, nb = np.array(planes[a]["normal"]), np.array(planes[b]["normal"])
            off = (np.array(planes[b]["point"]) - np.array(planes[a]["point"])) @ na
            if abs(float(na @ nb) - 1.0) < 1e-12 and abs(float(off)) < 1e-9:
                raise SceneError(
                    f"terrain parts {planes[a]['parts']} and {planes[b]['parts']} lie on one "
                    "line but are not joined: one infinite LAMMPS plane would act twice"
                )
    return planes, notes


def _check_effects(scene: Scene) -> list[dict[str, str]]:
    check_bonds(scene)
    not_exported = []
    for name in scene.effects:
        if name in EXPORTED_EFFECTS:
            continue
        if name in NOT_EXPORTED_OBSERVABLES:
            not_exported.append({"effect": name, "reason": NOT_EXPORTED_OBSERVABLES[name]})
            continue
        why = REFUSED_EFFECTS.get(name, "no LAMMPS exporter is written for it")
        raise SceneError(
            f"effects.{name} cannot be exported to LAMMPS: {why}; remove it from the scene "
            f"(e.g. a copy without [effects.{name}]) to export the rest"
        )
    if "contact" not in scene.effects and scene.n_particles > 1:
        not_exported.append({"effect": "contact", "reason": "not declared: disks pass through "
                             "each other in rockboost, and in LAMMPS (pair_style zero)"})
    return not_exported


def export_scene(scene: Scene, out: str | Path, *, quiet: bool = False,
                 bond_types: int | None = None) -> Export:
    """Write ``data.disks``, ``in.scene`` and ``export.json`` for a scene (module docstring).

    Parameters
    ----------
    scene : Scene
        A validated scene (:func:`dem.load_scene`).
    out : path
        Output folder (created).
    quiet : bool, optional
        Do not print the summary (warnings and what was not exported) to stdout.
    bond_types : int, optional
        Bonded scenes: at most this many BPM bond types (quantile bins with their members'
        mean coefficients, :func:`dem.lammps.bpm.bond_coefficients`); default one type per
        distinct bond (exact).

    Returns
    -------
    Export
        Paths and the manifest (the content of ``export.json``).

    Raises
    ------
    SceneError
        For an effect or a terrain that LAMMPS's export cannot reproduce (the message
        names it and says why).

    Examples
    --------
    >>> import tempfile, dem
    >>> with tempfile.TemporaryDirectory() as d:
    ...     ex = export_scene(dem.load_scene("s1_kink", n_particles=20), d, quiet=True)
    ...     [x["effect"] for x in ex.manifest["not_exported"]]
    ['stress_proxy']
    """
    not_exported = _check_effects(scene)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    p = scene.particles
    n = p.n
    if n == 0:
        raise SceneError("the scene has no particles: nothing to export")
    mass = scene.mass
    warnings: list[str] = []

    # ------------------------------------------------------------------ types and groups
    gnames = {gid: name for name, gid in scene.groups.items()}
    keys = sorted({(int(g), bool(mob)) for g, mob in zip(p.group, p.mobile, strict=True)},
                  key=lambda k: (not k[1], k[0]))
    type_of = {k: t + 1 for t, k in enumerate(keys)}
    types = np.array([type_of[(int(g), bool(mob))] for g, mob in zip(p.group, p.mobile, strict=True)])
    mobile_types = [type_of[k] for k in keys if k[1]]

    # ------------------------------------------------------------------ laws
    med, mlo, mhi, equal = _reference_masses(scene)
    bonded = "bonds" in scene.effects and scene.bonds is not None and scene.bonds.n > 0
    bc = bond_coefficients(scene, bond_types) if bonded else None
    pair: dict[str, Any] | None = None
    if "contact" in scene.effects:
        pair = ({"style": "granular", **granular_pair_model(scene), "exact": True} if bonded
                else pair_law(scene))
    if pair is not None and not pair["exact"]:
        lo, hi = pair["restitution_range"]
        warnings.append(
            f"POLYDISPERSE: LAMMPS gran/hooke has one gamma_n; set for the median pair "
            f"(m_eff = {pair['m_eff']:.6g} kg), so LAMMPS's pair restitution ranges over "
            f"[{lo:.4f}, {hi:.4f}] instead of rockboost's {pair['restitution']:.4f} "
            f"(masses {mlo:.6g}..{mhi:.6g} kg)"
        )
    walls: list[dict[str, Any]] = []
    notes: list[str] = []
    if "terrain" in scene.effects:
        planes, notes = terrain_planes(scene)
        for k, pl in enumerate(planes):
            gn = _gamma(pl["zeta"], pl["kn"], med)
            if bonded:  # coeff_restitution: each disk's own mass, exact for any masses
                args = granular_wall_model(pl["kn"], pl["zeta"], pl["kt"], pl["mu"],
                                           f"terrain part {'/'.join(pl['parts'])}")
                elo = ehi = pl["restitution"]
            else:
                args = _wall_model(pl["kn"], gn, pl["kt"], pl["mu"])
                elo, ehi = _e_range(gn, pl["kn"], [mlo, mhi])
            if not equal and not bonded:
                warnings.append(
                    f"POLYDISPERSE: wall {k} ({'/'.join(pl['parts'])}) gamma_n set for the median "
                    f"mass {med:.6g} kg: LAMMPS wall restitution ranges over [{elo:.4f}, "
                    f"{ehi:.4f}] instead of {pl['restitution']:.4f}"
                )
            walls.append({**pl, "id": f"w{k}", "style": "granular", "args": args, "gamma_n": gn,
                          "gamma_t": 0.0, "m_eff": med, "restitution_range": [elo, ehi]})
    elif scene.terrain:
        not_exported.append({"effect": "terrain geometry", "reason": "effects.terrain is not "
                             "declared, so the terrain exerts no force in rockboost either"})

    # ------------------------------------------------------------------ box
    seg = scene.segment_table()
    xs = np.concatenate([p.x - p.radius, p.x + p.radius, seg[:, 0], seg[:, 2]])
    ys = np.concatenate([p.y - p.radius, p.y + p.radius, seg[:, 1], seg[:, 3]])
    rmax = float(p.radius.max())
    pad = 2.0 * rmax
    box = [float(xs.min() - pad), float(xs.max() + pad), float(ys.min() - pad),
           float(ys.max() + pad)]

    # ------------------------------------------------------------------ data file
    rho_l = lammps_density(mass, p.radius)
    head = [f"{n} atoms", f"{len(keys)} atom types"]
    if bc is not None:
        head += [f"{len(bc.i)} bonds", f"{bc.n_types} bond types"]
    lines = [f"LAMMPS data file: rockboost scene {scene.name} (dem.lammps.export; "
             f"hash {scene.content_hash()[:12]})", "", *head, "",
             f"{_f(box[0])} {_f(box[1])} xlo xhi", f"{_f(box[2])} {_f(box[3])} ylo yhi",
             f"{_f(-rmax)} {_f(rmax)} zlo zhi", "",
             "Atoms # bpm/sphere" if bonded else "Atoms # sphere", ""]
    mol = "1 " if bonded else ""  # bpm/sphere: id molecule type diameter density x y z
    for i in range(n):
        lines.append(f"{i + 1} {mol}{types[i]} {_f(2.0 * p.radius[i])} {_f(rho_l[i])} "
                     f"{_f(p.x[i])} {_f(p.y[i])} 0")
    vx = np.where(p.mobile, p.vx, 0.0)
    vy = np.where(p.mobile, p.vy, 0.0)
    w = np.where(p.mobile, p.omega, 0.0)
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(f"{i + 1} {_f(vx[i])} {_f(vy[i])} 0 0 0 {_f(w[i])}")
    if bc is not None:
        lines += ["", "Bonds", ""]
        lines += [f"{k + 1} {t} {a + 1} {b + 1}"
                  for k, (t, a, b) in enumerate(zip(bc.types, bc.i, bc.j, strict=True))]
        coeff_lines = ["# bpm/rotational bond_coeff per type: K_r K_s K_t K_b F_rc F_sc T_tc "
                       "T_bc gamma_n gamma_s gamma_r gamma_t (SI), from rockboost's bonds"]
        coeff_lines += [f"bond_coeff {t + 1} " + " ".join(_f(v) for v in row)
                        for t, row in enumerate(bc.coeffs)]
        (out / "bonds.coeffs").write_text("\n".join(coeff_lines) + "\n")
    data_path = out / "data.disks"
    data_path.write_text("\n".join(lines) + "\n")

    # ------------------------------------------------------------------ input script
    per = max(1, int(round(scene.run.output_interval / scene.dt)))
    g = scene.effects["gravity"].values["g"] if "gravity" in scene.effects else 0.0
    mob = "mobile"
    L: list[str] = [
        f"# LAMMPS input for rockboost scene {scene.name!r}, written by dem.lammps.export",
        "# (see export.json for the conversions and for what was not exported).",
        "# Run: lmp -in in.scene   or   mpirun -np 2 lmp -in in.scene -var bal 1",
        f"variable  nsteps index {scene.n_steps}",
        "variable  bal    index 0          # 1 = static + dynamic load balancing (MPI)",
        "variable  final  index final.dump",
        "units     si",
        "dimension 2",
        f"atom_style {'bpm/sphere' if bonded else 'sphere'}",
        "boundary  m m p",
        # BPM bonds that can break need every bond on both disks' ranks (newton bond off)
        "newton    on off" if bonded else "newton    on",
        f"comm_modify vel yes cutoff {_f(4.0 * rmax + 2.0 * scene.skin)}" if bonded
        else "comm_modify vel yes",
        *(["# the contact law acts between bonded disks too (as in rockboost): weights 1 1 1",
           "special_bonds lj/coul 1.0 1.0 1.0"] if bonded else []),
        "read_data data.disks" + (" extra/special/per/atom 4" if bonded else ""),
        *(["bond_style bpm/rotational overlay/pair yes smooth no break yes",
           "include   bonds.coeffs"] if bonded else []),
        f"group     {mob} type {' '.join(map(str, mobile_types))}" if mobile_types
        else f"group     {mob} empty",
    ]
    for (gid, is_mob), t in type_of.items():
        L.append(f"group     g_{gnames.get(gid, gid)}{'' if is_mob else '_fixed'} type {t}")
    L += [f"neighbor  {_f(scene.skin)} bin", "neigh_modify delay 0 every 1 check yes"]
    if pair is not None and bonded:
        L += [f"# Hooke k_n; damping coeff_restitution with the unclamped-equivalent e = "
              f"{pair['e_lammps']:.17g} of rockboost's zeta = {pair['zeta']:.17g} (each pair's "
              "own m*), limit_damping; tangential k_t, x_gamma_t, mu",
              "pair_style granular", f"pair_coeff * * {pair['model']}"]
    elif pair is not None:
        L += [f"# k_n, k_t, gamma_n = 2 zeta sqrt(k_n/m_eff) with m_eff = {pair['m_eff']:.17g} "
              f"(zeta = {pair['zeta']:.17g} from e = {pair['restitution']:.17g}, clamped law), "
              "gamma_t, xmu, dampflag",
              f"pair_style {pair['style']} {pair['args']}", "pair_coeff * *"]
    else:
        L += ["pair_style zero 1.0", "pair_coeff * *"]
    integ = "nve/bpm/sphere disc" if bonded else "nve/sphere disc"
    L += [f"timestep  {_f(scene.dt)}", f"fix       integ {mob} {integ}"]
    if g > 0:
        L.append(f"fix       grav {mob} gravity {_f(g)} vector 0 -1 0")
    for wl in walls:
        (px, py), (nx, ny) = wl["point"], wl["normal"]
        meff = "each disk's m_i" if bonded else f"m_i = {wl['m_eff']:.17g}"
        L += [f"# wall {wl['id']}: terrain {'/'.join(wl['parts'])} (segments {wl['segments']}), "
              f"e = {wl['restitution']:.17g}, m_eff = {meff}, no tangential dashpot",
              f"region    {wl['id']} plane {_f(px)} {_f(py)} 0 {_f(nx)} {_f(ny)} 0 units box",
              f"fix       {wl['id']} all wall/gran/region granular {wl['args']} "
              f"region {wl['id']}"]
    L.append("fix       e2d all enforce2d")
    if "local_damping" in scene.effects:
        a = scene.effects["local_damping"].values["alpha"]
        L += ["# Cundall local damping on the total force and torque (the last force fix)",
              f"fix       ldamp {mob} damping/cundall {_f(a)} {_f(a)}"]
    thermo_extra = ""
    if bc is not None:
        L += ["compute   nb all nbond/atom",
              "compute   nbsum all reduce sum c_nb",
              f"variable  damage equal ({bc.n_total}-c_nbsum/2)/{bc.n_total}"]
        thermo_extra = " v_damage"
    L += [f"compute   ke {mob} ke",
          "compute   om all property/atom omegaz radius mass",
          "variable  erot_a atom 0.25*c_om[3]*c_om[2]*c_om[2]*c_om[1]*c_om[1]  # disc: I = m R^2/2",
          f"compute   erot {mob} reduce sum v_erot_a",
          "compute   cn all contact/atom",
          "compute   cavg all reduce ave c_cn",
          f"variable  px equal mass({mob})*vcm({mob},x)",
          f"variable  py equal mass({mob})*vcm({mob},y)",
          "variable  ker equal c_erot",
          f"thermo_style custom step time v_px v_py c_ke v_ker c_cavg atoms{thermo_extra}",
          "thermo_modify norm no lost ignore flush yes format float %.17g",
          f"thermo    {per}",
          'if "${bal} > 0" then "balance 1.0 shift xy 20 1.0"',
          'if "${bal} > 0" then "run 0 post no"',
          "# dynamic balancing after the first run (it creates the history fixes)",
          'if "${bal} > 0" then "fix lb all balance 500 1.05 shift xy 20 1.0"',
          "run       ${nsteps}",
          "write_dump all custom ${final} id type x y vx vy omegaz radius mass "
          "modify sort id format float %.17g"]
    input_path = out / "in.scene"
    input_path.write_text("\n".join(L) + "\n")

    # ------------------------------------------------------------------ manifest
    manifest: dict[str, Any] = {
        "scene": scene.name, "scene_hash": scene.content_hash(),
        "files": {"data": data_path.name, "input": input_path.name, "log": "log.lammps",
                  "final_dump": "final.dump"},
        "n_particles": n, "dt": scene.dt, "n_steps": scene.n_steps, "skin": scene.skin,
        "output_every_steps": per, "gravity": g,
        "units": {
            "lammps_units": "si (rockboost is SI: no scaling of lengths, times, forces)",
            "mass": "data file density rho_L = m / (4/3 pi R^3) so that read_data's sphere mass "
                    "equals rockboost's disk mass m = rho pi R^2 T (T = scene.thickness = "
                    f"{scene.thickness:g} m)",
            "stiffness": "k_n identical (N/m: force per overlap of a disk of thickness T)",
            "gamma_n": "gamma_n = 2 zeta sqrt(k_n / m_eff) (1/s), zeta = dem.laws.damping_ratio(e) "
                       "(clamped law) with limit_damping; m_eff = m_i m_j/(m_i+m_j) for pairs, "
                       "m_i for walls",
            "gamma_t": "gamma_t = 2 zeta_t sqrt(k_t / m_eff) from friction.damping_ratio; walls 0",
            "k_t": "k_t = stiffness_ratio k_n",
            "moment_of_inertia": "fix nve/sphere disc: I = m R^2 / 2 (rockboost's)",
            "rotational_ke": "sum 1/4 m R^2 omega_z^2 (compute erotate/sphere would use the "
                             "sphere's 2/5 m R^2)",
            "time": "t = step * dt in both codes (same dt, same start)",
        },
        "types": [{"type": t, "group": gnames.get(gid, str(gid)), "mobile": is_mob,
                   "count": int(np.sum(types == t))} for (gid, is_mob), t in type_of.items()],
        "mass": {"min": mlo, "max": mhi, "median": med, "equal": equal},
        "pair": pair, "walls": walls, "terrain_notes": notes,
        "box": {"x": box[:2], "y": box[2:], "boundary": "m m p (shrink-wrapped: no disk is lost)"},
        "thermo_columns": {"Step": "step", "Time": "t (s)", "v_px": "sum m vx (mobile)",
                           "v_py": "sum m vy (mobile)", "c_ke": "translational KE (J)",
                           "v_ker": "rotational KE (J)", "c_cavg": "pair contacts per disk"},
        "not_exported": not_exported, "warnings": warnings,
        "lammps_version_required": "29 Sep 2021 or newer (limit_damping)",
    }
    if "local_damping" in scene.effects:
        manifest["local_damping"] = {
            "alpha": scene.effects["local_damping"].values["alpha"],
            "lammps": "fix damping/cundall alpha alpha (force and torque), after gravity and "
                      "walls: F (1 - alpha sign(F v)) per component, as rockboost's "
                      "F - alpha |F| sign(v)"}
    if bc is not None:
        manifest["bonds"] = {
            "style": "bpm/rotational overlay/pair yes smooth no break yes",
            "n_bonds": int(len(bc.i)), "n_total": bc.n_total,
            "n_broken_at_start": bc.n_total - int(len(bc.i)), "n_types": bc.n_types,
            "max_coefficient_deviation": bc.max_deviation,
            "coefficients": "K_r = k_n, K_s = k_s, K_b = K_t = k_m, F_rc = sigma_t A, F_sc = c A, "
                            "T_bc = sigma_t I / Rbar, T_tc = 1e300 (no twist in 2D), no bond "
                            "damping; file bonds.coeffs",
            "criterion": "summed", "damage": "v_damage = (n_total - intact) / n_total"}
        manifest["files"]["bond_coeffs"] = "bonds.coeffs"
        manifest["thermo_columns"]["v_damage"] = "fraction of the bonds broken"
        manifest["law_differences"] = list(LAW_DIFFERENCES)
        manifest["lammps_version_required"] = ("a build with the BPM package and fix "
                                               "damping/cundall (e.g. PyPI's lammps, 22 Jul 2025)")
    manifest_path = out / "export.json"
    manifest_path.write_text(json.dumps(manifest, indent=2, default=float))
    if not quiet:
        print(f"exported {scene.name!r} ({n} disks, {len(walls)} walls) to {out}")
        for item in not_exported:
            print(f"  NOT EXPORTED: {item['effect']}: {item['reason']}")
        for wmsg in warnings:
            print(f"  WARNING: {wmsg}")
        for note in notes:
            print(f"  note: {note}")
    return Export(out, data_path, input_path, manifest_path, manifest, warnings)
