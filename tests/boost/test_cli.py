"""CLI: python -m boost <subcommand>; values with units, labelled boosts, flag-named errors.

Exit status: 0 success, 2 malformed command line (argparse), 1 value out of range.
"""

import re
import subprocess
import sys

import pytest

import boost
from boost.cli import main, version


def run(argv, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def value(out, label):
    """The number printed after ``label: `` (first line that starts with it)."""
    for line in out.splitlines():
        if line.startswith(label + ": "):
            return float(line[len(label) + 2:].split()[0])
    raise AssertionError(f"no line {label!r} in\n{out}")


SECTOR = "sector boost ratio F = Delta P_x / P_x (SI Eq. 7, ground frame)"
LAB = "lab-frame boost ratio B = Delta P_x / P_x (ours, frame moving with the mass)"


def test_p_wave_and_ucs(capsys):
    rc, out, _ = run(["materials", "p-wave", "--young-modulus", "1.67e9", "--poisson", "0.25",
                      "--porosity", "0.41", "--grain-density", "2650"], capsys)
    assert rc == 0 and "1132" in out and "m/s" in out
    rc, out, _ = run(["materials", "ucs", "--intact-ucs", "108.9e6", "--hoek-brown-s", "0.001"],
                     capsys)
    assert rc == 0 and "3.44" in out and "Pa" in out


def test_two_clast(capsys):
    rc, out, _ = run(["two-clast", "--slope-deg", "45", "--horizontal-speed", "10", "--mass",
                      "4", "--clast-mass", "1", "--friction", "0.5", "--gravity", "10"], capsys)
    assert rc == 0
    assert "K: 2 (dimensionless)" in out
    assert "stretching R2 - R1: 80 m" in out
    assert "clast 2 speed: 30 m/s" in out
    assert "fragmented: yes" in out


def test_two_clast_below_critical(capsys):
    rc, out, _ = run(["two-clast", "--slope-deg", "10", "--horizontal-speed", "10", "--mass",
                      "2", "--clast-mass", "1", "--fragmentation-energy", "100", "--friction",
                      "0.5"], capsys)
    assert rc == 0 and "fragmented: no" in out and "K: 0 " in out
    assert "critical slope angle: 45 deg" in out


def test_moment_and_runout(capsys):
    rc, out, _ = run(["moment", "--n", "0", "--K", "1", "--alpha", "1", "--m-min", "1",
                      "--m-max", "1e18"], capsys)
    assert rc == 0 and "I_0: 41.4465 kg (m/s)^0" in out
    rc, out, _ = run(["runout", "--horizontal-speed", "20", "--friction", "0.5", "--gravity",
                      "10", "--gain", "0.1"], capsys)
    assert rc == 0
    assert "runout R: 40 m" in out
    assert "Delta R / R: 0.21" in out
    assert "runout increase Delta R: 8.4 m" in out


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["two-clast", "--slope-deg", "90", "--horizontal-speed", "10", "--mass", "4",
          "--clast-mass", "1", "--friction", "0.5"], "--slope-deg"),
        (["two-clast", "--slope-deg", "40", "--horizontal-speed", "10", "--mass", "4",
          "--clast-mass", "5", "--friction", "0.5"], "--clast-mass"),
        (["runout", "--horizontal-speed", "10", "--friction", "-1"], "--friction"),
        (["runout", "--horizontal-speed", "10", "--friction", "1", "--gain", "-2"], "--gain"),
        (["moment", "--n", "1", "--K", "1", "--alpha", "1", "--m-min", "2", "--m-max", "1"],
         "--m-max"),
        (["materials", "p-wave", "--young-modulus", "1e9", "--poisson", "0.5", "--porosity",
          "0.4", "--grain-density", "2650"], "--poisson"),
        (["ratio", "--slope-deg", "70", "--ejection-speed", "-1", "--impact-speed", "20"],
         "--ejection-speed"),
        (["ratio", "--slope-deg", "95", "--ejection-speed", "1", "--impact-speed", "20"],
         "--slope-deg"),
        (["ratio", "--slope-deg", "70", "--ejection-speed", "1", "--impact-speed", "nan"],
         "--impact-speed"),
        (["ratio", "--slope-deg", "70", "--ejection-speed", "1", "--impact-speed", "2",
          "--mass-fraction", "2"], "--mass-fraction"),
        (["ratio", "--slope-deg", "70", "--ejection-speed", "1", "--impact-speed", "2",
          "--mass", "0"], "--mass"),
    ],
)
def test_bad_values_exit_1_one_line_naming_the_flag(argv, flag, capsys):
    rc, out, err = run(argv, capsys)
    assert rc == 1 and out == ""
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert flag in err
    # no Python parameter name (snake_case) left where a flag is meant
    assert not re.search(r"\b[a-z]+_[a-z_]+\b", err), err


def test_usage_errors_exit_2_one_line(capsys):
    for argv in ([], ["runout", "--horizontal-speed", "abc", "--friction", "1"],
                 ["ratio", "--slope-deg", "70", "--impact-speed", "20"],
                 ["runout", "--horizontal-speed", "1", "--friction", "1", "--bogus", "1"]):
        rc, out, err = run(argv, capsys)
        assert rc == 2 and out == "" and err.startswith("error: ") and err.count("\n") == 1
    assert run(["--help"], capsys)[0] == 0


@pytest.mark.parametrize("cmd, use", [
    (["ratio", "--slope-deg", "70", "--speed", "10", "--impact-speed", "20"], "--ejection-speed"),
    (["runout", "--speed", "10", "--friction", "0.5"], "--horizontal-speed"),
    (["two-clast", "--slope-deg", "45", "--speed", "10", "--mass", "4", "--clast-mass", "1",
      "--friction", "0.5"], "--horizontal-speed"),
])
def test_ambiguous_speed_flag_refused_with_its_replacement(cmd, use, capsys):
    rc, _, err = run(cmd, capsys)
    assert rc == 2 and use in err and err.count("\n") == 1


def test_version(capsys):
    assert re.fullmatch(r"rockboost \S+", version())
    rc, out, _ = run(["--version"], capsys)
    assert rc == 0 and out.strip() == version()


def test_version_fallback_when_not_installed(monkeypatch):
    from importlib import metadata

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", missing)
    assert version() == "rockboost 0.1.0+unknown"


def test_subprocess_module_entry_point():
    ok = subprocess.run([sys.executable, "-m", "boost", "runout", "--horizontal-speed", "20",
                         "--friction", "0.5", "--gravity", "10"],
                        capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and "runout R: 40 m" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "boost", "materials", "ucs", "--intact-ucs", "-1",
                          "--hoek-brown-s", "0.1"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1
    assert "--intact-ucs" in bad.stderr and "Traceback" not in bad.stderr


def test_ratio_wiring(monkeypatch, capsys):
    """Every input reaches both models (the lab-frame model used to miss --mass-fraction)."""
    calls = {}

    def fake_ratio(slope_deg, ejection_speed, impact_speed, mass_fraction=1.0, restitution=0.0):
        calls["ratio"] = (slope_deg, ejection_speed, impact_speed, mass_fraction, restitution)
        return 0.5

    def fake_gain(slope_deg, ejection_speed, fragment_mass, restitution=0.0):
        calls["gain"] = (slope_deg, ejection_speed, fragment_mass, restitution)
        return 12.0

    def fake_lab(slope_deg, ejection_speed, impact_speed, restitution=0.0, method="exact", *,
                 mass_fraction=1.0):
        calls["lab"] = (slope_deg, ejection_speed, impact_speed, restitution, method,
                        mass_fraction)
        return 0.25

    monkeypatch.setattr(boost, "boost_ratio", fake_ratio)
    monkeypatch.setattr(boost, "momentum_gain", fake_gain)
    monkeypatch.setattr(boost, "lab_frame_boost_ratio", fake_lab)
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--ejection-speed", "10", "--impact-speed",
                      "20", "--mass-fraction", "0.3", "--restitution", "0.2", "--mass", "100"],
                     capsys)
    assert rc == 0
    assert calls["ratio"] == (70.0, 10.0, 20.0, 0.3, 0.2)
    assert calls["gain"] == (70.0, 10.0, 0.3, 0.2)        # per unit total mass
    assert calls["lab"] == (70.0, 10.0, 20.0, 0.2, "exact", 0.3)
    assert value(out, SECTOR) == 0.5 and value(out, LAB) == 0.25
    assert value(out, "momentum gain Delta P_x (sector, SI Eq. 6; M = 100 kg)") == 1200.0


def test_ratio_zero_mass_fraction_gives_zero_boosts(capsys):
    """--mass-fraction 0: no fragments, both boosts exactly 0 (was: lab frame as if 1)."""
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--ejection-speed", "10", "--impact-speed",
                      "20", "--mass-fraction", "0"], capsys)
    assert rc == 0
    assert f"{SECTOR}: 0 (dimensionless)" in out and f"{LAB}: 0 (dimensionless)" in out


def test_ratio_real_values_and_labels(capsys):
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--ejection-speed", "10", "--impact-speed",
                      "20", "--mass-fraction", "0.4", "--restitution", "0.1"], capsys)
    assert rc == 0
    F = float(boost.boost_ratio(70.0, 10.0, 20.0, 0.4, 0.1))
    B = float(boost.lab_frame_boost_ratio(70.0, 10.0, 20.0, 0.1, mass_fraction=0.4))
    assert value(out, SECTOR) == pytest.approx(F, rel=1e-5)
    assert value(out, LAB) == pytest.approx(B, rel=1e-5)
    # which formula, which frame, when to use: in the output itself
    assert "SI Eq. 7" in out and "ground frame" in out and "Ours (not in the paper)" in out
    assert "Use it when v is comparable to U_x" in out
    ux = value(out, "horizontal impact speed U_x = U cos(slope)")
    assert ux == pytest.approx(20.0 * 0.3420201433256687, rel=1e-5)
    assert value(out, "speed ratio r = U_x / v") == pytest.approx(ux / 10.0, rel=1e-5)


def test_ratio_no_mass_default(capsys):
    """Without --mass: per-unit-mass gains (m/s), labelled as such; no kg m/s anywhere."""
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--ejection-speed", "10", "--impact-speed",
                      "20"], capsys)
    assert rc == 0 and "kg m/s" not in out and "M = " not in out
    per_m = value(out, "momentum gain per unit total mass Delta P_x / M (sector, SI Eq. 6)")
    assert per_m == pytest.approx(float(boost.momentum_gain(70.0, 10.0, 1.0)), rel=1e-5)
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--ejection-speed", "10", "--impact-speed",
                      "20", "--mass", "1000"], capsys)
    assert value(out, "momentum gain Delta P_x (sector, SI Eq. 6; M = 1000 kg)") == \
        pytest.approx(1000.0 * per_m, rel=1e-5)


def test_exact_zero_printed_as_zero(capsys):
    """v = U cos(60 deg) exactly: B = 0, printed as 0 (was 1.2242e-17)."""
    rc, out, _ = run(["ratio", "--slope-deg", "60", "--ejection-speed", "10", "--impact-speed",
                      "20"], capsys)
    assert rc == 0 and f"{LAB}: 0 (dimensionless)" in out and "e-17" not in out
    assert "momentum gain per unit total mass Delta P_x / M (lab frame, ours): 0 m/s" in out


def test_vertical_slope_infinite_ratio_explained(capsys):
    rc, out, _ = run(["ratio", "--slope-deg", "90", "--ejection-speed", "10", "--impact-speed",
                      "20"], capsys)
    assert rc == 0 and f"{SECTOR}: inf" in out and "U_x = 0" in out
    assert value(out, "momentum gain per unit total mass Delta P_x / M (lab frame, ours)") == \
        pytest.approx(10.0 / 3.141592653589793, rel=1e-5)
