"""volvis-edu: the reference library of an open course on volume visualization.

NumPy in, NumPy out; hot loops in Numba. See the README's API tour.
"""

from .fields import Volume, gradient, trilinear

__all__ = ["Volume", "gradient", "trilinear"]
__version__ = "0.1.0"
