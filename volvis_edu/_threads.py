"""How many threads a kernel call gets: one for small inputs.

Starting a ``parallel=True`` region costs more than the work on small grids (milliseconds when
the machine is busy, e.g. with the OpenMP threading layer), so the extractors run those on one
thread. The result never depends on the thread count.
"""

from __future__ import annotations

from contextlib import contextmanager

import numba

PARALLEL_FROM = 1 << 18  # samples


@contextmanager
def serial_below(n_samples: int, threshold: int = PARALLEL_FROM):
    """Run the enclosed kernel calls on one thread when ``n_samples < threshold``."""
    if n_samples >= threshold:
        yield
        return
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)
