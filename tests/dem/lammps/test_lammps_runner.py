"""Tests of dem.lammps.runner: log/dump parsing (no LAMMPS needed), command building with
fake binaries, and LAMMPS-backed runs of the shipped in.kink2d (skipped without lmp)."""

from __future__ import annotations

import math
import os
import stat
import sys
from pathlib import Path

import numpy as np
import pytest

from dem.lammps import runner
from dem.lammps.runner import (
    LammpsError,
    LammpsNotFound,
    bench_positions_from_text,
    find_lmp,
    find_mpirun,
    kink2d_input,
    lammps_bench_positions,
    parse_bench_geometry,
    parse_dump,
    parse_log,
    run_lammps,
)

# --------------------------------------------------------------------------- fixtures
# Captured from /usr/bin/lmp (LAMMPS 29 Sep 2021 - Update 2, Debian) running in.kink2d:
#   lmp -in in.kink2d -var N 1000 -var nsteps 2000 -var nequil 1000
#       -var pstyle gran/hooke/history -var wstyle hooke/history -log log.txt -screen none
# (input echo and neighbour-list info abridged; every line the parser reads is verbatim except
# that the trailing blanks LAMMPS prints after thermo lines are dropped here -- see
# test_parse_tolerates_trailing_blanks)
LOG_NP1 = """\
LAMMPS (29 Sep 2021 - Update 2)
  using 1 OpenMP thread(s) per MPI task
# 2D granular "kink" benchmark: block of disks on a 30-degree incline that
variable  N      index 10000
create_box 1 box
Created orthogonal box = (0.0000000 0.0000000 -0.50000000) to (90.761230 49.848512 0.50000000)
  1 by 1 by 1 MPI processor grid
create_atoms 1 region blk
Created 1080 atoms
thermo_style custom step atoms c_ke1 c_cavg cpu
thermo    1000
thermo_modify lost ignore norm no

run   ${nequil}
run   1000
Neighbor list info ...
  update every 1 steps, delay 0 steps, check yes
  max neighbors/atom: 2000, page size: 100000
  master list distance cutoff = 1.1
Per MPI rank memory allocation (min/avg/max) = 11.90 | 11.90 | 11.90 Mbytes
Step Atoms c_ke1 c_cavg CPU
       0     1080            0    5.7574074            0
    1000     1080    4.1328714     2.612963  0.092411431
Loop time of 0.0924316 on 1 procs for 1000 steps with 1080 atoms

Performance: 186948.963 tau/day, 10818.806 timesteps/s
99.7% CPU use with 1 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.057107   | 0.057107   | 0.057107   |   0.0 | 61.78
Neigh   | 0          | 0          | 0          |   0.0 |  0.00
Comm    | 0.00011434 | 0.00011434 | 0.00011434 |   0.0 |  0.12
Output  | 7.2426e-05 | 7.2426e-05 | 7.2426e-05 |   0.0 |  0.08
Modify  | 0.032888   | 0.032888   | 0.032888   |   0.0 | 35.58
Other   |            | 0.002249   |            |       |  2.43

Nlocal:        1080.00 ave        1080 max        1080 min
Histogram: 1 0 0 0 0 0 0 0 0 0
Nghost:         0.00000 ave           0 max           0 min
Histogram: 1 0 0 0 0 0 0 0 0 0
Neighs:        3109.00 ave        3109 max        3109 min
Histogram: 1 0 0 0 0 0 0 0 0 0

Total # of neighbors = 3109
Ave neighs/atom = 2.8787037
Neighbor list builds = 0
Dangerous builds = 0
# dynamic balancing must be defined after the history fix created by the first run
if "${bal} > 0" then "fix lb all balance 500 1.05 shift x 20 1.0"
run   ${nsteps}
run   2000
Per MPI rank memory allocation (min/avg/max) = 12.03 | 12.03 | 12.03 Mbytes
Step Atoms c_ke1 c_cavg CPU
    1000     1080    4.1328714     2.612963            0
    2000     1080    12.341455    2.5333333  0.094996279
    3000     1080     24.20878    2.7537037   0.18143251
Loop time of 0.181455 on 1 procs for 2000 steps with 1080 atoms

Performance: 190460.264 tau/day, 11022.006 timesteps/s
99.8% CPU use with 1 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.10707    | 0.10707    | 0.10707    |   0.0 | 59.01
Neigh   | 0.00010118 | 0.00010118 | 0.00010118 |   0.0 |  0.06
Comm    | 0.00028107 | 0.00028107 | 0.00028107 |   0.0 |  0.15
Output  | 0.00021405 | 0.00021405 | 0.00021405 |   0.0 |  0.12
Modify  | 0.069189   | 0.069189   | 0.069189   |   0.0 | 38.13
Other   |            | 0.004597   |            |       |  2.53

Nlocal:        1080.00 ave        1080 max        1080 min
Histogram: 1 0 0 0 0 0 0 0 0 0

Total # of neighbors = 3109
Ave neighs/atom = 2.8787037
Neighbor list builds = 2
Dangerous builds = 0
Total wall time: 0:00:00
"""

# Same LAMMPS, 2 ranks, gran/hooke, -var bal 1 (N 1000, nequil 500, nsteps 1000): a warning
# before the first run, and min/avg/max differing between ranks.
LOG_NP2 = """\
LAMMPS (29 Sep 2021 - Update 2)
  using 1 OpenMP thread(s) per MPI task
  2 by 1 by 1 MPI processor grid
balance 1.0 shift x 20 1.0
Balancing ...
WARNING: Communication cutoff is 0.0. No ghost atoms will be generated. Atoms may get lost. (src/comm_brick.cpp:209)
  initial/final imbalance factor  = 2.0000000 1.0000000
Per MPI rank memory allocation (min/avg/max) = 4.305 | 4.325 | 4.345 Mbytes
Step Atoms c_ke1 c_cavg CPU
       0     1080            0    5.7574074            0
     500     1080    2.5371991    2.5796296   0.22360168
Loop time of 0.223622 on 2 procs for 500 steps with 1080 atoms

Performance: 38636.636 tau/day, 2235.916 timesteps/s
34.5% CPU use with 2 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.032683   | 0.036681   | 0.040678   |   2.1 | 16.40
Neigh   | 0          | 0          | 0          |   0.0 |  0.00
Comm    | 0.10438    | 0.13423    | 0.16408    |   8.1 | 60.03
Output  | 0.00025743 | 0.00026265 | 0.00026788 |   0.0 |  0.12
Modify  | 0.0091132  | 0.017319   | 0.025524   |   6.2 |  7.74
Other   |            | 0.03513    |            |       | 15.71

Nlocal:        540.000 ave         540 max         540 min
Histogram: 2 0 0 0 0 0 0 0 0 0
Neighbor list builds = 0
Dangerous builds = 0
fix lb all balance 500 1.05 shift x 20 1.0
run   1000
Per MPI rank memory allocation (min/avg/max) = 4.828 | 4.847 | 4.867 Mbytes
Step Atoms c_ke1 c_cavg CPU
     500     1080    2.5371991    2.5796296            0
    1000     1080    7.5245622    2.8425926   0.13525229
    1500     1080    15.106609    3.0425926   0.20081235
Loop time of 0.200835 on 2 procs for 1000 steps with 1080 atoms

Performance: 86040.859 tau/day, 4979.216 timesteps/s
50.9% CPU use with 2 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.022834   | 0.037017   | 0.051199   |   7.4 | 18.43
Neigh   | 5.3229e-05 | 5.6538e-05 | 5.9847e-05 |   0.0 |  0.03
Comm    | 0.086514   | 0.097147   | 0.10778    |   3.4 | 48.37
Output  | 6.8693e-05 | 7.96e-05   | 9.0507e-05 |   0.0 |  0.04
Modify  | 0.014534   | 0.03366    | 0.052785   |  10.4 | 16.76
Other   |            | 0.03288    |            |       | 16.37

Neighbor list builds = 2
Dangerous builds = 0
Total wall time: 0:00:00
"""

# Newer LAMMPS releases pad the thermo header and add katom-step/s; a warning can appear
# between thermo rows (synthetic, shaped like 2Aug2023 output).
LOG_NEWER = """\
LAMMPS (2 Aug 2023 - Update 1)
Per MPI rank memory allocation (min/avg/max) = 4.1 | 4.1 | 4.1 Mbytes
   Step          Atoms          KinEng         c_cavg
         0        1000   0              4.5
WARNING: Lost atoms: original 1000 current 998 (src/thermo.cpp:488)
       500         998   1.25           4.25
Loop time of 0.5 on 4 procs for 500 steps with 998 atoms

Performance: 86400.000 tau/day, 1000.000 timesteps/s, 998.000 katom-step/s
99.0% CPU use with 4 MPI tasks x 1 OpenMP threads
Total wall time: 0:00:01
"""

LOG_ERROR = """\
LAMMPS (29 Sep 2021 - Update 2)
pair_style gran/nonsense 1.0e5 NULL 200.0 NULL 0.5 1
ERROR: Unrecognized pair style 'gran/nonsense' (src/force.cpp:278)
Last command: pair_style ${pstyle} 1.0e5 NULL 200.0 NULL 0.5 1
"""

# write_dump of the shipped in.kink2d (N 1000), first rows verbatim, ids shuffled on purpose
DUMP = """\
ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS ff fm pp
0.0000000000000000e+00 9.0761230325522803e+01
0.0000000000000000e+00 4.9848512199880801e+01
-5.0000000000000000e-01 5.0000000000000000e-01
ITEM: ATOMS id x y radius mass
3 2.597816403732184 17.498250000000024 0.5 1
1 0.86593880124406197 18.498150000000024 0.5 1
2 1.7318776024881222 17.998200000000026 0.5 1
"""

GEOM_LOG = (
    "LAMMPS (29 Sep 2021 - Update 2)\n"
    'print     "ROCKBOOST_GEOM natoms $(count(all)) th ${th} a ${a} xk ${xk} ..."\n'
    "ROCKBOOST_GEOM natoms 3 th 0.523598775598299 a 0.9999 xk 31.9054744472742 "
    "h0 18.4206342607565 W 90.7612303255228 H 49.8485121998808 c 15.9527372236371 "
    "L 29.4278779391243 T 25.4852898747493 nx 0.5 ny 0.866025403784439\n"
)

needs_lmp = pytest.mark.skipif(
    find_lmp() is None,
    reason="LAMMPS binary lmp not found (pip install rockboost[lammps], or set ROCKBOOST_LMP)",
)


# ------------------------------------------------------------------------ log parsing


def test_parse_real_log_runs_and_version():
    run = parse_log(LOG_NP1)
    assert run.version == "29 Sep 2021 - Update 2"
    assert [(r.nprocs, r.nsteps, r.natoms) for r in run.runs] == [(1, 1000, 1080), (1, 2000, 1080)]
    assert [r.loop_time for r in run.runs] == [0.0924316, 0.181455]
    assert run.particle_steps_per_second == pytest.approx(1080 * 2000 / 0.181455, rel=1e-12)
    assert run.runs[0].particle_steps_per_second == pytest.approx(1080 * 1000 / 0.0924316)
    assert run.last.timesteps_per_second == 11022.006
    assert run.last.cpu_percent == 99.8
    assert (run.last.mpi_tasks, run.last.omp_threads) == (1, 1)
    assert [r.neighbor_builds for r in run.runs] == [0, 2]
    assert run.last.dangerous_builds == 0
    assert run.errors == []


def test_parse_real_log_thermo_per_run():
    run = parse_log(LOG_NP1)
    first, last = run.runs
    assert list(first.thermo) == ["Step", "Atoms", "c_ke1", "c_cavg", "CPU"]
    np.testing.assert_array_equal(first.thermo["Step"], [0, 1000])
    np.testing.assert_array_equal(last.thermo["Step"], [1000, 2000, 3000])
    np.testing.assert_array_equal(run.thermo["c_ke1"], [4.1328714, 12.341455, 24.20878])
    assert run.thermo["c_cavg"][-1] == 2.7537037
    assert all(isinstance(v, np.ndarray) and v.dtype == float for v in run.thermo.values())


def test_parse_real_log_timing_breakdown():
    run = parse_log(LOG_NP1)
    pct = run.timing_percent
    assert pct == {"Pair": 59.01, "Neigh": 0.06, "Comm": 0.15, "Output": 0.12,
                   "Modify": 38.13, "Other": 2.53}
    other = run.last.timing["Other"]
    assert other.avg == 0.004597 and math.isnan(other.min) and math.isnan(other.max)
    assert run.runs[0].timing["Pair"].percent == 61.78


def test_parse_tolerates_trailing_blanks():
    padded = "\n".join(ln + "   " for ln in LOG_NP1.splitlines())
    a, b = parse_log(LOG_NP1), parse_log(padded)
    assert [r.loop_time for r in a.runs] == [r.loop_time for r in b.runs]
    assert a.timing_percent == b.timing_percent
    for k in a.thermo:
        np.testing.assert_array_equal(a.thermo[k], b.thermo[k])


def test_parse_two_rank_log():
    run = parse_log(LOG_NP2)
    assert [r.nprocs for r in run.runs] == [2, 2]
    pair = run.last.timing["Pair"]
    assert (pair.min, pair.avg, pair.max, pair.varavg, pair.percent) == (
        0.022834, 0.037017, 0.051199, 7.4, 18.43)
    assert run.last.mpi_tasks == 2
    np.testing.assert_array_equal(run.thermo["Step"], [500, 1000, 1500])
    assert run.particle_steps_per_second == pytest.approx(1080 * 1000 / 0.200835)


def test_parse_newer_format_and_warning_between_rows():
    run = parse_log(LOG_NEWER)
    assert run.version == "2 Aug 2023 - Update 1"
    np.testing.assert_array_equal(run.thermo["Atoms"], [1000, 998])
    assert run.last.timesteps_per_second == 1000.0
    assert run.last.timing == {}
    assert run.last.mpi_tasks == 4


def test_parse_error_log_has_no_runs():
    run = parse_log(LOG_ERROR)
    assert run.runs == []
    assert run.errors == ["ERROR: Unrecognized pair style 'gran/nonsense' (src/force.cpp:278)"]
    with pytest.raises(IndexError, match="no 'Loop time'"):
        _ = run.particle_steps_per_second


def test_parse_zero_step_run_gives_nan_rate():
    run = parse_log("Loop time of 2.31e-06 on 1 procs for 0 steps with 1080 atoms\n")
    assert math.isnan(run.particle_steps_per_second)
    assert run.version is None


# ------------------------------------------------------------------- dump and geometry


def test_parse_dump_columns_and_box():
    d = parse_dump(DUMP)
    assert d["id"].dtype == np.int64 and d["id"].tolist() == [3, 1, 2]
    assert d["x"][1] == 0.86593880124406197
    assert d["box"].shape == (3, 2) and d["box"][0, 1] == 90.761230325522803
    assert int(d["timestep"]) == 0


def test_parse_dump_errors():
    with pytest.raises(ValueError, match="ITEM: TIMESTEP"):
        parse_dump("hello")
    truncated = DUMP.rsplit("\n", 2)[0] + "\n"
    with pytest.raises(ValueError, match="truncated"):
        parse_dump(truncated)


def test_parse_bench_geometry():
    g = parse_bench_geometry(GEOM_LOG)
    assert g["natoms"] == 3 and g["xk"] == 31.9054744472742 and g["ny"] == 0.866025403784439
    assert g["c"] / g["nx"] == pytest.approx(g["xk"], rel=1e-14)
    with pytest.raises(ValueError, match="ROCKBOOST_GEOM"):
        parse_bench_geometry(LOG_NP1)


def test_bench_positions_from_text_sorted_by_id():
    pos, p = bench_positions_from_text(DUMP, GEOM_LOG)
    assert pos.shape == (3, 2)
    np.testing.assert_array_equal(p["ids"], [1, 2, 3])
    assert pos[0].tolist() == [0.86593880124406197, 18.498150000000024]
    assert p["radius"] == 0.5 and p["mass"] == 1.0
    assert p["incline_point"] == (31.9054744472742, 0.0)
    assert np.hypot(*p["incline_normal"]) == pytest.approx(1.0, abs=1e-15)
    assert p["slope_deg"] == pytest.approx(30.0, abs=1e-12)
    assert p["side_walls"] == (0.0, 90.7612303255228) and p["floor_y"] == 0.0
    assert p["kn"] == 1.0e5 and p["gamma_n"] == 200.0 and p["dt"] == 2.0e-4
    assert p["lammps_version"] == "29 Sep 2021 - Update 2"
    # the disks lie above the incline by at least a radius
    d = pos @ np.array(p["incline_normal"]) - p["c"]
    assert np.all(d >= 0.5 - 1e-9)


def test_bench_positions_from_text_count_mismatch():
    with pytest.raises(ValueError, match="dump has 3 atoms but the log reports 4"):
        bench_positions_from_text(DUMP, GEOM_LOG.replace("natoms 3", "natoms 4"))


def test_shipped_input_is_reference_plus_marked_additions():
    with kink2d_input() as p:
        text = p.read_text()
    for needle in ("variable  limdamp  index 0", "variable  dump     index 0",
                   "ROCKBOOST_GEOM", "limit_damping", "fix  e2d all enforce2d",
                   "fix  integ all nve/sphere disc"):
        assert needle in text
    ref = Path(__file__).resolve().parents[4] / "shared" / "bench" / "lammps" / "in.kink2d"
    if ref.is_file():  # every reference line survives (possibly inside an if/else)
        for line in ref.read_text().splitlines():
            core = line.split("#")[0].strip()
            if core:
                assert core in text, core


# ---------------------------------------------------------- running, with fake binaries

FAKE_LMP = r'''#!{python}
import os, sys
args = sys.argv[1:]
log = args[args.index("-log") + 1]
mode = os.environ.get("FAKE_LMP_MODE", "ok")
with open(log, "w") as f:
    f.write("LAMMPS (29 Sep 2021 - Update 2)\n")
    f.write("ARGS " + repr(args) + "\n")
    f.write("OMP " + os.environ.get("OMP_NUM_THREADS", "unset") + "\n")
    f.write("CWD " + os.getcwd() + "\n")
    if mode == "error":
        f.write("ERROR: Illegal pair_style command (src/GRANULAR/pair_gran_hooke_history.cpp:386)\n")
        sys.exit(1)
    if mode == "sleep":
        import time; time.sleep(30)
    f.write("Per MPI rank memory allocation (min/avg/max) = 1 | 1 | 1 Mbytes\n")
    f.write("Step Atoms\n       0       10\n     100       10\n")
    f.write("Loop time of 0.5 on 1 procs for 100 steps with 10 atoms\n")
print("fake lmp done")
'''

FAKE_MPIRUN = r'''#!{python}
import os, sys
args = sys.argv[1:]
if args == ["--version"]:
    print(os.environ.get("FAKE_MPIRUN_VERSION", "mpirun (Open MPI) 4.1.4"))
    sys.exit(0)
with open(os.environ["FAKE_MPIRUN_RECORD"], "w") as f:
    f.write(repr(args))
i = args.index("core") + 1
os.execv(args[i], args[i:])
'''


def _script(path: Path, body: str) -> str:
    path.write_text(body.replace("{python}", sys.executable))
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return str(path)


@pytest.fixture
def fake_lmp(tmp_path, monkeypatch):
    if os.name != "posix":
        pytest.skip("the fake lmp/mpirun binaries are #! scripts (POSIX only)")
    exe = _script(tmp_path / "lmp", FAKE_LMP)
    monkeypatch.setenv("ROCKBOOST_LMP", exe)
    return exe


def test_find_lmp_env_and_missing(tmp_path, monkeypatch, fake_lmp):
    assert find_lmp() == fake_lmp
    monkeypatch.setenv("ROCKBOOST_LMP", str(tmp_path / "nope"))
    assert find_lmp() is None
    monkeypatch.delenv("ROCKBOOST_LMP")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.setattr("dem.lammps.runner._scripts_dir", lambda: tmp_path / "empty")
    assert find_lmp() is None


def test_find_lmp_in_python_scripts_folder(tmp_path, monkeypatch):
    """PyPI's lmp sits in this Python's scripts folder, found also when it is not on PATH;
    the MPI launcher next to it (MPICH's, for PyPI's build) is preferred over PATH's."""
    if os.name != "posix":
        pytest.skip("the fake lmp/mpirun binaries are #! scripts (POSIX only)")
    scripts = tmp_path / "venv_bin"
    scripts.mkdir()
    exe = _script(scripts / "lmp", FAKE_LMP)
    mpi = _script(scripts / "mpiexec", FAKE_MPIRUN)
    monkeypatch.delenv("ROCKBOOST_LMP", raising=False)
    monkeypatch.delenv("ROCKBOOST_MPIRUN", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.setattr("dem.lammps.runner._scripts_dir", lambda: scripts)
    assert find_lmp() == exe
    assert find_mpirun() == mpi


def test_run_lammps_not_found_has_install_hint(tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKBOOST_LMP", str(tmp_path / "missing-lmp"))
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    with pytest.raises(LammpsNotFound, match=r"pip install rockboost\[lammps\]") as exc:
        run_lammps(inp, {})
    assert "ROCKBOOST_LMP" in str(exc.value)


def test_run_lammps_builds_command(tmp_path, fake_lmp):
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    log = tmp_path / "logs" / "run.log"
    run = run_lammps(inp, {"N": 1000, "dt": 2.0e-4, "flag": True, "pstyle": "gran/hooke",
                           "multi": ("a", 2)}, log_path=log, cwd=tmp_path)
    text = log.read_text()
    args = eval(text.split("ARGS ", 1)[1].splitlines()[0])
    assert args[:2] == ["-in", str(inp.resolve())]
    assert args[2:-4] == ["-var", "N", "1000", "-var", "dt", "0.0002", "-var", "flag", "1",
                          "-var", "pstyle", "gran/hooke", "-var", "multi", "a", "2"]
    assert args[-4:] == ["-log", str(log.resolve()), "-screen", "none"]
    assert "OMP 1" in text and f"CWD {tmp_path}" in text
    assert run.log_path == str(log.resolve()) and run.returncode == 0
    assert run.command[0] == fake_lmp and "fake lmp done" in run.output
    assert run.particle_steps_per_second == 10 * 100 / 0.5
    assert run.wall_time > 0


def test_run_lammps_temporary_log(tmp_path, fake_lmp):
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    run = run_lammps(inp)
    assert run.log_path is None and run.last.natoms == 10
    assert not Path(run.command[run.command.index("-log") + 1]).exists()


def test_run_lammps_error_reports_log_tail(tmp_path, fake_lmp, monkeypatch):
    monkeypatch.setenv("FAKE_LMP_MODE", "error")
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    with pytest.raises(LammpsError, match=r"exit 1") as exc:
        run_lammps(inp, {"N": 1})
    msg = str(exc.value)
    assert "ERROR: Illegal pair_style command" in msg and "--- log tail ---" in msg


def test_run_lammps_timeout(tmp_path, fake_lmp, monkeypatch):
    monkeypatch.setenv("FAKE_LMP_MODE", "sleep")
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    with pytest.raises(LammpsError, match="timed out after 0.5 s"):
        run_lammps(inp, timeout=0.5)


def test_run_lammps_mpirun_command(tmp_path, fake_lmp, monkeypatch):
    mpi = _script(tmp_path / "mpirun", FAKE_MPIRUN)
    record = tmp_path / "mpirun.args"
    monkeypatch.setenv("ROCKBOOST_MPIRUN", mpi)
    monkeypatch.setenv("FAKE_MPIRUN_RECORD", str(record))
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    run = run_lammps(inp, {"bal": 1}, np=2)
    args = eval(record.read_text())
    assert args[:7] == ["--allow-run-as-root", "--oversubscribe", "-np", "2", "--bind-to", "core",
                        fake_lmp]
    assert run.command[0] == mpi and run.last.nsteps == 100


def test_run_lammps_mpich_launcher_options(tmp_path, fake_lmp, monkeypatch):
    """MPICH's Hydra launcher (PyPI's mpich) rejects Open MPI's options: it gets its own."""
    mpi = _script(tmp_path / "mpiexec", FAKE_MPIRUN)
    record = tmp_path / "mpiexec.args"
    monkeypatch.setenv("ROCKBOOST_MPIRUN", mpi)
    monkeypatch.setenv("FAKE_MPIRUN_RECORD", str(record))
    monkeypatch.setenv("FAKE_MPIRUN_VERSION", "HYDRA build details:\n    Version: 5.0.2")
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    run = run_lammps(inp, {}, np=2)
    assert eval(record.read_text())[:5] == ["-n", "2", "-bind-to", "core", fake_lmp]
    assert run.last.nsteps == 100


def test_run_lammps_missing_mpirun(tmp_path, fake_lmp, monkeypatch):
    monkeypatch.setenv("ROCKBOOST_MPIRUN", str(tmp_path / "no-mpirun"))
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    with pytest.raises(LammpsNotFound, match="mpirun not found"):
        run_lammps(inp, np=2)


@pytest.mark.parametrize(
    ("variables", "np_", "match"),
    [
        ({"bad name": 1}, 1, "bad LAMMPS variable name"),
        ({"x": "two words"}, 1, "whitespace"),
        ({"x": float("nan")}, 1, "finite"),
        ({}, 0, "np must be a positive integer"),
    ],
)
def test_run_lammps_rejects_bad_arguments(tmp_path, fake_lmp, variables, np_, match):
    inp = tmp_path / "in.x"
    inp.write_text("run 0\n")
    with pytest.raises(ValueError, match=match):
        run_lammps(inp, variables, np=np_)


def test_run_lammps_missing_input(tmp_path, fake_lmp):
    with pytest.raises(FileNotFoundError, match="LAMMPS input not found"):
        run_lammps(tmp_path / "nothing.in")


# -------------------------------------------------------------------- with real LAMMPS


@pytest.mark.lammps
@needs_lmp
def test_kink2d_small_run():
    with kink2d_input() as inp:
        run = run_lammps(inp, {"N": 1000, "nsteps": 200, "nequil": 100,
                               "pstyle": "gran/hooke/history", "wstyle": "hooke/history"},
                         timeout=120)
    assert run.version and run.returncode == 0
    assert [(r.nsteps, r.natoms) for r in run.runs] == [(100, 1080), (200, 1080)]
    assert {"Pair", "Neigh", "Comm", "Modify"} <= set(run.timing_percent)
    assert run.particle_steps_per_second > 1e5


@pytest.mark.lammps
@needs_lmp
def test_shipped_input_default_matches_reference_thermo(tmp_path):
    ref = Path(__file__).resolve().parents[4] / "shared" / "bench" / "lammps" / "in.kink2d"
    if not ref.is_file():
        pytest.skip(f"reference input {ref} not present")
    v = {"N": 1000, "nsteps": 500, "nequil": 100}
    a = run_lammps(ref, v, timeout=120)
    with kink2d_input() as inp:
        b = run_lammps(inp, v, timeout=120)
    for col in ("Step", "Atoms", "c_ke1", "c_cavg"):
        np.testing.assert_array_equal(a.thermo[col], b.thermo[col])


@pytest.mark.lammps
@needs_lmp
def test_lammps_bench_positions_geometry():
    pos, p = lammps_bench_positions(1000, timeout=120)
    assert pos.shape == (1080, 2) and p["natoms"] == 1080
    assert p["xk"] == pytest.approx(p["c"] / 0.5, rel=1e-14)
    nrm = np.array(p["incline_normal"])
    assert nrm == pytest.approx([0.5, math.sqrt(3) / 2], abs=1e-14)
    # every disk clears the incline, the floor and the side walls
    assert np.all(pos @ nrm - p["c"] >= 0.5 - 1e-9)
    assert np.all(pos[:, 1] >= 0.5) and np.all(pos[:, 0] >= 0.5)
    assert np.all(pos[:, 0] <= p["xk"]) and np.all(pos[:, 0] <= p["side_walls"][1] - 0.5)
    # hex lattice with spacing a = 0.9999: nearest neighbour at a, overlap 1e-4
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() == pytest.approx(p["a"], abs=1e-9)
    assert np.all(p["radii"] == 0.5) and p["mass"] == 1.0


@pytest.mark.lammps
@needs_lmp
def test_kink2d_two_ranks_balanced():
    if runner.find_mpirun() is None:
        pytest.skip("mpirun not found (pip install mpich)")
    with kink2d_input() as inp:
        run = run_lammps(inp, {"N": 1000, "nsteps": 200, "nequil": 100, "bal": 1,
                               "pstyle": "gran/hooke/history", "wstyle": "hooke/history"},
                         np=2, timeout=120)
    assert [r.nprocs for r in run.runs] == [2, 2] and run.last.mpi_tasks == 2
    assert "Balancing" in run.log_text


@pytest.mark.lammps
@needs_lmp
def test_limdamp_variable_adds_limit_damping():
    with kink2d_input() as inp:
        run = run_lammps(inp, {"N": 1000, "nsteps": 0, "nequil": 0, "limdamp": 1}, timeout=120)
    lines = [ln for ln in run.log_text.splitlines()
             if ln.startswith(("pair_style gran", "fix  w")) and "${" not in ln]
    assert len(lines) == 4 and all("limit_damping" in ln for ln in lines), lines


@pytest.mark.lammps
@needs_lmp
def test_rockboost_bench_block_matches_lammps_particles():
    """dem.geometry.lammps_bench_block (numpy, kink at x = 0) = LAMMPS's own lattice."""
    geometry = pytest.importorskip("dem.geometry")
    if not hasattr(geometry, "lammps_bench_block"):
        pytest.skip("dem.geometry.lammps_bench_block not available")
    x, y, g = geometry.lammps_bench_block(1000)
    pos, p = lammps_bench_positions(1000, timeout=120)
    ours = np.column_stack([x, y])
    theirs = pos - [p["xk"], 0.0]
    assert ours.shape == theirs.shape
    ia = np.lexsort((ours[:, 1].round(6), ours[:, 0].round(6)))
    ib = np.lexsort((theirs[:, 1].round(6), theirs[:, 0].round(6)))
    np.testing.assert_allclose(ours[ia], theirs[ib], rtol=0, atol=1e-11)
