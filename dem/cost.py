"""What a run of a scene costs: particle-steps and the wall time they take on one core.

The wall time is particle-steps divided by a measured serial rate (docs/performance.md,
"Current state"): :data:`GRANULAR_PARTICLE_STEPS_PER_S` for scenes without bonds (the
``bench_kink`` benchmark at N ≈ 1e5 on one idle core, the slowest of its serial figures) and
:data:`BONDED_PARTICLE_STEPS_PER_S` for scenes with the ``bonds`` effect (the bonded S2
study scene on one idle core).  It is an estimate: small scenes, a busy machine and the
stress proxy run slower, and a first run adds the Numba compilation of its kernel.

Examples
--------
>>> import dem
>>> scene = dem.load_scene("free_fall")
>>> particle_steps(scene)
500
>>> wall_text(scene)
'< 1 s on one core (at 2e+07 particle-steps/s, granular kernel)'
"""

from __future__ import annotations

from typing import Any

__all__ = ["BONDED_PARTICLE_STEPS_PER_S", "GRANULAR_PARTICLE_STEPS_PER_S", "particle_steps",
           "particle_steps_per_s", "wall_seconds", "wall_text"]

#: Serial particle-steps/s of the granular kernel (no bonds): ``bench_kink``, N = 100,890,
#: one idle core (docs/performance.md).
GRANULAR_PARTICLE_STEPS_PER_S = 2.0e7
#: Serial particle-steps/s of the bonded kernel: the S2 study scene (21,345 disks, 46,259
#: bonds), one idle core (docs/performance.md).
BONDED_PARTICLE_STEPS_PER_S = 1.2e7


def particle_steps(scene: Any) -> int:
    """Particles × time steps of a run of ``scene`` (its :attr:`n_steps`, at least one disk).

    Examples
    --------
    >>> import dem
    >>> particle_steps(dem.load_scene("impact_normal")) > 0
    True
    """
    return int(scene.n_steps) * max(int(scene.n_particles), 1)


def particle_steps_per_s(scene: Any) -> float:
    """The serial rate used for ``scene``: bonded if it declares the ``bonds`` effect.

    Examples
    --------
    >>> import dem
    >>> particle_steps_per_s(dem.load_scene("two_clasts")) == BONDED_PARTICLE_STEPS_PER_S
    True
    """
    return BONDED_PARTICLE_STEPS_PER_S if "bonds" in scene.effects else GRANULAR_PARTICLE_STEPS_PER_S


def wall_seconds(scene: Any) -> float:
    """Expected wall time (s) of a serial run of ``scene`` on one idle core, compilation
    excluded.

    Examples
    --------
    >>> import dem
    >>> wall_seconds(dem.load_scene("free_fall"))
    2.5e-05
    """
    return particle_steps(scene) / particle_steps_per_s(scene)


def _duration(seconds: float) -> str:
    if seconds < 0.5:
        return "< 1 s"
    if seconds < 90.0:
        return f"≈ {seconds:.0f} s"
    if seconds < 5400.0:
        return f"≈ {seconds / 60.0:.2g} min"
    return f"≈ {seconds / 3600.0:.3g} h"


def wall_text(scene: Any) -> str:
    """``"≈ X min on one core (at Y particle-steps/s, <kernel> kernel)"`` for ``scene``
    (``s``, ``min`` or ``h`` as fits; ``< 1 s`` for a tiny run).

    Examples
    --------
    >>> import dem
    >>> wall_text(dem.load_scene("two_clasts")).endswith("bonded kernel)")
    True
    """
    rate = particle_steps_per_s(scene)
    kind = "bonded" if rate == BONDED_PARTICLE_STEPS_PER_S else "granular"
    return (f"{_duration(wall_seconds(scene))} on one core "
            f"(at {rate:.2g} particle-steps/s, {kind} kernel)")
