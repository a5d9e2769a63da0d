"""Run LAMMPS and read its log: loop times, thermo tables, timing breakdown, version.

The binary is found through the environment variable ``ROCKBOOST_LMP``, on ``PATH``
(``lmp``, ``lmp_mpi``, ``lmp_serial``) or in this Python's scripts folder.  Install it with
``pip install rockboost[lammps]`` (``lammps`` and ``mpich`` from PyPI: LAMMPS 22 Jul 2025 with
the GRANULAR, BPM and OPENMP packages, its ``lmp`` and MPICH's ``mpiexec`` in the scripts
folder) or ``apt-get install -y lammps`` (Debian's 29 Sep 2021 build: GRANULAR, no BPM,
OpenMPI).  ``mpirun`` is taken from the folder of the ``lmp`` found when one is there (an
``lmp`` linked to MPICH needs MPICH's launcher), and its options follow its flavour
(:func:`mpi_flavour`).  Parsing is pure Python and needs no LAMMPS: :func:`parse_log` reads
any log written by ``lmp -log``.

Examples
--------
>>> from dem.lammps.runner import parse_log
>>> run = parse_log('''LAMMPS (29 Sep 2021 - Update 2)
... Per MPI rank memory allocation (min/avg/max) = 11.90 | 11.90 | 11.90 Mbytes
... Step Atoms c_ke1
...        0     1080            0
...     1000     1080    4.1328714
... Loop time of 0.0924316 on 1 procs for 1000 steps with 1080 atoms
... ''')
>>> run.version, run.runs[-1].nsteps, run.thermo["c_ke1"].tolist()
('29 Sep 2021 - Update 2', 1000, [0.0, 4.1328714])
>>> f"{run.particle_steps_per_second:.4e}"
'1.1684e+07'
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import shutil
import signal
import subprocess
import sysconfig
import tempfile
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "LammpsNotFound",
    "LammpsError",
    "TimingRow",
    "RunStats",
    "LammpsRun",
    "find_lmp",
    "find_mpirun",
    "mpi_flavour",
    "mpirun_args",
    "lammps_packages",
    "run_lammps",
    "parse_log",
    "parse_dump",
    "parse_bench_geometry",
    "kink2d_input",
    "lammps_bench_positions",
    "KINK2D_LAWS",
]

INSTALL_HINT = (
    "install LAMMPS with `pip install rockboost[lammps]` (PyPI's lammps + mpich: GRANULAR and "
    "BPM) or `apt-get install -y lammps` (Debian: GRANULAR only), or point the environment "
    "variable ROCKBOOST_LMP at an lmp binary"
)

#: The contact laws, time step and neighbour settings fixed inside ``in.kink2d``
#: (pairs and walls use the same arguments; ``m_eff`` is m/2 for equal-mass pairs, m for walls).
KINK2D_LAWS: dict[str, Any] = {
    "kn": 1.0e5,
    "kt": None,  # NULL -> 2/7 kn
    "gamma_n": 200.0,
    "gamma_t": None,  # NULL -> gamma_n / 2
    "xmu": 0.5,
    "dampflag": 1,
    "dt": 2.0e-4,
    "gravity": 1.0,
    "skin": 0.1,
    "moment_of_inertia": "disc: I = m R^2 / 2 (fix nve/sphere disc)",
}


class LammpsNotFound(RuntimeError):
    """The LAMMPS binary (or ``mpirun`` for np > 1) is not available."""


class LammpsError(RuntimeError):
    """LAMMPS ran but failed (non-zero exit, an ``ERROR`` line, or a timeout)."""


# --------------------------------------------------------------------------- log model


@dataclass(frozen=True)
class TimingRow:
    """One row of LAMMPS's "MPI task timing breakdown" (seconds; percent of loop time)."""

    name: str
    min: float
    avg: float
    max: float
    varavg: float
    percent: float


@dataclass
class RunStats:
    """What the log says about one ``run`` command.

    Attributes
    ----------
    loop_time : float
        Seconds, from "Loop time of T on P procs for S steps with N atoms".
    nprocs, nsteps, natoms : int
        P, S and N of that line.
    thermo : dict of str to ndarray
        Thermo columns of this run (header name -> values per thermo line).
    timing : dict of str to TimingRow
        The timing breakdown (Pair, Neigh, Comm, Output, Modify, Other, ...), if printed.
    timesteps_per_second, cpu_percent : float or None
        From the "Performance:" and "% CPU use" lines.
    mpi_tasks, omp_threads : int or None
        From the "% CPU use with M MPI tasks x T OpenMP threads" line.
    neighbor_builds, dangerous_builds : int or None
        From "Neighbor list builds = " and "Dangerous builds = ".
    """

    loop_time: float
    nprocs: int
    nsteps: int
    natoms: int
    thermo: dict[str, np.ndarray] = field(default_factory=dict)
    timing: dict[str, TimingRow] = field(default_factory=dict)
    timesteps_per_second: float | None = None
    cpu_percent: float | None = None
    mpi_tasks: int | None = None
    omp_threads: int | None = None
    neighbor_builds: int | None = None
    dangerous_builds: int | None = None

    @property
    def particle_steps_per_second(self) -> float:
        """``natoms * nsteps / loop_time`` (NaN when the loop took no measurable time)."""
        if self.loop_time <= 0.0 or self.nsteps == 0:
            return math.nan
        return self.natoms * self.nsteps / self.loop_time

    @property
    def timing_percent(self) -> dict[str, float]:
        """Timing breakdown as ``{section: percent of the loop time}``."""
        return {k: v.percent for k, v in self.timing.items()}


@dataclass
class LammpsRun:
    """A parsed LAMMPS log, plus how it was produced when it came from :func:`run_lammps`.

    Attributes
    ----------
    runs : list of RunStats
        One entry per "Loop time" line, in order.
    version : str or None
        The version in the log's first line, e.g. ``"29 Sep 2021 - Update 2"``.
    log_text : str
        The whole log.
    command : list of str or None
        The command line that ran (None for :func:`parse_log`).
    returncode : int or None
        Exit status of the command.
    wall_time : float or None
        Wall-clock seconds of the whole command (start-up included).
    log_path : str or None
        Where the log was kept (None when it went to a temporary directory).
    output : str
        stdout and stderr of the command.
    """

    runs: list[RunStats]
    version: str | None
    log_text: str
    command: list[str] | None = None
    returncode: int | None = None
    wall_time: float | None = None
    log_path: str | None = None
    output: str = ""

    @property
    def last(self) -> RunStats:
        """The last run (``IndexError`` if the log has no "Loop time" line)."""
        if not self.runs:
            raise IndexError("the LAMMPS log contains no 'Loop time' line (no run completed)")
        return self.runs[-1]

    @property
    def particle_steps_per_second(self) -> float:
        """Particle-steps per second of the last run: ``N * S / T``."""
        return self.last.particle_steps_per_second

    @property
    def thermo(self) -> dict[str, np.ndarray]:
        """Thermo columns of the last run."""
        return self.last.thermo

    @property
    def timing_percent(self) -> dict[str, float]:
        """Timing breakdown (% of loop time) of the last run."""
        return self.last.timing_percent

    @property
    def errors(self) -> list[str]:
        """Lines of the log that start with ``ERROR``."""
        return [ln for ln in self.log_text.splitlines() if ln.startswith("ERROR")]


# ----------------------------------------------------------------------------- parsing

_VERSION = re.compile(r"^LAMMPS \((.+)\)\s*$")
_LOOP = re.compile(
    r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms"
)
_PERF = re.compile(r"^Performance:.*?([0-9.eE+-]+) timesteps/s")
_CPU = re.compile(
    r"^([0-9.]+)% CPU use with (\d+) MPI tasks x (\d+|no) OpenMP threads"
)
_NEIGH = re.compile(r"^Neighbor list builds = (\d+)")
_DANGER = re.compile(r"^Dangerous builds = (\d+)")
_MEM = ("Per MPI rank memory allocation", "Per MPI rank memory usage", "Memory usage per processor")


def _float(tok: str) -> float:
    tok = tok.strip()
    return float(tok) if tok else math.nan


def _thermo_row(line: str, ncol: int) -> list[float] | None:
    toks = line.split()
    if len(toks) != ncol:
        return None
    try:
        return [float(t) for t in toks]
    except ValueError:
        return None


def parse_log(text: str) -> LammpsRun:
    """Parse a LAMMPS log file's text.

    Reads every "Loop time of T on P procs for S steps with N atoms" line (one
    :class:`RunStats` per ``run``), the thermo table printed before it (thermo styles
    ``one``/``custom``; lines that do not fit the header, e.g. warnings, are skipped), the
    "MPI task timing breakdown" table, the "Performance", "% CPU use", "Neighbor list
    builds" and "Dangerous builds" lines that follow it, and the version in the first line.

    Parameters
    ----------
    text : str
        The log.

    Returns
    -------
    LammpsRun
        With ``command``, ``returncode`` and ``wall_time`` left None.

    Examples
    --------
    >>> log = '''LAMMPS (29 Sep 2021 - Update 2)
    ... Loop time of 0.181455 on 1 procs for 2000 steps with 1080 atoms
    ...
    ... MPI task timing breakdown:
    ... Section |  min time  |  avg time  |  max time  |%varavg| %total
    ... ---------------------------------------------------------------
    ... Pair    | 0.10707    | 0.10707    | 0.10707    |   0.0 | 59.01
    ... Other   |            | 0.004597   |            |       |  2.53
    ... '''
    >>> parse_log(log).timing_percent
    {'Pair': 59.01, 'Other': 2.53}
    """
    lines = text.splitlines()
    version: str | None = None
    runs: list[RunStats] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    expect_header = False
    in_timing = False

    def flush_thermo() -> dict[str, np.ndarray]:
        if header is None:
            return {}
        arr = np.array(rows, dtype=float).reshape(len(rows), len(header))
        return {name: arr[:, k].copy() for k, name in enumerate(header)}

    for line in lines:
        s = line.strip()
        if version is None:
            m = _VERSION.match(s)
            if m:
                version = m.group(1).strip()
                continue
        if s.startswith(_MEM):
            expect_header, header, rows, in_timing = True, None, [], False
            continue
        if expect_header:
            if not s:
                continue
            expect_header = False
            header = s.split()
            continue
        m = _LOOP.match(s)
        if m:
            runs.append(
                RunStats(
                    loop_time=float(m.group(1)),
                    nprocs=int(m.group(2)),
                    nsteps=int(m.group(3)),
                    natoms=int(m.group(4)),
                    thermo=flush_thermo(),
                )
            )
            header, rows, in_timing = None, [], False
            continue
        if header is not None:
            row = _thermo_row(s, len(header))
            if row is not None:
                rows.append(row)
            continue
        if s.split()[:1] == ["Step"] and not _is_thermo_row(s):
            header, rows = s.split(), []
            continue
        if not runs:
            continue
        cur = runs[-1]
        if s.startswith("MPI task timing breakdown"):
            in_timing = True
            continue
        if in_timing:
            if not s:
                if cur.timing:
                    in_timing = False
                continue
            if s.startswith(("Section", "---")):
                continue
            name, bar, rest = s.partition("|")
            if not bar:
                in_timing = False
            else:
                f = [_float(t) for t in rest.split("|")]
                f += [math.nan] * (5 - len(f))
                nm = name.strip()
                cur.timing[nm] = TimingRow(nm, f[0], f[1], f[2], f[3], f[4])
                continue
        if (m := _PERF.match(s)) is not None:
            cur.timesteps_per_second = float(m.group(1))
        elif (m := _CPU.match(s)) is not None:
            cur.cpu_percent = float(m.group(1))
            cur.mpi_tasks = int(m.group(2))
            cur.omp_threads = None if m.group(3) == "no" else int(m.group(3))
        elif (m := _NEIGH.match(s)) is not None:
            cur.neighbor_builds = int(m.group(1))
        elif (m := _DANGER.match(s)) is not None:
            cur.dangerous_builds = int(m.group(1))
    return LammpsRun(runs=runs, version=version, log_text=text)


def _is_thermo_row(s: str) -> bool:
    """True if a line starting with "Step" is a thermo *row* rather than a header."""
    toks = s.split()
    try:
        [float(t) for t in toks[1:]]
    except ValueError:
        return False
    return len(toks) > 1


def parse_dump(text: str) -> dict[str, np.ndarray]:
    """Read the last snapshot of a LAMMPS text dump (``dump``/``write_dump ... custom``).

    Parameters
    ----------
    text : str
        The dump file's text.

    Returns
    -------
    dict of str to ndarray
        One array per column of ``ITEM: ATOMS ...`` (integer columns ``id``, ``type``,
        ``mol`` as int64, others float64), plus ``"timestep"`` and ``"box"`` (3x2 bounds).

    Raises
    ------
    ValueError
        If the text holds no complete ``ITEM: ATOMS`` section.

    Examples
    --------
    >>> d = parse_dump('''ITEM: TIMESTEP
    ... 0
    ... ITEM: NUMBER OF ATOMS
    ... 2
    ... ITEM: BOX BOUNDS ff fm pp
    ... 0 10
    ... 0 5
    ... -0.5 0.5
    ... ITEM: ATOMS id x y radius
    ... 2 1.5 0.5 0.5
    ... 1 0.5 0.5 0.5
    ... ''')
    >>> d["id"].tolist(), d["x"].tolist()
    ([2, 1], [1.5, 0.5])
    """
    lines = text.splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ValueError("not a LAMMPS text dump: no 'ITEM: TIMESTEP' line")
    lines = lines[starts[-1]:]
    out: dict[str, np.ndarray] = {"timestep": np.array(int(lines[1].split()[0]))}
    i = 2
    natoms = None
    while i < len(lines):
        ln = lines[i]
        if ln.startswith("ITEM: NUMBER OF ATOMS"):
            natoms = int(lines[i + 1].split()[0])
            i += 2
        elif ln.startswith("ITEM: BOX BOUNDS"):
            out["box"] = np.array([[float(t) for t in lines[i + k].split()[:2]] for k in (1, 2, 3)])
            i += 4
        elif ln.startswith("ITEM: ATOMS"):
            cols = ln.split()[2:]
            if natoms is None:
                raise ValueError("dump has 'ITEM: ATOMS' before 'ITEM: NUMBER OF ATOMS'")
            body = lines[i + 1 : i + 1 + natoms]
            if len(body) != natoms:
                raise ValueError(f"dump truncated: {len(body)} of {natoms} atom lines")
            data = np.array([ln2.split() for ln2 in body], dtype=float).reshape(natoms, len(cols))
            for k, c in enumerate(cols):
                out[c] = data[:, k].astype(np.int64) if c in ("id", "type", "mol") else data[:, k]
            return out
        else:
            i += 1
    raise ValueError("dump has no complete 'ITEM: ATOMS' section")


_GEOM = re.compile(r"^ROCKBOOST_GEOM\s+(.*)$", re.M)


def parse_bench_geometry(log_text: str) -> dict[str, float]:
    """Geometry printed by the shipped ``in.kink2d`` (``ROCKBOOST_GEOM key value ...``).

    Parameters
    ----------
    log_text : str
        A log of ``in.kink2d`` from this package (the reference copy does not print it).

    Returns
    -------
    dict of str to float
        ``natoms, th (rad), a, xk, h0, W, H, c, L, T, nx, ny``.

    Raises
    ------
    ValueError
        If no ``ROCKBOOST_GEOM`` line is present.

    Examples
    --------
    >>> g = parse_bench_geometry("ROCKBOOST_GEOM natoms 1080 xk 31.9054744472742 nx 0.5")
    >>> g["natoms"], g["xk"]
    (1080.0, 31.9054744472742)
    """
    found = [m.group(1) for m in _GEOM.finditer(log_text)]
    if not found:
        raise ValueError(
            "no ROCKBOOST_GEOM line in the log: run dem/lammps/in.kink2d (the shipped copy)"
        )
    toks = found[-1].split()
    if len(toks) % 2:
        raise ValueError(f"malformed ROCKBOOST_GEOM line: {found[-1]!r}")
    return {toks[k]: float(toks[k + 1]) for k in range(0, len(toks), 2)}


# ------------------------------------------------------------------------------ running


def _executable(path: str) -> str | None:
    p = shutil.which(path)
    return p if p and os.access(p, os.X_OK) else None


def _scripts_dir() -> Path:
    """This Python's scripts folder (where ``pip install lammps mpich`` puts ``lmp``)."""
    return Path(sysconfig.get_path("scripts"))


def find_lmp() -> str | None:
    """Path of the LAMMPS binary, or None.

    ``ROCKBOOST_LMP`` (a path or a command name) wins when set; otherwise the first of
    ``lmp``, ``lmp_mpi``, ``lmp_serial`` on ``PATH``, then ``lmp`` in this Python's scripts
    folder (PyPI's ``lammps`` package, found also when that folder is not on ``PATH``).

    Returns
    -------
    str or None
        An executable path, or None when LAMMPS is not available (or ``ROCKBOOST_LMP``
        names nothing executable).

    Examples
    --------
    >>> p = find_lmp()
    >>> p is None or isinstance(p, str)
    True
    """
    env = os.environ.get("ROCKBOOST_LMP")
    if env:
        return _executable(env)
    for name in ("lmp", "lmp_mpi", "lmp_serial"):
        p = _executable(name)
        if p:
            return p
    return _executable(str(_scripts_dir() / "lmp"))


def find_mpirun(lmp: str | None = None) -> str | None:
    """Path of the MPI launcher, or None.

    ``ROCKBOOST_MPIRUN`` wins when set; otherwise ``mpiexec``/``mpirun`` in the folder of
    the LAMMPS binary (``lmp``, default :func:`find_lmp`, with links resolved as far as a
    folder holding a launcher) — the launcher of the MPI that binary was built with — and
    else ``mpirun``/``mpiexec`` on ``PATH``.

    Examples
    --------
    >>> p = find_mpirun()
    >>> p is None or isinstance(p, str)
    True
    """
    env = os.environ.get("ROCKBOOST_MPIRUN")
    if env:
        return _executable(env)
    exe = lmp or find_lmp()
    if exe:
        for folder in dict.fromkeys((Path(exe).parent, Path(exe).resolve().parent)):
            for name in ("mpiexec", "mpirun"):
                p = _executable(str(folder / name))
                if p:
                    return p
    return _executable("mpirun") or _executable("mpiexec")


@functools.lru_cache(maxsize=8)
def mpi_flavour(mpirun: str) -> str:
    """``"openmpi"``, ``"mpich"`` (Hydra, also Intel MPI) or ``"unknown"``, from
    ``mpirun --version``.

    Examples
    --------
    >>> mpi_flavour("/nonexistent/mpirun")
    'unknown'
    """
    try:
        out = subprocess.run([mpirun, "--version"], capture_output=True, text=True,
                             timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    text = (out.stdout + out.stderr).lower()
    if "open mpi" in text or "open-mpi" in text or "openrte" in text:
        return "openmpi"
    if "hydra" in text or "mpich" in text or "intel(r) mpi" in text:
        return "mpich"
    return "unknown"


def mpirun_args(mpirun: str, np: int) -> list[str]:
    """The launcher's command prefix for ``np`` ranks, one rank per core.

    Open MPI: ``--allow-run-as-root --oversubscribe -np N --bind-to core``; MPICH (Hydra):
    ``-n N -bind-to core``; another launcher: ``-np N``.

    Examples
    --------
    >>> mpirun_args("/nonexistent/mpirun", 2)
    ['/nonexistent/mpirun', '-np', '2']
    """
    flavour = mpi_flavour(mpirun)
    if flavour == "openmpi":
        return [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(int(np)),
                "--bind-to", "core"]
    if flavour == "mpich":
        return [mpirun, "-n", str(int(np)), "-bind-to", "core"]
    return [mpirun, "-np", str(int(np))]


@functools.lru_cache(maxsize=8)
def lammps_packages(lmp: str) -> tuple[str, str | None]:
    """The installed packages and the version of a LAMMPS binary, from ``lmp -h``.

    Returns
    -------
    (str, str or None)
        The "Installed packages" list as one space-separated string, and the version
        (e.g. ``"22 Jul 2025 - Update 4"``), None where ``lmp -h`` printed none.

    Examples
    --------
    >>> lammps_packages("/nonexistent/lmp")
    ('', None)
    """
    try:
        out = subprocess.run([lmp, "-h"], capture_output=True, text=True, timeout=60,
                             check=False, env=dict(os.environ, OMP_NUM_THREADS="1"))
    except (OSError, subprocess.SubprocessError):
        return "", None
    text = out.stdout
    m = re.search(r"Molecular Massively Parallel Simulator - (.+)", text)
    version = m.group(1).strip() if m else None
    pk = re.search(r"Installed packages:\s*\n(.*?)(?:\n\s*\n|\Z)", text, re.S)
    return (" ".join(pk.group(1).split()) if pk else ""), version


_VARNAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _var_value(name: str, v: Any) -> list[str]:
    vals = list(v) if isinstance(v, (list, tuple)) else [v]
    if not vals:
        raise ValueError(f"variable {name!r} has no value")
    out = []
    for x in vals:
        if isinstance(x, bool):
            s = "1" if x else "0"
        elif isinstance(x, (int, np.integer)):
            s = str(int(x))
        elif isinstance(x, (float, np.floating)):
            if not math.isfinite(float(x)):
                raise ValueError(f"variable {name!r} must be finite, got {x!r}")
            s = repr(float(x))
        else:
            s = str(x)
        if not s or any(c.isspace() for c in s):
            raise ValueError(
                f"variable {name!r}: value {s!r} is empty or contains whitespace "
                "(LAMMPS splits -var values on whitespace)"
            )
        out.append(s)
    return out


def _tail(text: str, n: int = 30) -> str:
    return "\n".join(text.splitlines()[-n:])


def run_lammps(
    input_path: str | os.PathLike[str],
    variables: Mapping[str, Any] | None = None,
    *,
    np: int = 1,
    log_path: str | os.PathLike[str] | None = None,
    cwd: str | os.PathLike[str] | None = None,
    timeout: float | None = None,
    lmp: str | None = None,
) -> LammpsRun:
    """Run ``lmp -in INPUT -var k v ... -log LOG -screen none`` and parse its log.

    With ``np > 1`` the command runs under :func:`find_mpirun`'s launcher with
    :func:`mpirun_args` (one rank per core).  ``OMP_NUM_THREADS=1`` is set.

    Parameters
    ----------
    input_path : path
        LAMMPS input script.
    variables : mapping, optional
        ``-var`` values (index variables): numbers, strings without whitespace, booleans
        (written 1/0) or sequences of those (several values).
    np : int, optional
        Number of MPI ranks (default 1: no mpirun).
    log_path : path, optional
        Where LAMMPS writes its log; by default a temporary file, deleted after parsing.
    cwd : path, optional
        Working directory of the run (relative paths in the input resolve there).
    timeout : float, optional
        Seconds before the run (and its process group) is killed and LammpsError raised.
    lmp : str, optional
        LAMMPS binary (default :func:`find_lmp`).

    Returns
    -------
    LammpsRun
        The parsed log with ``command``, ``returncode``, ``wall_time`` and ``output``.

    Raises
    ------
    LammpsNotFound
        If ``lmp`` (or ``mpirun`` for np > 1) is not found; the message says how to install.
    LammpsError
        If LAMMPS exits non-zero, logs an ``ERROR``, or times out; the message carries the
        tail of the log and of the output.
    ValueError
        For a bad variable name or value, or ``np < 1``.

    Examples
    --------
    >>> with kink2d_input() as inp:  # doctest: +SKIP
    ...     r = run_lammps(inp, {"N": 1000, "nsteps": 1000, "nequil": 100})
    >>> r.last.natoms  # doctest: +SKIP
    1080
    """
    if int(np) != np or np < 1:
        raise ValueError(f"np must be a positive integer, got {np!r}")
    exe = lmp or find_lmp()
    if exe is None:
        env = os.environ.get("ROCKBOOST_LMP")
        extra = f" (ROCKBOOST_LMP={env!r} is not an executable)" if env else ""
        raise LammpsNotFound(f"LAMMPS binary not found{extra}: {INSTALL_HINT}")
    inp = Path(input_path).resolve()
    if not inp.is_file():
        raise FileNotFoundError(f"LAMMPS input not found: {inp}")
    args: list[str] = [exe, "-in", str(inp)]
    for name, value in (variables or {}).items():
        if not _VARNAME.match(str(name)):
            raise ValueError(f"bad LAMMPS variable name {name!r}")
        args += ["-var", str(name), *_var_value(str(name), value)]
    if np > 1:
        mpi = find_mpirun(exe)
        if mpi is None:
            raise LammpsNotFound(
                f"mpirun not found (needed for np={np}): `pip install mpich` (with PyPI's "
                "lammps) or `apt-get install -y openmpi-bin` (with Debian's lammps), or set "
                "ROCKBOOST_MPIRUN"
            )
        args = [*mpirun_args(mpi, int(np)), *args]
    env = dict(os.environ, OMP_NUM_THREADS="1")

    with contextlib.ExitStack() as stack:
        if log_path is None:
            tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="rockboost_lmp_"))
            log = Path(tmp) / "log.lammps"
        else:
            log = Path(log_path).resolve()
            log.parent.mkdir(parents=True, exist_ok=True)
        cmd = [*args, "-log", str(log), "-screen", "none"]
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True, start_new_session=True,
        )
        try:
            output, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
            text = log.read_text(errors="replace") if log.exists() else ""
            raise LammpsError(
                f"LAMMPS timed out after {timeout} s: {' '.join(cmd)}\n"
                f"--- log tail ---\n{_tail(text)}"
            ) from None
        wall = time.perf_counter() - t0
        text = log.read_text(errors="replace") if log.exists() else ""
    run = parse_log(text)
    run.command, run.returncode, run.wall_time, run.output = cmd, proc.returncode, wall, output
    run.log_path = None if log_path is None else str(log)
    if proc.returncode != 0 or run.errors:
        errs = "\n".join(run.errors) or "(no ERROR line in the log)"
        raise LammpsError(
            f"LAMMPS failed (exit {proc.returncode}): {' '.join(cmd)}\n{errs}\n"
            f"--- log tail ---\n{_tail(text)}\n--- output tail ---\n{_tail(output, 15)}"
        )
    return run


@contextlib.contextmanager
def kink2d_input() -> Iterator[Path]:
    """Path of the shipped ``in.kink2d`` (package data of ``dem.lammps``), as a context.

    The copy equals ``../shared/bench/lammps/in.kink2d`` with three inactive-by-default
    additions: ``-var limdamp 1`` (append ``limit_damping`` to the pair style and the
    three walls), ``-var dump 1 -var dumpfile PATH`` (``write_dump id x y radius mass``
    after ``create_atoms``) and a ``ROCKBOOST_GEOM`` print of the geometry.

    Examples
    --------
    >>> with kink2d_input() as p:
    ...     "pair_style" in p.read_text()
    True
    """
    ref = resources.files("dem.lammps").joinpath("in.kink2d")
    with resources.as_file(ref) as p:
        yield Path(p)


def lammps_bench_positions(
    n_particles: int, *, lmp: str | None = None, timeout: float | None = 300.0
) -> tuple[np.ndarray, dict[str, Any]]:
    """Initial particles and geometry of LAMMPS's ``in.kink2d`` for a target count N.

    Runs ``in.kink2d`` with 0 steps and ``-var dump 1``; LAMMPS builds the rotated hex
    lattice block itself, so the positions are exactly LAMMPS's (dumped with %.17g).

    Parameters
    ----------
    n_particles : int
        Target N (``-var N``); the actual count (e.g. 1080 for 1000) is ``len(pos)``.
    lmp : str, optional
        LAMMPS binary (default :func:`find_lmp`).
    timeout : float, optional
        Seconds.

    Returns
    -------
    pos : ndarray, shape (n, 2)
        Disk centres sorted by LAMMPS atom id.
    params : dict
        ``natoms``; ``radius``, ``mass`` (floats: all disks are equal; the arrays are in
        ``radii``/``masses``); geometry ``xk`` (x of the kink, where the incline meets the
        floor), ``h0`` (incline height at x = 0), ``W``, ``H`` (box), ``th`` (slope angle,
        rad), ``slope_deg``, ``c`` (incline line ``nx x + ny y = c``), ``L``, ``T`` (block
        width and perpendicular thickness), ``a`` (lattice spacing); walls:
        ``incline_point`` ``(xk, 0)`` and ``incline_normal`` ``(nx, ny)`` (unit, pointing
        into the domain: (sin 30°, cos 30°)), ``floor_y = 0``, ``side_walls = (0, W)``;
        the laws and time step of :data:`KINK2D_LAWS`; ``lammps_version``.

    Raises
    ------
    LammpsNotFound, LammpsError
        As :func:`run_lammps`.

    Examples
    --------
    >>> pos, p = lammps_bench_positions(1000)  # doctest: +SKIP
    >>> pos.shape, p["xk"]  # doctest: +SKIP
    ((1080, 2), 31.9054744472742)
    """
    n = int(n_particles)
    if n < 1:
        raise ValueError(f"n_particles must be >= 1, got {n_particles!r}")
    with tempfile.TemporaryDirectory(prefix="rockboost_kink2d_") as tmp, kink2d_input() as inp:
        dump = Path(tmp) / "positions.dump"
        run = run_lammps(
            inp,
            {"N": n, "nsteps": 0, "nequil": 0, "dump": 1, "dumpfile": str(dump)},
            cwd=tmp, timeout=timeout, lmp=lmp,
        )
        dump_text = dump.read_text()
    return bench_positions_from_text(dump_text, run.log_text)


def bench_positions_from_text(
    dump_text: str, log_text: str
) -> tuple[np.ndarray, dict[str, Any]]:
    """The parsing half of :func:`lammps_bench_positions` (no LAMMPS needed).

    Parameters
    ----------
    dump_text : str
        The ``write_dump`` file (columns id x y radius mass).
    log_text : str
        The log with the ``ROCKBOOST_GEOM`` line.

    Returns
    -------
    pos : ndarray, shape (n, 2)
    params : dict
        As :func:`lammps_bench_positions`.

    Raises
    ------
    ValueError
        If the dump and the log disagree on the atom count, or either is malformed.

    Examples
    --------
    >>> dump = '''ITEM: TIMESTEP
    ... 0
    ... ITEM: NUMBER OF ATOMS
    ... 1
    ... ITEM: BOX BOUNDS ff fm pp
    ... 0 90
    ... 0 50
    ... -0.5 0.5
    ... ITEM: ATOMS id x y radius mass
    ... 1 0.86593880124406197 18.498150000000024 0.5 1
    ... '''
    >>> log = "ROCKBOOST_GEOM natoms 1 th 0.523598775598299 xk 31.9 nx 0.5 ny 0.866025403784439"
    >>> pos, p = bench_positions_from_text(dump, log)
    >>> pos.tolist(), p["radius"], round(p["slope_deg"], 9)
    ([[0.865938801244062, 18.498150000000024]], 0.5, 30.0)
    """
    d = parse_dump(dump_text)
    geom = parse_bench_geometry(log_text)
    order = np.argsort(d["id"], kind="stable")
    pos = np.column_stack([d["x"][order], d["y"][order]])
    n = pos.shape[0]
    if "natoms" in geom and int(geom["natoms"]) != n:
        raise ValueError(f"dump has {n} atoms but the log reports {int(geom['natoms'])}")
    params: dict[str, Any] = dict(geom)
    params["natoms"] = n
    params["ids"] = d["id"][order]
    for col, key, arr_key in (("radius", "radius", "radii"), ("mass", "mass", "masses")):
        if col in d:
            vals = d[col][order]
            params[arr_key] = vals
            params[key] = float(vals[0]) if np.all(vals == vals[0]) else None
    if "th" in geom:
        params["slope_deg"] = math.degrees(geom["th"])
    if "nx" in geom and "ny" in geom:
        nrm = math.hypot(geom["nx"], geom["ny"])
        params["incline_normal"] = (geom["nx"] / nrm, geom["ny"] / nrm)
    if "xk" in geom:
        params["incline_point"] = (geom["xk"], 0.0)
    params["floor_y"] = 0.0
    if "W" in geom:
        params["side_walls"] = (0.0, geom["W"])
    params["box"] = d.get("box")
    params.update({k: v for k, v in KINK2D_LAWS.items()})
    params["lammps_version"] = parse_log(log_text).version
    return pos, params
