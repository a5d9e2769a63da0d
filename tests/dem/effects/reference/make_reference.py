"""Write the per-effect reference tables ``<effect>.json`` next to this file.

Each table holds small scenes (a contact, a bond, a disk on a terrain vertex, ...) and the
forces, torques and energies the laws give for them, derived here with SymPy from the laws as
the effect modules document them, not by calling the DEM:

* contact (``dem.effects.contact``): F_n = k_n δ + c_n δ̇, c_n = 2 ζ sqrt(m* k_n), clamped at
  F_n ≥ 0; ζ the damping ratio whose *clamped* law rebounds with the restitution e
  (``dem.laws``), found here from the solution of m* δ̈ + c_n δ̇ + k_n δ = 0 (SymPy ``dsolve``);
  dashpot work ½ dt δ̇ (F_d,old + F_d,new);
* friction (``dem.effects.friction``): ξ += v_t dt, F_t = −k_t ξ − c_t v_t,
  c_t = 2 ζ_t sqrt(m* k_t), |F_t| ≤ μ F_n (then ξ = −(F_t + c_t v_t)/k_t);
* terrain (``dem.effects.terrain``): the same normal law against the nearest point of each
  segment, a shared vertex counted once, dashpot with the disk's mass;
* bonds (``dem.effects.bonds``): F_n += k_n δ̇ dt, F_s −= k_s v_t dt, M −= k_m (ω_i − ω_j) dt,
  k_n = E_b A/(R_i + R_j), k_s = k_n/(k_n/k_s), k_m = E_b I/(R_i + R_j), A = 2 R̄ T,
  I = (2R̄)³ T/12; elastic energy F_n²/2k_n + F_s²/2k_s + M²/2k_m;
* gravity (``dem.effects.gravity``): −m g ŷ, potential m g y;
* local damping (``dem.effects.local_damping``): each force and torque component is added
  −α |F| sign(v); damping work −½ dt v·(F_d,old + F_d,new).

Conventions (``dem.kernel``): for a pair (i, j) the normal n points from j to i, the tangent
is t = (−n_y, n_x), the overlap rate δ̇ = −(v_i − v_j)·n and the tangential slip
v_t = (v_i − v_j)·t − (R_i ω_i + R_j ω_j); the force on i is F_n n + F_t t, its torque
−R_i F_t.  Against the terrain n points from the contact point to the disk centre.  A disk
has mass ρ π R² T and moment of inertia ½ m R².

A case is evaluated either at the initial state (the engine's force evaluation when it is
made, with dt = 0: no history increment) or after one step of the integrator: half kick
v += ½ dt F/m (ω likewise), drift x += dt v, then the forces at the new positions with the
half-step velocities.  The inputs are the scene's float64 values, taken as exact rationals;
every quantity is computed to 40 significant digits and stored rounded to float64.

Run ``python tests/dem/effects/reference/make_reference.py`` to rewrite the tables.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import sympy as sp

HERE = Path(__file__).resolve().parent
DIGITS = 40


def N(expr: sp.Expr) -> sp.Float:
    return sp.N(expr, DIGITS)


def Q(value: float) -> sp.Rational:
    """A float64 input as the exact rational it is."""
    return sp.Rational(float(value))


# ------------------------------------------------------------------------------ laws
def damping_ratio(e: sp.Rational) -> sp.Float:
    """ζ for which the clamped spring-dashpot rebounds with restitution e (ω₀ = 1).

    δ'' + 2ζ δ' + δ = 0, δ(0) = 0, δ'(0) = 1; the force δ + 2ζ δ' vanishes at t*, where the
    contact ends; the rebound speed −δ'(t*) is e.
    """
    if e == 1:
        return sp.Integer(0)
    t, z = sp.symbols("t zeta", positive=True)
    d = sp.Function("d")
    sol = sp.dsolve(d(t).diff(t, 2) + 2 * z * d(t).diff(t) + d(t), d(t),
                    ics={d(0): 0, d(t).diff(t).subs(t, 0): 1}).rhs
    ts = sp.Symbol("ts", positive=True)
    force = (sol + 2 * z * sol.diff(t)).subs(t, ts)
    rebound = -sol.diff(t).subs(t, ts)
    # start from the unclamped ζ = −ln e / sqrt(π² + ln² e) and its t* ≈ π/ω
    z0 = float(-sp.log(e) / sp.sqrt(sp.pi**2 + sp.log(e) ** 2))
    res = sp.nsolve([force, rebound - e], [z, ts], [z0, 3.0], prec=DIGITS + 10)
    # the root sought: the contact ends within the first half-period of the damped spring
    zeta, tend = res[0], res[1]
    assert 0 < zeta < 1 and 0 < tend < sp.pi / sp.sqrt(1 - zeta**2), (e, res)
    return N(zeta)


def mass(rho, radius, thickness):
    m = rho * sp.pi * radius**2 * thickness
    return m, m * radius**2 / 2


class Model:
    """The state of a scene and the documented laws of its effects, in SymPy numbers."""

    def __init__(self, scene: dict):
        self.scene = scene
        self.thickness = Q(scene["scene"]["thickness"])
        self.eff = scene["effects"]
        p = scene["particles"]["disks"]
        n = len(p["x"])

        def col(key, default=0.0):
            v = p.get(key, default)
            return [Q(a) for a in (v if isinstance(v, list) else [v] * n)]

        self.x, self.y, self.r = col("x"), col("y"), col("radius")
        self.vx, self.vy, self.w = col("vx"), col("vy"), col("omega")
        mobile = p.get("mobile", True)
        self.mobile = mobile if isinstance(mobile, list) else [mobile] * n
        self.n = n
        self.m, self.inertia = [], []
        for rho, r in zip(col("density"), self.r, strict=True):
            m, inertia = mass(rho, r, self.thickness)
            self.m.append(m)
            self.inertia.append(inertia)
        self.hist: dict = {}  # contact and bond history, keyed by pair / segment
        self.dissipated = {"dashpot_pairs": 0, "dashpot_terrain": 0, "local_damping": 0}
        self.pf = [(0, 0, 0)] * n  # previous local damping force per disk
        # what the last force evaluation did, to check that a case shows its regime
        self.seen = {"slip": False, "clamped": False, "terrain_contacts": 0}
        if "contact" in self.eff:
            self.zeta = damping_ratio(Q(self.eff["contact"]["restitution"]))
        if "terrain" in self.eff:
            self.zeta_w = damping_ratio(Q(self.eff["terrain"]["restitution"]))
        if "bonds" in self.eff:
            self.bonds = self._bonds()

    # --------------------------------------------------------------- geometry helpers
    def _bonds(self) -> list[tuple[int, int, dict]]:
        b = self.eff["bonds"]
        lam = Q(b.get("radius_multiplier", 1.0))
        gap = Q(b.get("gap", 0.1))
        out = []
        for i in range(self.n):
            for j in range(i + 1, self.n):
                d = sp.sqrt((self.x[i] - self.x[j]) ** 2 + (self.y[i] - self.y[j]) ** 2)
                if d - self.r[i] - self.r[j] > gap * min(self.r[i], self.r[j]):
                    continue
                rbar = lam * min(self.r[i], self.r[j])
                area = 2 * rbar * self.thickness
                inertia = (2 * rbar) ** 3 * self.thickness / 12
                kbar = Q(b["young_modulus"]) / (self.r[i] + self.r[j])
                out.append((i, j, {"kn": kbar * area, "ks": kbar / Q(b["stiffness_ratio"]) * area,
                                   "km": kbar * inertia}))
        return out

    def _segments(self) -> list[tuple[sp.Matrix, sp.Matrix]]:
        pts = [sp.Matrix([Q(a), Q(b)]) for a, b in self.scene["terrain"]["points"]]
        return list(zip(pts[:-1], pts[1:], strict=True))

    # --------------------------------------------------------------- forces
    def forces(self, x, y, vx, vy, w, dt):
        """Forces, torques (lists) on the disks; updates the history and the dissipation."""
        n = self.n
        fx, fy, tq = [sp.Integer(0)] * n, [sp.Integer(0)] * n, [sp.Integer(0)] * n
        self.seen = {"slip": False, "clamped": False, "terrain_contacts": 0}
        g = Q(self.eff["gravity"]["g"]) if "gravity" in self.eff else 0
        for i in range(n):
            if self.mobile[i]:
                fy[i] -= self.m[i] * g
        if "terrain" in self.eff:
            self._terrain(x, y, vx, vy, w, dt, fx, fy, tq)
        if "contact" in self.eff:
            self._pairs(x, y, vx, vy, w, dt, fx, fy, tq)
        if "bonds" in self.eff:
            self._bond_forces(x, y, vx, vy, w, dt, fx, fy, tq)
        if "local_damping" in self.eff:
            alpha = Q(self.eff["local_damping"]["alpha"])
            for i in range(n):
                fd = tuple(-alpha * abs(f) * sp.sign(v)
                           for f, v in ((fx[i], vx[i]), (fy[i], vy[i]), (tq[i], w[i])))
                old = self.pf[i]
                self.dissipated["local_damping"] -= dt / 2 * (
                    vx[i] * (old[0] + fd[0]) + vy[i] * (old[1] + fd[1]) + w[i] * (old[2] + fd[2]))
                self.pf[i] = fd
                fx[i], fy[i], tq[i] = fx[i] + fd[0], fy[i] + fd[1], tq[i] + fd[2]
        return [N(f) for f in fx], [N(f) for f in fy], [N(f) for f in tq]

    def _normal(self, delta, ddot, k, zeta, meff):
        fn = k * delta + 2 * zeta * sp.sqrt(meff * k) * ddot
        self.seen["clamped"] |= bool(N(fn) < 0)
        return N(sp.Max(fn, 0)), N(sp.Max(fn, 0) - k * delta)

    def _tangential(self, key, vt, fn, dt, kt, ct, mu):
        xi = N(self.hist.get(key, 0) + vt * dt)
        ft = -kt * xi - ct * vt
        if abs(ft) > mu * fn:
            ft = sp.sign(ft) * mu * fn
            self.seen["slip"] = True
            xi = N(-(ft + ct * vt) / kt)
        self.hist[key] = xi
        return N(ft)

    def _pairs(self, x, y, vx, vy, w, dt, fx, fy, tq):
        c = self.eff["contact"]
        kn = Q(c["stiffness"])
        fr = self.eff.get("friction")
        for i in range(self.n):
            for j in range(i + 1, self.n):
                dx, dy = x[i] - x[j], y[i] - y[j]
                dist = sp.sqrt(dx**2 + dy**2)
                rs = self.r[i] + self.r[j]
                if N(dist) >= rs:
                    continue
                delta = rs - dist
                nx, ny = dx / dist, dy / dist
                tx, ty = -ny, nx
                dvx, dvy = vx[i] - vx[j], vy[i] - vy[j]
                ddot = -(dvx * nx + dvy * ny)
                meff = self.m[i] * self.m[j] / (self.m[i] + self.m[j])
                fn, fd = self._normal(delta, ddot, kn, self.zeta, meff)
                key = ("fd", i, j)
                self.dissipated["dashpot_pairs"] += dt / 2 * ddot * (self.hist.get(key, 0) + fd)
                self.hist[key] = fd
                ft = 0
                if fr is not None:
                    kt = Q(fr.get("stiffness_ratio", 2 / 7)) * kn
                    ct = 2 * Q(fr.get("damping_ratio", 0.0)) * sp.sqrt(meff * kt)
                    vt = dvx * tx + dvy * ty - (self.r[i] * w[i] + self.r[j] * w[j])
                    ft = self._tangential(("xi", i, j), vt, fn, dt, kt, ct, Q(fr["mu"]))
                fxp, fyp = fn * nx + ft * tx, fn * ny + ft * ty
                fx[i] += fxp
                fy[i] += fyp
                fx[j] -= fxp
                fy[j] -= fyp
                tq[i] -= self.r[i] * ft
                tq[j] -= self.r[j] * ft

    def _contacts_with_terrain(self, px, py, r):
        """(segment index, contact point) of each terrain contact of a disk; a vertex that is
        the nearest point of two segments is one contact (kept by the segment ending there)."""
        out = []
        c = sp.Matrix([px, py])
        for s, (a, b) in enumerate(self._segments()):
            u = b - a
            lam = (c - a).dot(u) / u.dot(u)
            lam = sp.Min(sp.Max(lam, 0), 1)
            p = a + lam * u
            if N((c - p).norm()) < r and not any(p == q for _, q in out):
                out.append((s, p))
        return out

    def _terrain(self, x, y, vx, vy, w, dt, fx, fy, tq):
        t = self.eff["terrain"]
        kw = Q(t["stiffness"])
        mu = Q(t.get("friction", 0.0))
        ktw = Q(t.get("stiffness_ratio", 2 / 7)) * kw
        for i in range(self.n):
            for s, p in self._contacts_with_terrain(x[i], y[i], self.r[i]):
                self.seen["terrain_contacts"] += 1
                d = sp.Matrix([x[i], y[i]]) - p
                dist = d.norm()
                delta = self.r[i] - dist
                nx, ny = d[0] / dist, d[1] / dist
                tx, ty = -ny, nx
                ddot = -(vx[i] * nx + vy[i] * ny)
                fn, fd = self._normal(delta, ddot, kw, self.zeta_w, self.m[i])
                key = ("fdw", i, s)
                self.dissipated["dashpot_terrain"] += dt / 2 * ddot * (self.hist.get(key, 0) + fd)
                self.hist[key] = fd
                ft = 0
                if mu > 0:
                    vt = vx[i] * tx + vy[i] * ty - self.r[i] * w[i]
                    ft = self._tangential(("xiw", i, s), vt, fn, dt, ktw, 0, mu)
                fx[i] += fn * nx + ft * tx
                fy[i] += fn * ny + ft * ty
                tq[i] -= self.r[i] * ft

    def _bond_forces(self, x, y, vx, vy, w, dt, fx, fy, tq):
        for i, j, k in self.bonds:
            dx, dy = x[i] - x[j], y[i] - y[j]
            dist = sp.sqrt(dx**2 + dy**2)
            nx, ny = dx / dist, dy / dist
            tx, ty = -ny, nx
            dvx, dvy = vx[i] - vx[j], vy[i] - vy[j]
            ddot = -(dvx * nx + dvy * ny)
            vt = dvx * tx + dvy * ty - (self.r[i] * w[i] + self.r[j] * w[j])
            fn0, fs0, m0 = self.hist.get(("bond", i, j), (0, 0, 0))
            fn = N(fn0 + k["kn"] * ddot * dt)
            fs = N(fs0 - k["ks"] * vt * dt)
            mb = N(m0 - k["km"] * (w[i] - w[j]) * dt)
            self.hist[("bond", i, j)] = (fn, fs, mb)
            fx[i] += fn * nx + fs * tx
            fy[i] += fn * ny + fs * ty
            fx[j] -= fn * nx + fs * tx
            fy[j] -= fn * ny + fs * ty
            tq[i] += -self.r[i] * fs + mb
            tq[j] += -self.r[j] * fs - mb

    # --------------------------------------------------------------- energies
    def elastic(self, x, y) -> sp.Float:
        e = 0
        if "contact" in self.eff:
            kn = Q(self.eff["contact"]["stiffness"])
            for i in range(self.n):
                for j in range(i + 1, self.n):
                    dist = sp.sqrt((x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2)
                    if N(dist) < self.r[i] + self.r[j]:
                        e += kn * (self.r[i] + self.r[j] - dist) ** 2 / 2
                        if "friction" in self.eff:
                            kt = Q(self.eff["friction"].get("stiffness_ratio", 2 / 7)) * kn
                            e += kt * self.hist.get(("xi", i, j), 0) ** 2 / 2
        if "terrain" in self.eff:
            t = self.eff["terrain"]
            kw = Q(t["stiffness"])
            ktw = Q(t.get("stiffness_ratio", 2 / 7)) * kw
            for i in range(self.n):
                for s, p in self._contacts_with_terrain(x[i], y[i], self.r[i]):
                    dist = (sp.Matrix([x[i], y[i]]) - p).norm()
                    e += kw * (self.r[i] - dist) ** 2 / 2
                    e += ktw * self.hist.get(("xiw", i, s), 0) ** 2 / 2
        if "bonds" in self.eff:
            for i, j, k in self.bonds:
                fn, fs, mb = self.hist.get(("bond", i, j), (0, 0, 0))
                e += fn**2 / (2 * k["kn"]) + fs**2 / (2 * k["ks"]) + mb**2 / (2 * k["km"])
        return N(e)

    def potential(self, y) -> sp.Float:
        g = Q(self.eff["gravity"]["g"]) if "gravity" in self.eff else 0
        return N(sum(self.m[i] * g * y[i] for i in range(self.n) if self.mobile[i]))

    # --------------------------------------------------------------- the evaluation
    def evaluate(self, steps: int) -> dict:
        """The engine's initial force evaluation (dt = 0), then ``steps`` (0 or 1) steps."""
        x, y, vx, vy, w = self.x, self.y, self.vx, self.vy, self.w
        fx, fy, tq = self.forces(x, y, vx, vy, w, 0)
        if steps:
            dt = Q(self.scene["run"]["dt"])
            inv_m = [1 / m if mob else 0 for m, mob in zip(self.m, self.mobile, strict=True)]
            inv_i = [1 / i if mob else 0 for i, mob in zip(self.inertia, self.mobile, strict=True)]
            vx = [N(v + dt / 2 * f * a) for v, f, a in zip(vx, fx, inv_m, strict=True)]
            vy = [N(v + dt / 2 * f * a) for v, f, a in zip(vy, fy, inv_m, strict=True)]
            w = [N(v + dt / 2 * f * a) for v, f, a in zip(w, tq, inv_i, strict=True)]
            x = [N(p + dt * v) for p, v in zip(x, vx, strict=True)]
            y = [N(p + dt * v) for p, v in zip(y, vy, strict=True)]
            fx, fy, tq = self.forces(x, y, vx, vy, w, dt)
        out = {"fx": fx, "fy": fy, "tq": tq, "elastic": self.elastic(x, y),
               "potential": self.potential(y)}
        for k, v in self.dissipated.items():
            out[f"dissipated_{k}"] = N(v)
        return {k: [float(a) for a in v] if isinstance(v, list) else float(v)
                for k, v in out.items()}


# ------------------------------------------------------------------------------ cases
R, RHO, T = 0.01, 2650.0, 0.1


def scene(name, particles, effects, dt=1e-6, terrain=None):
    out = {"scene": {"name": name, "thickness": T},
           "particles": {"disks": {"generator": "list", "radius": R, "density": RHO,
                                   **particles}},
           "effects": effects,
           "run": {"duration": 10 * dt, "dt": dt, "output_interval": 10 * dt,
                   "overlap_tolerance": 0.5}}
    if terrain is not None:
        out["terrain"] = {"generator": "polyline", "points": terrain}
    return out


CONTACT = {"contact": {"stiffness": 1e5, "restitution": 0.5}}
TERRAIN = {"terrain": {"stiffness": 2e5, "restitution": 0.3}}
TERRAIN_F = {"terrain": {"stiffness": 2e5, "restitution": 0.3, "friction": 0.4}}

CASES: dict[str, list[dict]] = {
    "contact": [
        {"name": "head_on_approach", "steps": 0, "regime": {"clamped": False},
         "about": "overlap 5e-4 m along x, approaching at 0.3 m/s: spring + dashpot",
         "scene": scene("head_on", {"x": [0.0, 0.0195], "y": [0.0, 0.0], "vx": [0.1, -0.2]},
                        CONTACT)},
        {"name": "oblique_separating", "steps": 0, "regime": {"clamped": True},
         "about": "oblique overlap, separating fast enough that the clamp F_n >= 0 binds",
         "scene": scene("oblique_clamped", {"x": [0.0, 0.0190], "y": [0.0, 0.0040],
                                             "vx": [-1.5, 1.5], "vy": [0.0, 0.2]}, CONTACT)},
        {"name": "oblique_one_step", "steps": 1, "regime": {"clamped": False},
         "about": "oblique overlap, unequal radii, one step: spring, dashpot and its work",
         "scene": scene("oblique_step", {"x": [0.0, 0.0180], "y": [0.0, -0.0050],
                                          "radius": [0.01, 0.009], "vx": [0.2, -0.1],
                                          "vy": [0.05, 0.1]}, CONTACT)},
    ],
    "friction": [
        {"name": "stick", "steps": 1, "regime": {"slip": False},
         "about": "approaching and sliding slowly: tangential spring k_t xi below the limit",
         "scene": scene("stick", {"x": [0.0, 0.0195], "y": [0.0, 0.001], "vx": [0.01, -0.01],
                                  "vy": [0.01, -0.01], "omega": [1.0, 0.5]},
                        {**CONTACT, "friction": {"mu": 0.5}})},
        {"name": "slip", "steps": 1, "regime": {"slip": True},
         "about": "sliding fast: the force is capped at mu F_n and the spring reset",
         "scene": scene("slip", {"x": [0.0, 0.0195], "y": [0.0, 0.001], "vx": [0.5, -0.5],
                                 "vy": [3.0, -3.0], "omega": [-20.0, 10.0]},
                        {**CONTACT, "friction": {"mu": 0.01}}, dt=1e-5)},
        {"name": "tangential_dashpot", "steps": 1, "regime": {"slip": False},
         "about": "tangential dashpot c_t = 2 zeta_t sqrt(m* k_t) with the spring",
         "scene": scene("dashpot_t", {"x": [0.0, 0.0195], "y": [0.0, -0.002],
                                      "vx": [0.02, 0.0], "vy": [0.02, -0.01],
                                      "omega": [0.0, 2.0]},
                        {**CONTACT, "friction": {"mu": 0.5, "damping_ratio": 0.3,
                                                 "stiffness_ratio": 0.5}})},
    ],
    "terrain": [
        {"name": "flat_segment", "steps": 0, "regime": {"terrain_contacts": 1},
         "about": "disk pressing into a flat segment, approaching: spring + dashpot",
         "scene": scene("flat", {"x": [0.1], "y": [0.0095], "vx": [0.3], "vy": [-0.5]},
                        TERRAIN, terrain=[[-1.0, 0.0], [1.0, 0.0]])},
        {"name": "convex_vertex", "steps": 0, "regime": {"terrain_contacts": 1},
         "about": "disk on a convex break, beyond both segments: one contact with the vertex, "
                  "elastic energy k delta^2 / 2 once",
         "scene": scene("convex", {"x": [0.003], "y": [0.009], "vx": [0.1], "vy": [-0.2]},
                        TERRAIN, terrain=[[-1.0, 0.0], [0.0, 0.0], [1.0, -1.0]])},
        {"name": "concave_vertex", "steps": 0, "regime": {"terrain_contacts": 2},
         "about": "disk in a V-shaped valley: one contact with each segment",
         "scene": scene("concave", {"x": [0.001], "y": [0.013], "vy": [-0.2]}, TERRAIN,
                        terrain=[[-1.0, 1.0], [0.0, 0.0], [1.0, 1.0]])},
        {"name": "flat_friction_one_step", "steps": 1,
         "regime": {"terrain_contacts": 1, "slip": False},
         "about": "sliding and spinning disk on a flat frictional segment, one step",
         "scene": scene("flat_fric", {"x": [0.1], "y": [0.0095], "vx": [0.3], "vy": [-0.1],
                                      "omega": [-5.0]},
                        TERRAIN_F, terrain=[[-1.0, 0.0], [1.0, 0.0]])},
        {"name": "flat_friction_slip", "steps": 1,
         "regime": {"terrain_contacts": 1, "slip": True},
         "about": "fast sliding on a flat segment: terrain friction capped at mu F_n",
         "scene": scene("flat_slip", {"x": [0.05], "y": [0.0095], "vx": [4.0], "vy": [-0.3]},
                        {"terrain": {**TERRAIN_F["terrain"], "friction": 0.01}},
                        terrain=[[-0.2, 0.0], [0.2, 0.0]], dt=1e-5)},
    ],
    "bonds": [
        {"name": name, "steps": 1, "about": about,
         "scene": scene(name, {"x": [0.0, 0.02], "y": [0.0, 0.0], **motion},
                        {"bonds": {"young_modulus": 1e8, "stiffness_ratio": 2.5,
                                   "tensile_strength": 1e12, "cohesion": 1e12,
                                   "radius_multiplier": 0.8}})}
        for name, about, motion in (
            ("normal", "bonded pair approaching along the bond", {"vx": [0.2, -0.1]}),
            ("shear", "bonded pair sliding across the bond", {"vy": [0.1, -0.3]}),
            ("bending", "counter-rotating pair: bending moment, no shear",
             {"omega": [2.0, -2.0]}),
            ("combined", "oblique bond, translation and rotation",
             {"x": [0.0, 0.016], "y": [0.0, 0.012], "vx": [0.1, 0.0], "vy": [0.0, -0.2],
              "omega": [1.0, 3.0]}),
        )
    ],
    "gravity": [
        {"name": "two_disks", "steps": 0,
         "about": "weight -m g and potential m g y; a fixed disk feels none",
         "scene": scene("gravity", {"x": [0.0, 0.5], "y": [0.3, -0.2], "mobile": [True, False],
                                    "radius": [0.01, 0.02]}, {"gravity": {"g": 9.81}})},
    ],
    "local_damping": [
        {"name": "falling_disk", "steps": 0,
         "about": "gravity reduced by alpha m g against the motion",
         "scene": scene("ld_fall", {"x": [0.0], "y": [0.3], "vy": [-1.0], "vx": [0.5]},
                        {"gravity": {"g": 9.81}, "local_damping": {"alpha": 0.06}})},
        {"name": "rising_disk", "steps": 0,
         "about": "gravity increased by alpha m g when the disk moves up",
         "scene": scene("ld_rise", {"x": [0.0], "y": [0.3], "vy": [1.0]},
                        {"gravity": {"g": 9.81}, "local_damping": {"alpha": 0.06}})},
        {"name": "spinning_on_terrain", "steps": 1,
         "about": "force and torque of a frictional terrain contact, damped, one step",
         "scene": scene("ld_spin", {"x": [0.1], "y": [0.0095], "vx": [0.2], "vy": [-0.1],
                                    "omega": [-5.0]},
                        {**TERRAIN_F, "gravity": {"g": 9.81},
                         "local_damping": {"alpha": 0.1}},
                        terrain=[[-1.0, 0.0], [1.0, 0.0]])},
    ],
}


def main() -> None:
    for effect, cases in CASES.items():
        rows = []
        for case in cases:
            model = Model(copy.deepcopy(case["scene"]))
            ref = model.evaluate(case["steps"])
            for key, want in case.get("regime", {}).items():
                if model.seen[key] != want:
                    raise SystemExit(f"{effect}/{case['name']}: {key} = {model.seen[key]}, "
                                     f"the case is meant to have {want}")
            rows.append({**case, "expected": ref})
        doc = {"effect": effect,
               "about": f"forces (N), torques (N m) and energies (J) of the {effect} law, "
                        "from tests/dem/effects/reference/make_reference.py (SymPy, 40 digits)",
               "cases": rows}
        path = HERE / f"{effect}.json"
        path.write_text(json.dumps(doc, indent=1) + "\n")
        print(f"{path.name}: {len(rows)} cases")


if __name__ == "__main__":
    main()
