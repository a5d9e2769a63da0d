"""The distribution as a user gets it: a wheel built from a clean copy of the tree.

The wheel is built offline (``pip wheel --no-deps --no-build-isolation --no-index``, with the
setuptools and wheel of the ``[test]`` extra) and installed into a fresh virtual environment
that sees this interpreter's third-party packages (numpy, numba, ...) through a plain path
entry, but not the editable rockboost of the working tree (its ``.pth`` finder is not run).
Every module of the tree must import from the venv, every data file of the packages must be in
the wheel, and the console scripts must run.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("boost", "dem", "validation", "paper_figures")
SCRIPTS = ("rockboost-boost", "rockboost-dem", "rockboost-validate", "rockboost-figures")
VERSION = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
JUNK = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build", "dist")


def _source_files() -> tuple[list[str], list[str]]:
    """(module names, package data files relative to the root) of the tree's packages."""
    modules, data = [], []
    for top in PACKAGES:
        for path in sorted((ROOT / top).rglob("*")):
            rel = path.relative_to(ROOT)
            if "__pycache__" in rel.parts or path.is_dir():
                continue
            if not all((ROOT.joinpath(*rel.parts[:i]) / "__init__.py").is_file()
                       for i in range(1, len(rel.parts))):
                continue  # not inside a package
            if path.suffix == ".py":
                parts = list(rel.with_suffix("").parts)
                if parts[-1] == "__init__":
                    parts.pop()
                modules.append(".".join(parts))
            elif path.suffix != ".pyc":
                data.append(rel.as_posix())
    return modules, data


def _run(args: list[str], cwd: Path, env: dict[str, str], timeout: float = 300) -> str:
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, (f"{' '.join(map(str, args))} exited {proc.returncode}:\n"
                                  f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(wheel, venv python, venv bin folder, env, work folder, venv site-packages) of a
    fresh install."""
    tmp = tmp_path_factory.mktemp("packaging")
    src = tmp / "src"
    src.mkdir()
    for top in PACKAGES:
        shutil.copytree(ROOT / top, src / top, ignore=JUNK)
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        if (ROOT / name).is_file():
            shutil.copy(ROOT / name, src / name)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "PIP_"))}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env["ROCKBOOST_KERNEL_CACHE"] = str(tmp / "kernels")
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "--no-index", "-q", "-w", str(tmp / "dist"), str(src)], tmp, env)
    (wheel,) = (tmp / "dist").glob("rockboost-*.whl")

    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, env)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    py = bindir / ("python.exe" if os.name == "nt" else "python")
    purelib = Path(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                        tmp, env).strip())
    # this interpreter's site-packages as plain path entries: the dependencies import, but the
    # .pth files there (the editable install's finder among them) are not run
    deps = [p for p in dict.fromkeys([*site.getsitepackages(), site.getusersitepackages()])
            if Path(p).is_dir()]
    (purelib / "_rockboost_test_deps.pth").write_text("\n".join(deps) + "\n")
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps",
          "--no-index", "-q", str(wheel)], tmp, env)
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    return wheel, py, bindir, env, tmp, purelib


def test_every_module_imports_from_the_install(installed):
    """All modules of the tree import, from the venv's site-packages, not the working tree."""
    _, py, _, env, tmp, purelib = installed
    modules, _ = _source_files()
    code = ("import importlib, sys\n"
            f"mods = {modules!r}\n"
            "bad = []\n"
            "for m in mods:\n"
            "    f = importlib.import_module(m).__file__\n"
            f"    if not f.startswith({str(purelib)!r}): bad.append((m, f))\n"
            "print(len(mods), bad)\n")
    out = _run([str(py), "-c", code], tmp, env)
    assert out.strip() == f"{len(modules)} []", out
    assert {"boost.symbolic", "dem.effects", "dem.lammps", "validation.reference"} <= set(modules)


def test_wheel_holds_the_package_data(installed):
    """Every non-Python file of the packages (scenes, tables, LAMMPS input) is in the wheel."""
    wheel = installed[0]
    _, data = _source_files()
    names = set(zipfile.ZipFile(wheel).namelist())
    assert data, "no package data found in the tree"
    missing = sorted(set(data) - names)
    assert not missing, f"not in {wheel.name}: {missing}"


def test_console_scripts_and_version(installed):
    """Each console script runs and reports ``rockboost <version>``."""
    _, py, bindir, env, tmp, _ = installed
    for script in SCRIPTS:
        exe = shutil.which(script, path=str(bindir))
        assert exe is not None, f"{script} not installed in {bindir}"
        assert _run([exe, "--version"], tmp, env).strip() == f"rockboost {VERSION}"


def test_cli_calls_read_installed_data(installed):
    """Small calls through the installed scripts: the shipped scenes, a scene with a profile
    CSV, the boost ratio, the validation case list."""
    _, py, bindir, env, tmp, _ = installed
    scenes = [line.split()[0] for line in
              _run([str(bindir / "rockboost-dem"), "scenes"], tmp, env).splitlines()]
    assert sorted(scenes) == sorted(p.stem for p in (ROOT / "dem" / "scenes").glob("*.toml"))
    info = _run([str(bindir / "rockboost-dem"), "info", "s5_tangjia_ci"], tmp, env)
    assert "dt =" in info
    ratio = ["-m", "boost", "ratio", "--slope-deg", "60", "--ejection-speed", "10",
             "--impact-speed", "20"]
    expected = _run([sys.executable, *ratio], ROOT, dict(os.environ))
    assert "boost ratio F" in expected
    assert _run([str(py), *ratio], tmp, env) == expected
    cases = [line.split()[0] for line in
             _run([str(bindir / "rockboost-validate"), "--list"], tmp, env).splitlines()]
    assert "multipaper_closedforms_analytic" in cases
