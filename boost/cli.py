"""Command-line interface: ``python -m boost <subcommand> ...`` (also ``rockboost-boost``).

Subcommands: ``ratio``, ``two-clast``, ``moment``, ``runout``, ``materials p-wave`` and
``materials ucs``.  Each prints its quantities one per line with their units; ``ratio`` also
says, in its output, which formula and which frame each of its two boosts belongs to and when
to use it.  Flags are named for what they mean in every subcommand: ``--ejection-speed`` and
``--impact-speed`` (along the slope) in ``ratio``, ``--horizontal-speed`` in ``two-clast`` and
``runout``.  ``--version`` prints ``rockboost <version>``.

Errors print one line, ``error: <message>``, on stderr, naming the offending *flag*; the exit
status is 2 for a malformed command line (unknown or missing flag, a value that is not a number)
and 1 for values that are well-formed but outside their valid range.  No traceback.

Numbers are printed with 6 significant digits; an exact zero prints as ``0`` (also ``-0.0``).

Examples
--------
>>> main(["runout", "--horizontal-speed", "20", "--friction", "0.5", "--gravity", "10"])
runout R: 40 m
0
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

__all__ = ["main", "build_parser", "version"]

#: Python parameter names of the library that are not the ``dest`` of a flag of the same name.
_EXTRA_FLAGS = {"relative_speed_gain": "--gain"}


def version() -> str:
    """``"rockboost <version>"`` of the installed distribution (``0.1.0+unknown`` if absent).

    Examples
    --------
    >>> version().split()[0]
    'rockboost'
    """
    from importlib import metadata

    try:
        ver = metadata.version("rockboost")
    except metadata.PackageNotFoundError:
        ver = "0.1.0+unknown"
    return f"rockboost {ver}"


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line on stderr (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"error: {message} (see '{self.prog} --help')\n")


def _number(value: float) -> str:
    if value == 0.0:
        return "0"            # exact zero (also -0.0)
    return f"{value:.6g}"


def _line(label: str, value: Any, unit: str = "") -> str:
    if isinstance(value, bool):
        text = "yes" if value else "no"
    else:
        text = _number(float(value))
    return f"{label}: {text}{' ' + unit if unit else ''}"


def _to_flags(message: str, flags: dict[str, str]) -> str:
    """Replace Python parameter names by flag names where a message names a parameter: at its
    start and after a comparison (``m_max must be > m_min``, ``m_max / m_min must be ...``)."""
    names = "|".join(re.escape(n) for n in sorted(flags, key=len, reverse=True))
    if not names:
        return message
    pattern = re.compile(rf"(^|(?<=[<>=] )|(?<=/ ))({names})\b")
    return pattern.sub(lambda m: flags[m.group(2)], " ".join(message.split()))


def _check_mass(mass: float | None) -> None:
    if mass is not None and not (math.isfinite(mass) and mass > 0.0):
        raise ValueError(f"mass must be finite and > 0 (kg); got {mass!r}")


# --------------------------------------------------------------------------------------------
# ratio
# --------------------------------------------------------------------------------------------
_SECTOR_NOTE = (
    "  SI Eq. 7 (De Blasio & Crosta 2015): fragments ejected isotropically at v with directions\n"
    "  taken in the ground frame, as if the kink were at rest; every fragment aimed into the\n"
    "  slope sector bounces.  The published estimate; exact only for v >> U_x (r -> 0), an\n"
    "  upper bound on B otherwise.")
_LAB_NOTE = (
    "  Ours (not in the paper): ejection isotropic in the frame of the mass, which moves at U_x,\n"
    "  so a fragment bounces only if its ground velocity points into the slope.  B < F, B = 0\n"
    "  for v <= U_x, B -> F as r -> 0.  Use it when v is comparable to U_x (r not small).")


def _cmd_ratio(a: argparse.Namespace) -> list[str]:
    import numpy as np

    import boost
    from boost.sectors import _slope_trig

    _check_mass(a.mass)
    slope, v, u = a.slope_deg, a.ejection_speed, a.impact_speed
    F = float(boost.boost_ratio(slope, v, u, a.mass_fraction, a.restitution))
    B = float(boost.lab_frame_boost_ratio(slope, v, u, a.restitution, method="exact",
                                          mass_fraction=a.mass_fraction))
    ux = u * float(_slope_trig(np.asarray(slope))[1])    # as the library computes it
    # momentum gains per unit total mass M (m/s): sector = M_f <v_x> / M (SI Eq. 6)
    gain_f = float(boost.momentum_gain(slope, v, a.mass_fraction, a.restitution))
    gain_b = gain_f if ux == 0.0 else B * ux   # at U_x = 0 the two models coincide
    out = [
        _line("horizontal impact speed U_x = U cos(slope)", ux, "m/s"),
        _line("speed ratio r = U_x / v", ux / v if v > 0 else math.inf, "(dimensionless)"),
        _line("sector boost ratio F = Delta P_x / P_x (SI Eq. 7, ground frame)", F,
              "(dimensionless)"),
        _SECTOR_NOTE,
        _line("lab-frame boost ratio B = Delta P_x / P_x (ours, frame moving with the mass)", B,
              "(dimensionless)"),
        _LAB_NOTE,
    ]
    if ux == 0.0:
        out.append("  (U_x = 0: no incoming horizontal momentum; the ratios are inf wherever "
                   "fragments gain some)")
    if a.mass is None:
        out += [
            _line("momentum gain per unit total mass Delta P_x / M (sector, SI Eq. 6)", gain_f,
                  "m/s"),
            _line("momentum gain per unit total mass Delta P_x / M (lab frame, ours)", gain_b,
                  "m/s"),
            "  (give --mass M in kg for Delta P_x itself)",
        ]
    else:
        out += [
            _line(f"momentum gain Delta P_x (sector, SI Eq. 6; M = {a.mass:g} kg)",
                  gain_f * a.mass, "kg m/s"),
            _line(f"momentum gain Delta P_x (lab frame, ours; M = {a.mass:g} kg)",
                  gain_b * a.mass, "kg m/s"),
        ]
    return out


# --------------------------------------------------------------------------------------------
# other subcommands
# --------------------------------------------------------------------------------------------
def _cmd_two_clast(a: argparse.Namespace) -> list[str]:
    from boost.two_clast import two_clast

    r = two_clast(a.slope_deg, a.horizontal_speed, a.mass, a.clast_mass,
                  a.fragmentation_energy, a.friction, a.gravity)
    return [
        _line("critical slope angle", r.critical_slope_deg, "deg"),
        _line("fragmented", r.fragmented),
        _line("K", r.K, "(dimensionless)"),
        _line("clast 1 speed", r.clast_speeds[0], "m/s"),
        _line("clast 2 speed", r.clast_speeds[1], "m/s"),
        _line("stretching R2 - R1", r.stretching, "m"),
        _line("momentum boost (M2/M) K", r.boost, "(dimensionless)"),
    ]


def _cmd_moment(a: argparse.Namespace) -> list[str]:
    from boost.powerlaw import powerlaw_moment

    s = 1.0 - a.alpha - a.n * a.gamma
    I_n = powerlaw_moment(a.n, a.K, a.alpha, a.A, a.gamma, a.m_min, a.m_max)
    return [
        _line("s = 1 - alpha - n gamma", s, "(dimensionless)"),
        _line(f"I_{a.n:g}", I_n, f"kg (m/s)^{a.n:g}"),
    ]


def _cmd_runout(a: argparse.Namespace) -> list[str]:
    from boost.runout import runout_increase, sliding_runout

    R = sliding_runout(a.horizontal_speed, a.friction, a.gravity)
    out = [_line("runout R", R, "m")]
    if a.gain is not None:
        ratio = runout_increase(a.gain)
        out.append(_line("relative runout increase Delta R / R", ratio, "(dimensionless)"))
        out.append(_line("runout increase Delta R", ratio * R, "m"))
    return out


def _cmd_p_wave(a: argparse.Namespace) -> list[str]:
    from boost.materials import p_wave_speed

    v = p_wave_speed(a.young_modulus, a.poisson, a.porosity, a.grain_density)
    return [_line("P-wave speed v_p", v, "m/s")]


def _cmd_ucs(a: argparse.Namespace) -> list[str]:
    from boost.materials import rock_mass_ucs

    return [_line("rock-mass UCS", rock_mass_ucs(a.intact_ucs, a.hoek_brown_s), "Pa")]


class _RemovedFlag(argparse.Action):
    """``--speed`` (ejection speed in ``ratio``, horizontal speed elsewhere): refused with the
    flag to use instead."""

    def __init__(self, option_strings: list[str], dest: str, use: str = "", **kw: Any) -> None:
        self.use = use
        super().__init__(option_strings, dest, help=argparse.SUPPRESS, **kw)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        parser.error(f"{option_string} was removed (it meant different speeds in different "
                     f"subcommands); use {self.use}")


def _finish(p: argparse.ArgumentParser, run: Callable[[argparse.Namespace], list[str]]) -> None:
    """Attach the command and the parameter-name -> flag map used for error messages."""
    flags = {a.dest: a.option_strings[0] for a in p._actions
             if a.option_strings and a.dest != "help"}
    p.set_defaults(run=run, flags=flags | _EXTRA_FLAGS)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``python -m boost``.

    Returns
    -------
    argparse.ArgumentParser
        Parser with the subcommands described in the module docstring.

    Examples
    --------
    >>> build_parser().parse_args(["materials", "ucs", "--intact-ucs", "1e8",
    ...                            "--hoek-brown-s", "0.01"]).hoek_brown_s
    0.01
    """
    p = _Parser(
        prog="python -m boost",
        description="Fragmentation boost at a slope break (rockboost analytics; SI units).",
    )
    p.add_argument("--version", action="version", version=version())
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser(
        "ratio", help="boost ratios of isotropically ejected fragments (SI Eq. 7 and ours)",
        description="Two boost ratios Delta P_x / P_x, P_x = M U_x: the sector formula (SI "
                    "Eq. 7, ejection directions in the ground frame) and the lab-frame model "
                    "(ours, ejection isotropic in the frame of the moving mass).")
    r.add_argument("--slope-deg", type=float, required=True, help="slope angle beta, [0, 90] (deg)")
    r.add_argument("--ejection-speed", type=float, required=True,
                   help="fragment ejection speed v at the kink (m/s)")
    r.add_argument("--impact-speed", type=float, required=True,
                   help="speed U of the mass along the slope at impact (m/s); U_x = U cos beta")
    r.add_argument("--mass-fraction", type=float, default=1.0,
                   help="fragment mass fraction M_f / M, [0, 1] (default 1)")
    r.add_argument("--restitution", type=float, default=0.0,
                   help="normal restitution of the fragment-slope bounce, [0, 1] (default 0)")
    r.add_argument("--mass", type=float, default=None,
                   help="total mass M (kg); if given, Delta P_x is printed in kg m/s, otherwise "
                        "per unit total mass")
    r.add_argument("--speed", action=_RemovedFlag, use="--ejection-speed")
    _finish(r, _cmd_ratio)

    t = sub.add_parser("two-clast", help="two-clast model (SI Text S3)")
    t.add_argument("--slope-deg", type=float, required=True, help="slope angle, [0, 90) (deg)")
    t.add_argument("--horizontal-speed", type=float, required=True,
                   help="horizontal speed U of the block at impact (m/s)")
    t.add_argument("--mass", type=float, required=True, help="block mass M (kg)")
    t.add_argument("--clast-mass", type=float, required=True, help="small clast mass M2 (kg)")
    t.add_argument("--fragmentation-energy", type=float, default=0.0,
                   help="fragmentation energy f (J, default 0)")
    t.add_argument("--friction", type=float, required=True, help="floor friction mu")
    t.add_argument("--gravity", type=float, default=9.81, help="g (m/s^2, default 9.81)")
    t.add_argument("--speed", action=_RemovedFlag, use="--horizontal-speed")
    _finish(t, _cmd_two_clast)

    mo = sub.add_parser("moment", help="power-law moment I_n (SI 11-13)")
    mo.add_argument("--n", type=float, required=True, help="order n")
    mo.add_argument("--K", type=float, required=True, help="mass-density prefactor K")
    mo.add_argument("--alpha", type=float, required=True, help="mass-density exponent alpha")
    mo.add_argument("--A", type=float, default=1.0, help="speed prefactor A (default 1)")
    mo.add_argument("--gamma", type=float, default=0.0, help="speed exponent gamma (default 0)")
    mo.add_argument("--m-min", type=float, required=True, help="smallest fragment mass c (kg)")
    mo.add_argument("--m-max", type=float, required=True, help="largest fragment mass C (kg)")
    _finish(mo, _cmd_moment)

    ru = sub.add_parser("runout", help="sliding runout and its increase (SI 14-16)")
    ru.add_argument("--horizontal-speed", type=float, required=True,
                    help="horizontal speed U_x on the floor (m/s)")
    ru.add_argument("--friction", type=float, required=True, help="friction coefficient mu")
    ru.add_argument("--gravity", type=float, default=9.81, help="g (m/s^2, default 9.81)")
    ru.add_argument("--gain", type=float, default=None,
                    help="relative speed gain F = Delta U_x / U_x (optional)")
    ru.add_argument("--speed", action=_RemovedFlag, use="--horizontal-speed")
    _finish(ru, _cmd_runout)

    ma = sub.add_parser("materials", help="material closed forms")
    msub = ma.add_subparsers(dest="material", required=True)
    pw = msub.add_parser("p-wave", help="P-wave speed of a bonded packing (Zhao et al. 2018)")
    pw.add_argument("--young-modulus", type=float, required=True, help="E_b (Pa)")
    pw.add_argument("--poisson", type=float, required=True, help="Poisson's ratio nu")
    pw.add_argument("--porosity", type=float, required=True, help="porosity n")
    pw.add_argument("--grain-density", type=float, required=True, help="rho_s (kg/m^3)")
    _finish(pw, _cmd_p_wave)
    uc = msub.add_parser("ucs", help="Hoek-Brown rock-mass UCS = sqrt(S) UCS_r")
    uc.add_argument("--intact-ucs", type=float, required=True, help="UCS_r (Pa)")
    uc.add_argument("--hoek-brown-s", type=float, required=True, help="Hoek-Brown S")
    _finish(uc, _cmd_ucs)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success (and ``--help``/``--version``), 2 on a malformed command
        line, 1 on a value outside its valid range (one-line message on stderr naming the flag).

    Examples
    --------
    >>> main(["materials", "p-wave", "--young-modulus", "1.67e9", "--poisson", "0.25",
    ...       "--porosity", "0.41", "--grain-density", "2650"])
    P-wave speed v_p: 1132.14 m/s
    0
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage error (2), --help or --version (0)
        return int(exc.code or 0)
    try:
        lines = args.run(args)
    except ValueError as exc:
        print(f"error: {_to_flags(str(exc), args.flags)}", file=sys.stderr)
        return 1
    for line in lines:
        print(line)
    return 0
