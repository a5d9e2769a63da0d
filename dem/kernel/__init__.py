"""Assemble one step function specialised to exactly the effects of a scene.

The generated source is written to a file under the kernel cache directory (default
``~/.cache/rockboost/kernels``, override with ``ROCKBOOST_KERNEL_CACHE``) named by the
hash of its text, imported as a module and compiled by Numba with ``cache=True``: a
second run of a scene with the same effects neither regenerates nor recompiles.

Composition happens at code-generation time, not at run time: an effect that a scene
does not name contributes no source line, so it costs nothing in the hot loop.

Local names available to effect fragments
-----------------------------------------
Per particle ``i``: ``x, y, vx, vy, w`` (position m, velocity m/s, angular velocity
rad/s), ``fx, fy, tq`` (force N, torque N m being accumulated), ``r, m`` (radius m,
mass kg), ``inv_m, inv_I``, ``pf`` (per-particle scratch fields, columns named by the
effects, e.g. ``pf[i, PF_sigma]``), ``acc`` (run accumulators, e.g. ``acc[ACC_e_damp]``),
``t`` (time at the end of the step, s), ``dt``, ``step`` (global step index).

Pair slot (inside ``if dsq < rs * rs``, the disks overlap): ``i, j, k`` (list entry), ``nx, ny`` (unit
normal from j to i), ``tx, ty`` (tangent, ``(-ny, nx)``), ``delta`` (overlap, m),
``ddot`` (overlap rate, m/s), ``vt`` (tangential relative velocity of i w.r.t. j at
the contact, m/s, only if an effect declares it needs it), ``meff`` (kg), ``fn`` (normal
force on i along n, set by the contact effect), ``ft`` (tangential force on i along
t, set by the friction effect), ``nl_xi[k, H_xi]`` (tangential spring history, m)
and ``nl_xi[k, H_fd]`` (the previous step's dashpot force, N).

Terrain slot (inside ``if touch``, the contact of
:func:`dem.terrain_geometry.wall_contact`): ``i, s`` (segment), ``kk`` (wall-list
entry), ``nx, ny`` (unit normal from the terrain to the particle), ``tx, ty``,
``delta``, ``ddot``, ``vt``, ``fn``, ``ft``, ``wl_xi[kk, HW_*]``, ``seg[s, SEG_*]``
(segment geometry and material), ``tux, tuy, tvx, tvy`` (terrain displacement and
velocity, zero unless a terrain-motion effect is present); in the ``wall_apart`` slot
(no contact) ``dx, dy, dsq``, the offset from the segment's nearest point to the centre.

Modules
-------
:mod:`~dem.kernel.layout`
    the integer names the generated source and the engine share (one table);
:mod:`~dem.kernel.signature`
    the arguments of the generated functions, declared once;
:mod:`~dem.kernel.snippets`
    fixed source: neighbour-list checks and rebuilds, kick and drift, reductions;
:mod:`~dem.kernel.loops`
    the loops the effects fill (per-disk and terrain forces, pairs, elastic energy);
:mod:`~dem.kernel.passes`
    the named rewrites that make the threaded kernels from the serial loops;
:mod:`~dem.kernel.team`
    the spin-barrier team kernel;
:mod:`~dem.kernel.generate`
    the kernel module's source;
:mod:`~dem.kernel.cache`
    the on-disk cache of generated modules (:func:`build_kernel`).
"""

from dem.kernel.cache import build_kernel
from dem.kernel.generate import generate_source
from dem.kernel.layout import (
    CTL_FAILED,
    CTL_IT,
    CTL_REBUILD,
    CTL_SIZE,
    MOTION_COLUMNS,
    ST_CODE,
    ST_FIRST_FLOOR_STEP,
    ST_PART,
    ST_REBUILDS,
    ST_STEP,
    ST_STEPS_DONE,
    ST_WALL_REBUILDS,
    STATUS_NAN,
    STATUS_OK,
    STATUS_OVERLAP,
    KernelLayout,
    layout_for,
    uses_pair_list,
)

__all__ = [
    "CTL_FAILED", "CTL_IT", "CTL_REBUILD", "CTL_SIZE", "MOTION_COLUMNS", "ST_CODE",
    "ST_FIRST_FLOOR_STEP", "ST_PART", "ST_REBUILDS", "ST_STEP", "ST_STEPS_DONE",
    "ST_WALL_REBUILDS", "STATUS_NAN", "STATUS_OK", "STATUS_OVERLAP", "KernelLayout",
    "build_kernel", "generate_source", "layout_for", "uses_pair_list",
]
