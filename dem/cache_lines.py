"""Cache-line layout of the arrays that the parallel kernels' threads share.

Two threads that write to the same 64-byte cache line, even to different elements of it,
make the line travel between their cores on every write ("false sharing"). The parallel
kernels give each thread a contiguous range of disks, so the per-disk arrays are shared
only at the ranges' ends; this module makes those ends fall on line boundaries:

* :func:`line_aligned` copies an array into memory that starts on a cache line (NumPy
  aligns array data to 16 bytes only), and
* :data:`LINE_ITEMS`, the number of float64 / int64 items in a line, to which
  :func:`dem.neighbours.split_cost` rounds the chunk boundaries.

Measured on bench_kink, N = 1,116, 2 threads (``docs/scaling.md``).
"""

from __future__ import annotations

import numpy as np

#: bytes in a cache line (x86-64, AArch64)
LINE_BYTES = 64
#: 8-byte items (float64, int64) per cache line
LINE_ITEMS = LINE_BYTES // 8


def line_aligned(a: np.ndarray) -> np.ndarray:
    """A C-contiguous copy of ``a`` whose data starts on a ``LINE_BYTES`` boundary.

    Parameters
    ----------
    a : ndarray
        Any array.

    Returns
    -------
    ndarray
        Same shape, dtype and values as ``a``; ``out.ctypes.data % LINE_BYTES == 0``.
        An array already aligned and C-contiguous is copied all the same (the caller
        owns the result).

    Examples
    --------
    >>> b = line_aligned(np.arange(5.0))
    >>> b.ctypes.data % LINE_BYTES, b.tolist()
    (0, [0.0, 1.0, 2.0, 3.0, 4.0])
    """
    a = np.asarray(a)
    raw = np.empty(a.nbytes + LINE_BYTES, dtype=np.uint8)
    off = (-raw.ctypes.data) % LINE_BYTES
    out = raw[off:off + a.nbytes].view(a.dtype).reshape(a.shape)
    out[...] = a
    return out
