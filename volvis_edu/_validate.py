"""The one shared validator: every public function checks its arguments here.

Each helper returns a clean NumPy value or raises ``TypeError``/``ValueError`` whose message
starts with the argument's name, so a student or a practitioner sees *which* input was wrong
and what was expected instead of a Numba typing error from deep inside a kernel.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

__all__ = [
    "as_choice",
    "as_field",
    "as_finite_scalar",
    "as_iso_values",
    "as_points",
    "as_positive_int",
    "as_positive_vector",
    "as_vector",
]


def _describe(value) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of dtype {value.dtype} and shape {value.shape}"
    return f"{type(value).__name__}"


def as_field(
    data,
    name: str = "data",
    *,
    ndim: int | Sequence[int] = (2, 3),
    min_size: int = 2,
    allow_nonfinite: bool = False,
) -> np.ndarray:
    """Return ``data`` as a real numeric C-contiguous array sampled on a grid.

    Integers and floats keep their dtype (a 512^3 int16 CT volume must not become 1 GB of
    float64); booleans become ``uint8`` so masks can be contoured at 0.5.
    """
    if hasattr(data, "data") and hasattr(data, "spacing") and not isinstance(data, np.ndarray):
        data = data.data  # a Volume handed where an array was expected: use its samples
    try:
        arr = np.asarray(data)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"{name} must be array-like with numeric values, got {_describe(data)}") from exc
    if arr.dtype == bool:
        arr = arr.astype(np.uint8)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must hold real numbers (int or float), got dtype {arr.dtype}")
    allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
    if arr.ndim not in allowed:
        want = " or ".join(f"{d}D" for d in allowed)
        raise ValueError(f"{name} must be a {want} array, got {arr.ndim}D with shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty (shape {arr.shape}); it needs at least one cell")
    if min(arr.shape) < min_size:
        raise ValueError(
            f"{name} needs at least {min_size} samples along every axis to form a cell, got shape {arr.shape}"
        )
    if arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    if not allow_nonfinite and arr.dtype.kind == "f" and not np.isfinite(arr).all():
        bad = int(np.size(arr) - np.count_nonzero(np.isfinite(arr)))
        raise ValueError(f"{name} contains {bad} non-finite value(s) (NaN or inf)")
    return np.ascontiguousarray(arr)


def as_vector(value, ndim: int, name: str, *, default: float | None = None) -> np.ndarray:
    """A length-``ndim`` float64 vector; a scalar is broadcast to every axis."""
    if value is None:
        if default is None:
            raise TypeError(f"{name} is required")
        value = default
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        vec = np.full(ndim, float(value))
    else:
        try:
            vec = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{name} must be a number or a sequence of {ndim} numbers") from exc
        if vec.shape != (ndim,):
            raise ValueError(f"{name} must have {ndim} components (one per axis), got shape {vec.shape}")
    if not np.isfinite(vec).all():
        raise ValueError(f"{name} must be finite, got {tuple(vec)}")
    return vec


def as_positive_vector(value, ndim: int, name: str, *, default: float | None = None) -> np.ndarray:
    vec = as_vector(value, ndim, name, default=default)
    if (vec <= 0).any():
        raise ValueError(f"{name} must be > 0 along every axis, got {tuple(float(v) for v in vec)}")
    return vec


def as_points(points, dim: int, name: str = "points") -> tuple[np.ndarray, tuple[int, ...]]:
    """Points of shape ``(..., dim)`` as a C-contiguous ``(n, dim)`` float64 array.

    Returns the flat array and the leading shape, so results can be given back in the shape
    the caller used (a single point gives a scalar).
    """
    try:
        arr = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of shape (n, {dim}) of numbers") from exc
    if arr.ndim == 0 or arr.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}) (one row per point), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains non-finite coordinates (NaN or inf)")
    lead = arr.shape[:-1]
    return np.ascontiguousarray(arr.reshape(-1, dim)), lead


def as_finite_scalar(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.number):
        arr = np.asarray(value) if isinstance(value, np.ndarray) else None
        if arr is None or arr.ndim != 0 or arr.dtype.kind not in "iuf":
            raise TypeError(f"{name} must be a real number, got {_describe(value)}")
        value = arr.item()
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def as_iso_values(iso, name: str = "iso") -> tuple[list[float], bool]:
    """One iso-value or several: ``(values, single)``, ``single`` True when ``iso`` was a number.

    Extractors that accept ``iso=0.5`` as well as ``iso=[0.2, 0.5]`` return one mesh or a list.
    """
    if isinstance(iso, numbers.Real | np.number) or (isinstance(iso, np.ndarray) and iso.ndim == 0):
        return [as_finite_scalar(iso, name)], True
    try:
        values = list(iso)
    except TypeError:
        raise TypeError(f"{name} must be a number or a sequence of numbers, got {_describe(iso)}") from None
    if not values:
        raise ValueError(f"{name} is an empty sequence; give at least one iso-value")
    return [as_finite_scalar(v, f"{name}[{n}]") for n, v in enumerate(values)], False


def as_choice(value, choices: Sequence[str], name: str) -> str:
    if not isinstance(value, str) or value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def as_positive_int(value, name: str, *, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {_describe(value)}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)
