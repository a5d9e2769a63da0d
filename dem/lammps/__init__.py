"""LAMMPS cross-check tools for rockboost's DEM: run LAMMPS, read its logs, convert laws.

``dem.lammps.runner`` finds and runs the ``lmp`` binary (``pip install rockboost[lammps]``,
or Debian's ``apt-get install -y lammps``) and parses its logs without needing it;
``dem.lammps.laws`` converts rockboost's contact parameters (stiffness, restitution,
friction) to LAMMPS ``gran/hooke``, ``gran/hooke/history``, ``fix wall/gran`` and ``pair_style
granular`` conventions; ``dem.lammps.export`` writes a scene as LAMMPS input (bonded scenes
through the BPM package, ``dem.lammps.bpm``); ``dem.lammps.compare`` and
``dem.lammps.ensemble`` run both codes and compare them.
``in.kink2d`` (package data) is the LAMMPS reference benchmark scene.

Examples
--------
>>> from dem.lammps import gamma_n_from_restitution, parse_log
>>> round(gamma_n_from_restitution(0.5, 1.0e5, 1.0), 3)
136.265
"""

from dem.lammps.laws import (
    contact_time,
    damping_ratio_for_clamped_restitution,
    damping_ratio_from_restitution,
    effective_mass,
    gamma_n_from_restitution,
    gran_hooke_args,
    granular_hooke_pair_coeff,
    restitution_from_damping_ratio,
    restitution_from_gamma_n,
    restitution_with_clamp,
)
from dem.lammps.runner import (
    LammpsError,
    LammpsNotFound,
    LammpsRun,
    RunStats,
    find_lmp,
    kink2d_input,
    lammps_bench_positions,
    parse_log,
    run_lammps,
)

__all__ = [
    "contact_time",
    "damping_ratio_for_clamped_restitution",
    "damping_ratio_from_restitution",
    "effective_mass",
    "gamma_n_from_restitution",
    "gran_hooke_args",
    "granular_hooke_pair_coeff",
    "restitution_from_damping_ratio",
    "restitution_from_gamma_n",
    "restitution_with_clamp",
    "LammpsError",
    "LammpsNotFound",
    "LammpsRun",
    "RunStats",
    "find_lmp",
    "kink2d_input",
    "lammps_bench_positions",
    "parse_log",
    "run_lammps",
]
