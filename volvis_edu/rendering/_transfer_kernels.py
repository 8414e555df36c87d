"""Numba kernels behind :mod:`volvis_edu.rendering.transfer`: reading a transfer function's lookup table.

The one table lookup of the package. ``table_position`` finds where a value falls between the
entries of a table (the ray caster's kernels call it at every sample, for the colour and opacity
table and for the gradient-opacity table); ``lookup_kernel`` applies it to many values at once
and blends the two entries around each, which is what :meth:`TransferFunction.lookup` (and so
the NumPy ray caster, MIP's classification and the object-order renderers) runs.
"""

import math

from numba import njit

from .._fields_kernels import FMA


@njit(cache=True, fastmath=FMA)
def table_position(value, lo, scale, n):
    """Entry ``index`` and fraction ``frac`` of ``value`` in a lookup table of ``n`` entries from ``lo``.

    Entry ``e`` holds the function at ``lo + e / scale``; the value lies ``frac`` of the way from
    entry ``index`` to entry ``index + 1``. Values beyond the ends (infinities too) get the end
    entries.
    """
    p = min(max((value - lo) * scale, 0.0), n - 1.0)  # beyond the ends: the end entries
    # max(.., 0) changes nothing (p >= 0) but tells the compiler: no wrap-around test on reads
    index = max(min(int(p), n - 2), 0)
    return index, p - index


@njit(cache=True, fastmath=FMA)
def lookup_kernel(table, values, lo, scale, out):
    """``out[v]``: row ``table_position(values[v])`` of ``table`` (n, c) blended linearly with the next.

    A NaN value has no place in the table: its row of ``out`` is NaN.
    """
    n, channels = table.shape
    for v in range(values.shape[0]):
        value = values[v]
        if math.isnan(value):
            for c in range(channels):
                out[v, c] = math.nan
            continue
        index, frac = table_position(value, lo, scale, n)
        for c in range(channels):
            out[v, c] = table[index, c] * (1.0 - frac) + table[index + 1, c] * frac
