"""CLI: python -m boost <subcommand>; values with units, exit status 2 on bad input."""

import subprocess
import sys

import pytest

import boost
from boost.cli import main


def run(argv, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def test_p_wave_and_ucs(capsys):
    rc, out, _ = run(["materials", "p-wave", "--young-modulus", "1.67e9", "--poisson", "0.25",
                      "--porosity", "0.41", "--grain-density", "2650"], capsys)
    assert rc == 0 and "1132" in out and "m/s" in out
    rc, out, _ = run(["materials", "ucs", "--intact-ucs", "108.9e6", "--hoek-brown-s", "0.001"],
                     capsys)
    assert rc == 0 and "3.44" in out and "Pa" in out


def test_two_clast(capsys):
    rc, out, _ = run(["two-clast", "--slope-deg", "45", "--speed", "10", "--mass", "4",
                      "--clast-mass", "1", "--friction", "0.5", "--gravity", "10"], capsys)
    assert rc == 0
    assert "K: 2 (dimensionless)" in out
    assert "stretching R2 - R1: 80 m" in out
    assert "clast 2 speed: 30 m/s" in out
    assert "fragmented: yes" in out


def test_two_clast_below_critical(capsys):
    rc, out, _ = run(["two-clast", "--slope-deg", "10", "--speed", "10", "--mass", "2",
                      "--clast-mass", "1", "--fragmentation-energy", "100", "--friction", "0.5"],
                     capsys)
    assert rc == 0 and "fragmented: no" in out and "K: 0 " in out
    assert "critical slope angle: 45 deg" in out


def test_moment_and_runout(capsys):
    rc, out, _ = run(["moment", "--n", "0", "--K", "1", "--alpha", "1", "--m-min", "1",
                      "--m-max", "1e18"], capsys)
    assert rc == 0 and "I_0: 41.4465 kg (m/s)^0" in out
    rc, out, _ = run(["runout", "--speed", "20", "--friction", "0.5", "--gravity", "10",
                      "--gain", "0.1"], capsys)
    assert rc == 0
    assert "runout R: 40 m" in out
    assert "Delta R / R: 0.21" in out
    assert "runout increase Delta R: 8.4 m" in out


@pytest.mark.parametrize(
    "argv, name",
    [
        (["two-clast", "--slope-deg", "90", "--speed", "10", "--mass", "4", "--clast-mass", "1",
          "--friction", "0.5"], "slope_deg"),
        (["runout", "--speed", "10", "--friction", "-1"], "friction"),
        (["moment", "--n", "1", "--K", "1", "--alpha", "1", "--m-min", "2", "--m-max", "1"],
         "m_max"),
        (["materials", "p-wave", "--young-modulus", "1e9", "--poisson", "0.5", "--porosity",
          "0.4", "--grain-density", "2650"], "poisson"),
    ],
)
def test_bad_input_exit_2(argv, name, capsys):
    rc, out, err = run(argv, capsys)
    assert rc == 2 and out == ""
    assert err.startswith("error: ") and name in err and "Traceback" not in err


def test_usage_errors_exit_2(capsys):
    assert run([], capsys)[0] == 2
    assert run(["runout", "--speed", "abc", "--friction", "1"], capsys)[0] == 2
    assert run(["--help"], capsys)[0] == 0


def test_subprocess_module_entry_point():
    ok = subprocess.run([sys.executable, "-m", "boost", "runout", "--speed", "20", "--friction",
                         "0.5", "--gravity", "10"], capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and "runout R: 40 m" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "boost", "materials", "ucs", "--intact-ucs", "-1",
                          "--hoek-brown-s", "0.1"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2
    assert "intact_ucs" in bad.stderr and "Traceback" not in bad.stderr


def test_ratio_wiring(monkeypatch, capsys):
    calls = {}

    def fake_ratio(slope_deg, ejection_speed, impact_speed, mass_fraction=1.0, restitution=0.0):
        calls["ratio"] = (slope_deg, ejection_speed, impact_speed, mass_fraction, restitution)
        return 0.5

    def fake_gain(slope_deg, ejection_speed, fragment_mass, restitution=0.0):
        calls["gain"] = (slope_deg, ejection_speed, fragment_mass, restitution)
        return 12.0

    def fake_lab(slope_deg, ejection_speed, impact_speed, restitution=0.0, method="exact"):
        calls["lab"] = (slope_deg, ejection_speed, impact_speed, restitution, method)
        return 0.25

    monkeypatch.setattr(boost, "boost_ratio", fake_ratio)
    monkeypatch.setattr(boost, "momentum_gain", fake_gain)
    monkeypatch.setattr(boost, "lab_frame_boost_ratio", fake_lab)
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--speed", "10", "--impact-speed", "20",
                      "--mass-fraction", "0.3", "--restitution", "0.2", "--mass", "100"], capsys)
    assert rc == 0
    assert calls["ratio"] == (70.0, 10.0, 20.0, 0.3, 0.2)
    assert calls["gain"] == (70.0, 10.0, 30.0, 0.2)
    assert calls["lab"] == (70.0, 10.0, 20.0, 0.2, "exact")
    assert "boost ratio F (isotropic ejection, SI 7): 0.5 (dimensionless)" in out
    assert "kg m/s" in out and "lab-frame boost ratio (ours, exact): 0.25" in out


def test_ratio_real(capsys):
    try:
        expected = boost.boost_ratio(70.0, 10.0, 20.0)
    except NotImplementedError:
        pytest.skip("boost.sectors not implemented yet")
    rc, out, _ = run(["ratio", "--slope-deg", "70", "--speed", "10", "--impact-speed", "20"],
                     capsys)
    assert rc == 0 and f"{float(expected):.6g}" in out
