"""The one shared validator: every public function checks its arguments here.

Each helper returns a clean NumPy value or raises ``TypeError``/``ValueError`` whose message
starts with the argument's name, so a student or a practitioner sees *which* input was wrong
and what was expected instead of a Numba typing error from deep inside a kernel. The same kind
of argument gets the same rule in every function: a flag is ``as_flag``, a direction
``as_unit_vector``, lighting ``as_lighting``, a camera ``as_camera``, iso-values
``as_iso_values``, and every allocation sized by an argument goes through ``check_memory``.

Fields are normalised before they reach a kernel (:func:`as_field`): native byte order,
C-contiguous, writeable, and one of a few dtypes (``uint8``, ``int16``, ``float32``,
``float64``), so that a lesson compiles each kernel once instead of once per dtype, byte order
or read-only flag.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence

import numpy as np

__all__ = [
    "MEMORY_LIMIT",
    "as_camera",
    "as_choice",
    "as_field",
    "as_finite_scalar",
    "as_flag",
    "as_iso_value",
    "as_iso_values",
    "as_lighting",
    "as_points",
    "as_positive",
    "as_positive_int",
    "as_positive_vector",
    "as_rgb",
    "as_unit_vector",
    "as_vector",
    "check_memory",
    "memory_limit",
    "vector_length",
]

#: The most bytes one call may allocate for arrays sized by its arguments (image sizes, table
#: sizes, a zero-stride input expanded). None: half of the machine's physical memory, or of a
#: lower rlimit / cgroup limit on this process (or the
#: ``VOLVIS_EDU_MEMORY_LIMIT`` environment variable, in bytes). Set it to raise or lower the
#: limit for a session: ``volvis_edu._validate.MEMORY_LIMIT = 32 * 2**30``.
MEMORY_LIMIT: int | None = None

# The kernels' dtypes: everything else is converted to the nearest of these that holds it exactly
# (int8 -> int16, uint16 -> float32, wider integers -> float64), so each kernel has few variants.
_FIELD_DTYPES = {
    np.dtype(np.bool_): np.uint8,
    np.dtype(np.uint8): np.uint8,
    np.dtype(np.int8): np.int16,
    np.dtype(np.int16): np.int16,
    np.dtype(np.uint16): np.float32,
    np.dtype(np.float16): np.float32,
    np.dtype(np.float32): np.float32,
}


def _describe(value) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of dtype {value.dtype} and shape {value.shape}"
    return f"{type(value).__name__}"


def _gib(nbytes: float) -> str:
    return f"{nbytes / 2**30:.3g} GiB"


def memory_limit() -> int:
    """The current per-call allocation limit in bytes (see :data:`MEMORY_LIMIT`)."""
    if MEMORY_LIMIT is not None:
        return int(MEMORY_LIMIT)
    env = os.environ.get("VOLVIS_EDU_MEMORY_LIMIT")
    if env:
        try:
            return int(float(env))
        except ValueError:
            pass  # an unreadable setting falls back to the default rather than breaking imports
    return _available_memory() // 2


def _available_memory() -> int:
    """Physical memory, or less where an address-space rlimit or a cgroup caps this process
    (a grading worker runs under both: a budget above them would end in MemoryError)."""
    try:
        caps = [os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")]
    except (ValueError, OSError, AttributeError):
        caps = [8 * 2**30]
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY and soft > 0:
            caps.append(soft)
    except (ImportError, OSError, ValueError):
        pass
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path) as f:
                text = f.read().strip()
            if text.isdigit():
                caps.append(int(text))
        except OSError:
            pass
    return int(min(caps))


def check_memory(nbytes: float, name: str, what: str, *, limit: int | None = None) -> None:
    """Refuse a call that would allocate ``nbytes`` (an estimate) beyond the memory limit.

    ``name`` is the argument that sets the size; the message gives the estimate, so a student
    who typed ``image_size=8192`` learns what it would cost before the machine swaps.
    """
    cap = memory_limit() if limit is None else int(limit)
    if not math.isfinite(nbytes) or nbytes > cap:
        raise ValueError(
            f"{name}: {what} needs about {_gib(nbytes)}, more than the limit of {_gib(cap)} "
            "(volvis_edu._validate.MEMORY_LIMIT or VOLVIS_EDU_MEMORY_LIMIT raise it)"
        )


def _unmask(data, name: str):
    """A masked array's samples when nothing is masked; otherwise refuse (no kernel honours masks)."""
    if isinstance(data, np.ma.MaskedArray):
        n_masked = int(np.ma.count_masked(data))
        if n_masked:
            raise ValueError(
                f"{name} is a masked array with {n_masked} masked sample(s); the algorithms here "
                "do not skip samples: fill them first (data.filled(value)) or pass data.data"
            )
        return np.asarray(data.data)
    return data


def as_field(
    data,
    name: str = "data",
    *,
    ndim: int | Sequence[int] = (2, 3),
    min_size: int = 2,
    allow_nonfinite: bool = False,
) -> np.ndarray:
    """Return ``data`` as a real numeric, native-order, C-contiguous, writeable array on a grid.

    Dtypes are reduced to ``uint8`` (booleans too, so masks can be contoured at 0.5), ``int16``
    (int8 too), ``float32`` (uint16 and float16 too) and ``float64`` (wider integers): a 512^3
    int16 CT volume must not become 1 GB of float64, and each kernel compiles for these four
    only. Big-endian arrays (FITS, some .npy and netCDF files) are converted to native order, a
    read-only array is copied, and a zero-stride array (``np.broadcast_to``) is expanded only
    within :func:`memory_limit`. A masked array is accepted only when nothing is masked.
    """
    if hasattr(data, "data") and hasattr(data, "spacing") and not isinstance(data, np.ndarray):
        data = data.data  # a Volume handed where an array was expected: use its samples
    data = _unmask(data, name)
    try:
        arr = np.asarray(data)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"{name} must be array-like with numeric values, got {_describe(data)}") from exc
    if arr.dtype.kind not in "biuf":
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
    target = np.dtype(_FIELD_DTYPES.get(arr.dtype.newbyteorder("="), np.float64))
    needs_copy = (
        arr.dtype != target or not arr.flags.c_contiguous or not arr.flags.writeable or not arr.dtype.isnative
    )
    if not allow_nonfinite and arr.dtype.kind == "f":
        bad = _count_nonfinite(arr)
        if bad:
            raise ValueError(f"{name} contains {bad} non-finite value(s) (NaN or inf)")
    if needs_copy:
        check_memory(arr.size * target.itemsize, name, f"a contiguous {target} copy of shape {arr.shape}")
    if needs_copy:
        arr = np.array(arr, dtype=target, order="C", copy=True)
    return arr


def _count_nonfinite(arr: np.ndarray) -> int:
    # A zero-stride input is checked on its distinct samples, not on a full-size mask.
    if 0 in arr.strides:
        index = tuple(slice(0, 1) if s == 0 else slice(None) for s in arr.strides)
        arr = arr[index]
    return int(arr.size - np.count_nonzero(np.isfinite(arr)))


def _real_array(value, name: str, what: str) -> np.ndarray:
    """``value`` as a float64 array, refusing strings, booleans, complex numbers and objects."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be {what}, got {_describe(value)}") from exc
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be {what} (real numbers), got {_describe(value)} of dtype {arr.dtype}")
    return arr.astype(np.float64)


def as_vector(value, ndim: int, name: str, *, default: float | None = None) -> np.ndarray:
    """A length-``ndim`` float64 vector; a scalar is broadcast to every axis."""
    if value is None:
        if default is None:
            raise TypeError(f"{name} is required")
        value = default
    if isinstance(value, numbers.Real | np.integer | np.floating) and not isinstance(value, bool | np.bool_):
        vec = np.full(ndim, float(value))
    else:
        vec = _real_array(value, name, f"a number or a sequence of {ndim} numbers")
        if vec.shape != (ndim,):
            raise ValueError(f"{name} must have {ndim} components (one per axis), got shape {vec.shape}")
    if not np.isfinite(vec).all():
        raise ValueError(f"{name} must be finite, got {tuple(vec.tolist())}")
    return vec


def as_positive_vector(value, ndim: int, name: str, *, default: float | None = None) -> np.ndarray:
    vec = as_vector(value, ndim, name, default=default)
    if (vec <= 0).any():
        raise ValueError(f"{name} must be > 0 along every axis, got {tuple(float(v) for v in vec)}")
    return vec


def vector_length(vectors) -> np.ndarray:
    """Euclidean length along the last axis without overflow or underflow (1e300 and 1e-300 work)."""
    v = np.asarray(vectors, dtype=np.float64)
    scale = np.max(np.abs(v), axis=-1, keepdims=True)
    safe = np.where(scale > 0, scale, 1.0)
    return (np.sqrt(np.sum((v / safe) ** 2, axis=-1, keepdims=True)) * scale)[..., 0]


def as_unit_vector(value, name: str, *, batch: bool = False) -> np.ndarray:
    """A direction: 3 finite numbers, not all zero, scaled to unit length.

    ``batch=True`` accepts an array of shape ``(..., 3)`` and normalises every row. Any finite
    length works (1e-300 and 1e300 too): only the direction counts.
    """
    if batch:
        v = _real_array(value, name, "an array of shape (..., 3)")
        if v.shape[-1:] != (3,):
            raise ValueError(f"{name} must have shape (..., 3), got {v.shape}")
    else:
        if np.ndim(value) == 0:
            raise ValueError(f"{name} must be a direction of 3 numbers, got {value!r}")
        v = as_vector(value, 3, name)
    if not np.isfinite(v).all():
        raise ValueError(f"{name} must be finite, non-zero vectors")
    scale = np.max(np.abs(v), axis=-1, keepdims=True)
    if (scale == 0).any():
        raise ValueError(f"{name} must be a non-zero direction (the zero vector has none)")
    v = v / scale
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def as_points(points, dim: int, name: str = "points") -> tuple[np.ndarray, tuple[int, ...]]:
    """Points of shape ``(..., dim)`` as a C-contiguous ``(n, dim)`` float64 array.

    Returns the flat array and the leading shape, so results can be given back in the shape
    the caller used (a single point gives a scalar).
    """
    arr = _real_array(_unmask(points, name), name, f"an array of shape (n, {dim}) of numbers")
    if arr.ndim == 0 or arr.shape[-1] != dim:
        raise ValueError(f"{name} must have shape (..., {dim}) (one row per point), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains non-finite coordinates (NaN or inf)")
    lead = arr.shape[:-1]
    return np.ascontiguousarray(arr.reshape(-1, dim)), lead


def as_finite_scalar(value, name: str) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real | np.integer | np.floating):
        arr = np.asarray(value) if isinstance(value, np.ndarray) else None
        if arr is None or arr.ndim != 0 or arr.dtype.kind not in "iuf":
            raise TypeError(f"{name} must be a real number, got {_describe(value)}")
        value = arr.item()
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def as_positive(value, name: str, *, strict: bool = True, maximum: float | None = None) -> float:
    """A finite number > 0 (``strict``) or >= 0, and <= ``maximum`` if given."""
    v = as_finite_scalar(value, name)
    if v < 0 or (strict and v == 0):
        raise ValueError(f"{name} must be {'>' if strict else '>='} 0, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum:g}, got {v}")
    return v


def as_flag(value, name: str) -> bool:
    """True or False (NumPy's booleans too); 0, 1, None and strings are refused, not guessed."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be True or False, got {_describe(value)}")
    return bool(value)


def as_rgb(value, name: str) -> np.ndarray:
    """A colour: three numbers in [0, 1]."""
    rgb = as_vector(value, 3, name) if np.ndim(value) == 1 else None
    if rgb is None:
        raise TypeError(f"{name} must be (r, g, b), three numbers in [0, 1], got {value!r}")
    if (rgb < 0).any() or (rgb > 1).any():
        raise ValueError(f"{name} must have components in [0, 1], got {tuple(rgb.tolist())}")
    return rgb


def as_lighting(ambient, diffuse, specular, shininess) -> tuple[float, float, float, float]:
    """Phong/Blinn-Phong coefficients: ambient, diffuse and specular in [0, 1] (VTK's range),
    shininess a finite exponent >= 0. Larger coefficients only overexpose (1e308 made inf pixels)."""
    return (
        as_positive(ambient, "ambient", strict=False, maximum=1.0),
        as_positive(diffuse, "diffuse", strict=False, maximum=1.0),
        as_positive(specular, "specular", strict=False, maximum=1.0),
        as_positive(shininess, "shininess", strict=False),
    )


def as_camera(camera, volume=None, *, name: str = "camera", orthographic_for: str | None = None, **fit):
    """A :class:`~volvis_edu.Camera`: a Camera, a dict of its arguments, or None for
    ``Camera.fit(volume, **fit)``. ``orthographic_for`` names a caller that draws parallel
    projections only (perspective cameras are refused there)."""
    from .rendering.camera import Camera  # the camera module itself validates with this module

    if camera is None:
        if volume is None:
            raise TypeError(f"{name} is required")
        camera = Camera.fit(volume, **fit)
    elif isinstance(camera, dict):
        camera = Camera(**camera)
    elif not isinstance(camera, Camera):
        raise TypeError(
            f"{name} must be a volvis_edu.Camera (or a dict of its arguments), got {_describe(camera)}"
        )
    if orthographic_for is not None and camera.projection != "orthographic":
        raise ValueError(
            f"{name}: {orthographic_for} supports orthographic cameras only, got "
            f"projection={camera.projection!r} (use volvis_edu.render for perspective views)"
        )
    return camera


def as_iso_values(iso, name: str = "iso") -> tuple[list[float], bool]:
    """One iso-value or several: ``(values, single)``, ``single`` True when ``iso`` was a number.

    Extractors that accept ``iso=0.5`` as well as ``iso=[0.2, 0.5]`` return one mesh or a list.
    Several values may be any one-dimensional sequence, array or iterable of numbers.
    """
    if isinstance(iso, numbers.Real | np.number) or (isinstance(iso, np.ndarray) and iso.ndim == 0):
        return [as_finite_scalar(iso, name)], True
    if isinstance(iso, str | bytes) or (isinstance(iso, np.ndarray) and iso.ndim != 1):
        raise TypeError(
            f"{name} must be a number or a one-dimensional sequence of numbers, got {_describe(iso)}"
        )
    try:
        values = list(iso)
    except TypeError:
        raise TypeError(f"{name} must be a number or a sequence of numbers, got {_describe(iso)}") from None
    if not values:
        raise ValueError(f"{name} is an empty sequence; give at least one iso-value")
    return [as_finite_scalar(v, f"{name}[{n}]") for n, v in enumerate(values)], False


def as_iso_value(iso, name: str = "iso") -> float:
    """Exactly one iso-value (for techniques that draw one surface): the same rule everywhere."""
    if isinstance(iso, str | bytes) or not np.iterable(iso):
        return as_finite_scalar(iso, name)  # a number, or the scalar rule's message for None etc.
    values, single = as_iso_values(iso, name)
    if not single:
        raise TypeError(
            f"{name} must be one number here (this technique draws one surface), got {_describe(iso)}"
        )
    return values[0]


def as_choice(value, choices: Sequence[str], name: str) -> str:
    if not isinstance(value, str) or value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def as_positive_int(value, name: str, *, minimum: int = 1) -> int:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral | np.integer):
        raise TypeError(f"{name} must be an integer, got {_describe(value)}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)
