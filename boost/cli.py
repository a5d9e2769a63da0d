"""Command-line interface: ``python -m boost <subcommand> ...`` (also ``rockboost-boost``).

Subcommands: ``ratio``, ``two-clast``, ``moment``, ``runout``, ``materials p-wave`` and
``materials ucs``.  Each prints its quantities one per line with their units.  Invalid input
prints ``error: <message>`` on stderr and exits with status 2 (as argparse does for malformed
command lines), without a traceback.

Examples
--------
>>> main(["runout", "--speed", "20", "--friction", "0.5", "--gravity", "10"])
runout R: 40 m
0
"""

from __future__ import annotations

import argparse
import inspect
import sys
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["main", "build_parser"]


def _line(label: str, value: Any, unit: str = "") -> str:
    if isinstance(value, bool):
        text = "yes" if value else "no"
    else:
        text = f"{float(value):.6g}"
    return f"{label}: {text}{' ' + unit if unit else ''}"


def _call_by_name(func: Callable[..., Any], available: dict[str, Any]) -> Any:
    """Call ``func`` with those of ``available`` that its signature names.

    ``boost.momentum_gain`` is written by a colleague; only the names of its arguments are
    assumed to come from the vocabulary of ``boost_ratio`` (plus ``mass``/``fragment_mass``).
    """
    params = inspect.signature(func).parameters
    kwargs = {}
    for name, p in params.items():
        if name in available:
            kwargs[name] = available[name]
        elif p.default is inspect.Parameter.empty and p.kind not in (
            inspect.Parameter.VAR_POSITIONAL,
            inspect.Parameter.VAR_KEYWORD,
        ):
            raise TypeError(f"momentum_gain needs {name!r}, which the CLI does not provide")
    return func(**kwargs)


def _cmd_ratio(a: argparse.Namespace) -> list[str]:
    import boost

    F = boost.boost_ratio(a.slope_deg, a.speed, a.impact_speed, a.mass_fraction, a.restitution)
    out = [_line("boost ratio F (isotropic ejection, SI 7)", F, "(dimensionless)")]
    available = {
        "slope_deg": a.slope_deg,
        "ejection_speed": a.speed,
        "impact_speed": a.impact_speed,
        "mass_fraction": a.mass_fraction,
        "restitution": a.restitution,
        "mass": a.mass,
        "total_mass": a.mass,
        "fragment_mass": a.mass_fraction * a.mass,
    }
    try:
        dP = _call_by_name(boost.momentum_gain, available)
        out.append(_line(f"momentum gain Delta P_x (M = {a.mass:g} kg)", dP, "kg m/s"))
    except TypeError as exc:
        out.append(f"momentum gain Delta P_x: not available ({exc})")
    lab = boost.lab_frame_boost_ratio(
        a.slope_deg, a.speed, a.impact_speed, a.restitution, method="exact"
    )
    out.append(_line("lab-frame boost ratio (ours, exact)", lab, "(dimensionless)"))
    return out


def _cmd_two_clast(a: argparse.Namespace) -> list[str]:
    from boost.two_clast import two_clast

    r = two_clast(
        a.slope_deg, a.speed, a.mass, a.clast_mass, a.fragmentation_energy, a.friction, a.gravity
    )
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

    R = sliding_runout(a.speed, a.friction, a.gravity)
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
    p = argparse.ArgumentParser(
        prog="python -m boost",
        description="Fragmentation boost at a slope break (rockboost analytics; SI units).",
    )
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("ratio", help="boost ratio of isotropically ejected fragments")
    r.add_argument("--slope-deg", type=float, required=True, help="slope angle beta (deg)")
    r.add_argument("--speed", type=float, required=True, help="fragment ejection speed v (m/s)")
    r.add_argument("--impact-speed", type=float, required=True,
                   help="impact speed U along the slope (m/s); U_x = U cos beta")
    r.add_argument("--mass-fraction", type=float, default=1.0, help="M_f / M (default 1)")
    r.add_argument("--restitution", type=float, default=0.0,
                   help="normal restitution on the slope (default 0)")
    r.add_argument("--mass", type=float, default=1.0,
                   help="total mass M for the momentum gain (kg, default 1)")
    r.set_defaults(run=_cmd_ratio)

    t = sub.add_parser("two-clast", help="two-clast model (SI Text S3)")
    t.add_argument("--slope-deg", type=float, required=True, help="slope angle, [0, 90) (deg)")
    t.add_argument("--speed", type=float, required=True, help="horizontal speed U (m/s)")
    t.add_argument("--mass", type=float, required=True, help="block mass M (kg)")
    t.add_argument("--clast-mass", type=float, required=True, help="small clast mass M2 (kg)")
    t.add_argument("--fragmentation-energy", type=float, default=0.0,
                   help="fragmentation energy f (J, default 0)")
    t.add_argument("--friction", type=float, required=True, help="floor friction mu")
    t.add_argument("--gravity", type=float, default=9.81, help="g (m/s^2, default 9.81)")
    t.set_defaults(run=_cmd_two_clast)

    mo = sub.add_parser("moment", help="power-law moment I_n (SI 11-13)")
    mo.add_argument("--n", type=float, required=True, help="order n")
    mo.add_argument("--K", type=float, required=True, help="mass-density prefactor K")
    mo.add_argument("--alpha", type=float, required=True, help="mass-density exponent alpha")
    mo.add_argument("--A", type=float, default=1.0, help="speed prefactor A (default 1)")
    mo.add_argument("--gamma", type=float, default=0.0, help="speed exponent gamma (default 0)")
    mo.add_argument("--m-min", type=float, required=True, help="smallest fragment mass c (kg)")
    mo.add_argument("--m-max", type=float, required=True, help="largest fragment mass C (kg)")
    mo.set_defaults(run=_cmd_moment)

    ru = sub.add_parser("runout", help="sliding runout and its increase (SI 14-16)")
    ru.add_argument("--speed", type=float, required=True, help="horizontal speed U_x (m/s)")
    ru.add_argument("--friction", type=float, required=True, help="friction coefficient mu")
    ru.add_argument("--gravity", type=float, default=9.81, help="g (m/s^2, default 9.81)")
    ru.add_argument("--gain", type=float, default=None,
                    help="relative speed gain F = Delta U_x / U_x (optional)")
    ru.set_defaults(run=_cmd_runout)

    ma = sub.add_parser("materials", help="material closed forms")
    msub = ma.add_subparsers(dest="material", required=True)
    pw = msub.add_parser("p-wave", help="P-wave speed of a bonded packing (Zhao et al. 2018)")
    pw.add_argument("--young-modulus", type=float, required=True, help="E_b (Pa)")
    pw.add_argument("--poisson", type=float, required=True, help="Poisson's ratio nu")
    pw.add_argument("--porosity", type=float, required=True, help="porosity n")
    pw.add_argument("--grain-density", type=float, required=True, help="rho_s (kg/m^3)")
    pw.set_defaults(run=_cmd_p_wave)
    uc = msub.add_parser("ucs", help="Hoek-Brown rock-mass UCS = sqrt(S) UCS_r")
    uc.add_argument("--intact-ucs", type=float, required=True, help="UCS_r (Pa)")
    uc.add_argument("--hoek-brown-s", type=float, required=True, help="Hoek-Brown S")
    uc.set_defaults(run=_cmd_ucs)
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
        Exit status: 0 on success, 2 on invalid input (message on stderr).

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
    except SystemExit as exc:  # argparse: usage error (2) or --help (0)
        return int(exc.code or 0)
    try:
        lines = args.run(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for line in lines:
        print(line)
    return 0
