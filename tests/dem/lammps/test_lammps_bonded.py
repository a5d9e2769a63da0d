"""Bonded scenes exported to LAMMPS's BPM package (dem.lammps.bpm, dem.lammps.export), and
LAMMPS-backed comparisons on the S2 CI block (marked ``lammps``, skipped without a LAMMPS
that has the BPM package)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import dem
from dem.effects.base import SceneError
from dem.lammps.bpm import LAW_DIFFERENCES, TWIST_LIMIT, bond_coefficients
from dem.lammps.export import export_scene
from dem.lammps.runner import find_lmp, lammps_packages, parse_dump
from dem.laws import damping_ratio
from dem.tables import BP


def _has_bpm() -> bool:
    lmp = find_lmp()
    return lmp is not None and "BPM" in lammps_packages(lmp)[0].split()


needs_bpm = pytest.mark.skipif(
    not _has_bpm(), reason="no LAMMPS with the BPM package (pip install rockboost[lammps])")


@pytest.fixture(scope="module")
def s2() -> dem.Scene:
    return dem.load_scene("s2_zhao2017")


@pytest.fixture(scope="module")
def s2_export(s2: dem.Scene, tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("s2_export")
    export_scene(s2, d, quiet=True)
    return d


def _section(text: str, name: str) -> list[list[str]]:
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.split("#")[0].strip() == name)
    out = []
    for ln in lines[k + 2:]:
        if not ln.strip():
            break
        out.append(ln.split())
    return out


def test_bonded_export_writes_bpm_input(s2: dem.Scene, s2_export: Path) -> None:
    text = (s2_export / "in.scene").read_text()
    for needle in ("atom_style bpm/sphere", "newton    on off", "special_bonds lj/coul 1.0 1.0 1.0",
                   "bond_style bpm/rotational overlay/pair yes smooth no break yes",
                   "include   bonds.coeffs", "pair_style granular", "nve/bpm/sphere disc",
                   "damping/cundall 0.01 0.01", "v_damage"):
        assert needle in text, needle
    # read_data before bond_style (BPM's history fix needs the box), damping after the walls
    assert text.index("read_data") < text.index("bond_style")
    assert text.index("wall/gran/region") < text.index("damping/cundall")
    coeff = re.search(r"^pair_coeff \* \* (.*)$", text, re.M).group(1).split()
    assert coeff[:2] == ["hooke", "15000000.0"] and coeff[-2:] == ["coeff_restitution",
                                                                      "limit_damping"]
    # LAMMPS converts e with the unclamped formula: the e written has rockboost's zeta
    zeta = damping_ratio(0.5)
    e_l = float(coeff[2])
    assert -math.log(e_l) / math.sqrt(math.pi**2 + math.log(e_l) ** 2) == pytest.approx(
        zeta, rel=1e-12)


def test_bonded_export_bonds_are_rockboosts(s2: dem.Scene, s2_export: Path) -> None:
    """Every exported bond joins rockboost's disks and its type carries its own springs and
    strengths (one type per distinct bond by default)."""
    data = (s2_export / "data.disks").read_text()
    bonds = np.array(_section(data, "Bonds"), dtype=np.int64)
    b = s2.bonds
    assert len(bonds) == b.n and f"{b.n} bonds" in data
    np.testing.assert_array_equal(bonds[:, 2] - 1, b.i)
    np.testing.assert_array_equal(bonds[:, 3] - 1, b.j)
    rows = {int(t[1]): [float(v) for v in t[2:]] for t in
            (ln.split() for ln in (s2_export / "bonds.coeffs").read_text().splitlines()
             if ln.startswith("bond_coeff"))}
    c = np.array([rows[t] for t in bonds[:, 1]])
    prm = b.prm
    np.testing.assert_array_equal(c[:, 0], prm[:, BP["kn"]])
    np.testing.assert_array_equal(c[:, 1], prm[:, BP["ks"]])
    np.testing.assert_array_equal(c[:, 3], prm[:, BP["km"]])
    np.testing.assert_allclose(c[:, 4], prm[:, BP["sigma_t"]] * prm[:, BP["area"]], rtol=1e-15)
    np.testing.assert_allclose(c[:, 5], prm[:, BP["cohesion"]] * prm[:, BP["area"]], rtol=1e-15)
    np.testing.assert_allclose(c[:, 7], prm[:, BP["sigma_t"]] * prm[:, BP["inertia"]]
                               / prm[:, BP["rbar"]], rtol=1e-15)
    assert np.all(c[:, 6] == TWIST_LIMIT) and np.all(c[:, 8:] == 0.0)
    man = json.loads((s2_export / "export.json").read_text())
    assert man["bonds"]["max_coefficient_deviation"] == 0.0
    assert man["law_differences"] == list(LAW_DIFFERENCES)
    assert man["not_exported"] == [] and man["warnings"] == []


def test_bond_types_binned_reports_deviation(s2: dem.Scene, tmp_path: Path) -> None:
    ex = export_scene(s2, tmp_path, quiet=True, bond_types=16)
    assert 1 <= ex.manifest["bonds"]["n_types"] <= 16
    assert 0.0 < ex.manifest["bonds"]["max_coefficient_deviation"] < 1.0
    with pytest.raises(SceneError, match="max_types = 0"):
        bond_coefficients(s2, 0)


@pytest.mark.parametrize(("name", "crit"), [("s4_lin2022", "linearpbond"),
                                            ("s5_tangjia_ci", "pc2004")])
def test_criteria_without_bpm_equivalent_refused(tmp_path: Path, name: str, crit: str) -> None:
    scene = dem.load_scene(name)
    with pytest.raises(SceneError, match=rf"effects.bonds.criterion = '{crit}'.*summed") as exc:
        export_scene(scene, tmp_path, quiet=True)
    assert "\n" not in str(exc.value)
    assert not (tmp_path / "data.disks").exists()


def test_debonded_joints_start_broken(tmp_path: Path) -> None:
    """S3's debonded joints are not written; the damage counts them as rockboost does."""
    scene = dem.load_scene("s3_zhao2018", config="T3")
    broken = int(scene.bonds.broken0.sum())
    assert broken > 0
    ex = export_scene(scene, tmp_path, quiet=True)
    man = ex.manifest["bonds"]
    assert man["n_bonds"] == scene.bonds.n - broken and man["n_total"] == scene.bonds.n
    text = ex.input_path.read_text()
    assert f"variable  damage equal ({scene.bonds.n}-c_nbsum/2)/{scene.bonds.n}" in text


# ------------------------------------------------------------------ LAMMPS-backed


@pytest.mark.lammps
@needs_bpm
def test_bonded_single_run_matches_until_impact(tmp_path: Path) -> None:
    """The S2 CI block in both codes: identical masses, momentum equal to 1e-5 until the
    floor impact (bonds stretch little before it), then within the law differences."""
    from dem.lammps.compare import compare_lammps

    scene = dem.load_scene("s2_zhao2017", n_steps=1500)
    cmp = compare_lammps(scene, out=tmp_path)
    d = parse_dump((tmp_path / "final.dump").read_text())
    np.testing.assert_allclose(d["mass"][np.argsort(d["id"])], scene.mass, rtol=1e-14)
    diff = cmp.differences
    for name in ("px", "py", "ke_trans"):
        assert diff[name]["to_impact"] < 1e-5, (name, diff[name])
    assert "damage" in diff and cmp.lammps["damage"][-1] > 0.1
    assert diff["px"]["through_impact"] < 0.03, diff["px"]
    assert diff["damage"]["through_impact"] < 0.1, diff["damage"]


@pytest.mark.lammps
@needs_bpm
def test_bonded_ensemble_ci_block(tmp_path: Path) -> None:
    """Ensemble means of p_x and damage on the S2 CI block: equal before the impact; after it
    they differ by a few percent, far beyond the rockboost-vs-rockboost control — a
    systematic difference of the laws (docs/lammps.md), not sampling."""
    from dem.lammps.ensemble import compare_ensemble

    scene = dem.load_scene("s2_zhao2017", n_steps=2500)
    res = compare_ensemble(scene, members=3, perturbation=1e-6, out=tmp_path)
    d, c = res.differences, res.control
    assert d["px"]["to_impact"] < 1e-5 and d["damage"]["to_impact"] == 0.0
    assert d["px"]["through_impact"] < 0.03 and d["damage"]["through_impact"] < 0.08
    assert c["px"]["through_impact"] < 0.002 and c["damage"]["through_impact"] < 0.02
    assert d["damage"]["through_impact"] > c["damage"]["through_impact"]
    summary = json.loads((tmp_path / "ensemble.json").read_text())
    assert "damage" in summary["differences"] and "damage" in res.report()
    assert res.plot(tmp_path / "e.png").is_file()


def test_cli_export_bond_types(tmp_path: Path) -> None:
    from dem.cli import main

    assert main(["export-lammps", "s2_zhao2017", "--out", str(tmp_path),
                 "--bond-types", "9"]) == 0
    man = json.loads((tmp_path / "export.json").read_text())
    assert man["bonds"]["n_types"] <= 9 and (tmp_path / "bonds.coeffs").is_file()


def test_cli_compare_bonded_needs_bpm(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                      capsys: pytest.CaptureFixture) -> None:
    """An lmp without BPM (Debian's 2021 build) is refused before anything runs."""
    import os
    import stat
    import sys

    from dem.cli import main

    if os.name != "posix":
        pytest.skip("the fake lmp is a #! script (POSIX only)")
    fake = tmp_path / "lmp"
    fake.write_text(f"#!{sys.executable}\nprint('Large-scale Atomic/Molecular Massively Parallel "
                    "Simulator - 29 Sep 2021\\n\\nInstalled packages:\\n\\nGRANULAR KSPACE\\n')\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("ROCKBOOST_LMP", str(fake))
    assert main(["compare-lammps", "s2_zhao2017", "--set", "n_steps=10"]) == 2
    err = capsys.readouterr().err
    assert "BPM" in err and "29 Sep 2021" in err and "pip install rockboost[lammps]" in err
