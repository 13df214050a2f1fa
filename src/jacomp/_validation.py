"""Input normalisation shared by jacomp's public API: convert, then check type, shape, finiteness
and range, reporting "expected X, got Y"."""

from __future__ import annotations

import math
import numbers
import sys
from typing import TypeGuard

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidAxes, InvalidGain, InvalidParameter, NonFiniteValue, ShapeMismatch

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}

MAX_MAGNITUDE = 1e6
"""Largest |value| taken for a position (rad, m), velocity or target: a million radians or
metres is no robot's state, and values near the float range overflow in the correction
(1e308 rad would come out as NaN or as a q_d of 1e296 rad) instead of being refused."""

MAX_GAIN_P = 1e4
"""Largest task gain Γ_P (1/s): at the paper's T = 4 ms, Γ_P T > 2 already makes the sampled loop
unstable, so a larger gain is a typo, not a setting (the CLI's bound too)."""

MAX_GAIN_D = 1e3
"""Largest Γ_D and null-space posture gain (1/s), as in the CLI."""

MAX_PERIOD = 1.0
"""Longest sample period T (s) of a compensation loop: above it nothing is a control loop."""

MAX_K = 1e6
"""Largest SR-inverse weighting k: k is of the order of the squared singular values it damps
(1e-4 to 1e-1 in Sec. V); beyond 1e6 J^* is J^T/k, about zero, and the compensation silently
does nothing."""


def _reject_type(value: object, name: str, what: str) -> None:
    """Refuse strings, booleans, complex numbers and other non-real values with one message."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or (
        isinstance(value, (complex, np.complexfloating))
        or (isinstance(value, np.ndarray) and not np.issubdtype(value.dtype, np.number))
    ):
        raise InvalidParameter(f"{name}: expected {what}, got {value!r}")
    if np.iscomplexobj(value):  # type: ignore[arg-type]
        raise InvalidParameter(f"{name}: expected {what}, got complex values {value!r}")


def real(value: object, name: str) -> float:
    """A real scalar as a float: strings, booleans and complex numbers are refused."""
    if isinstance(value, float):  # the common case (NumPy's float64 too), checked first
        return float(value)
    _reject_type(value, name, "a real number")
    if not isinstance(value, (numbers.Real, np.integer, np.floating)) and not (
        isinstance(value, np.ndarray) and value.ndim == 0
    ):
        raise InvalidParameter(f"{name}: expected a real number, got {value!r}")
    return float(value)


def is_float_array(value: object, shape: tuple[int, ...] | None = None) -> TypeGuard[NDArray[np.float64]]:
    """Whether ``value`` already is a float64 ndarray (of ``shape`` when given): the hot paths'
    test before their cheaper checks."""
    return type(value) is np.ndarray and value.dtype == np.float64 and (shape is None or value.shape == shape)


def as_array(value: ArrayLike, name: str, what: str) -> NDArray[np.float64]:
    """``value`` as a new float array; strings and complex values refused, naming ``name``."""
    if is_float_array(value):  # the common case, checked first
        return value.copy()
    if np.iscomplexobj(value):
        raise ShapeMismatch(f"{name}: expected {what}, got complex values")
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeMismatch(f"{name}: expected {what}, got {value!r}") from exc
    return array


def as_vector(value: ArrayLike, size: int, name: str, *, bound: float = math.inf) -> NDArray[np.float64]:
    """Return ``value`` as a finite float vector of length ``size`` (a new array), each entry
    within ±``bound``."""
    array = as_array(value, name, f"a vector of {size} numbers")
    if array.shape != (size,):
        got = array.shape[0] if array.ndim == 1 else f"an array of shape {array.shape}"
        raise ShapeMismatch(f"{name}: expected {size} values, got {got}")
    check_finite(array, name, bound=bound)
    return array


_SMALL = 8
"""Up to this many entries `check_finite` tests in plain Python."""


def check_finite(array: NDArray[np.float64], name: str, *, bound: float = math.inf) -> None:
    """`NonFiniteValue` for NaN or Inf in ``array``, `InvalidParameter` for |x| > ``bound``."""
    limit = min(bound, sys.float_info.max)  # NaN fails every comparison, Inf this limit
    if array.size <= _SMALL:  # plain Python is faster than a NumPy pass on a few entries
        if all(-limit <= x <= limit for x in array.ravel().tolist()):
            return
    elif float(np.abs(array).max()) <= limit:  # NaN propagates through max
        return
    if not np.isfinite(array).all():
        bad = np.flatnonzero(~np.isfinite(array)).tolist()
        raise NonFiniteValue(f"{name}: NaN or Inf at index {bad}")
    if float(np.max(np.abs(array))) > bound:
        bad = np.flatnonzero(np.abs(array) > bound).tolist()
        raise InvalidParameter(
            f"{name}: |value| > {bound:g} at index {bad} (largest {float(np.max(np.abs(array))):.3g}): "
            f"not a robot's state"
        )


def as_gain(
    value: ArrayLike, size: int, name: str, *, allow_zero: bool = False, high: float = math.inf
) -> NDArray[np.float64]:
    """A scalar or per-axis gain, broadcast to ``size``; positive (or non-negative), <= ``high``."""
    if isinstance(value, (str, bytes, bool)) or np.iscomplexobj(value):
        raise InvalidGain(f"{name}: expected a real number or {size} of them, got {value!r}")
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidGain(f"{name}: expected a real number or {size} of them, got {value!r}") from None
    if array.ndim == 0:
        array = np.full(size, float(array))
    array = as_vector(array, size, name)
    bad = array < 0.0 if allow_zero else array <= 0.0
    if bad.any():
        need = "non-negative" if allow_zero else "positive"
        raise InvalidGain(f"{name} must be {need}, got {array.tolist()}")
    if (array > high).any():
        raise InvalidGain(f"{name} must be at most {high:g}, got {array.tolist()}")
    return array


def positive(value: float, name: str, *, high: float = math.inf) -> float:
    """A finite, strictly positive real scalar, at most ``high``."""
    value = real(value, name)
    if not math.isfinite(value) or value <= 0.0 or value > high:
        upper = f" and at most {high:g}" if math.isfinite(high) else ""
        raise InvalidParameter(f"{name} must be a finite positive number{upper}, got {value}")
    return value


def non_negative(value: float, name: str, *, high: float = math.inf) -> float:
    """A finite real scalar >= 0, at most ``high``."""
    value = real(value, name)
    if not math.isfinite(value) or value < 0.0 or value > high:
        upper = f" and at most {high:g}" if math.isfinite(high) else ""
        raise InvalidParameter(f"{name} must be a finite number >= 0{upper}, got {value}")
    return value


def parse_axes(axes: str, name: str = "axes", *, allow_empty: bool = False) -> tuple[int, ...]:
    """Indices 0..2 of a Cartesian axes selection such as ``"xy"``; order is kept."""
    if not isinstance(axes, str):
        raise InvalidAxes(f"{name} must be a string of x, y, z such as 'xy', got {axes!r}")
    bad = sorted(set(axes) - set(AXIS_INDEX))
    if bad or len(set(axes)) != len(axes) or (not axes and not allow_empty):
        raise InvalidAxes(
            f"{name}={axes!r}: expected a non-repeating combination of 'x', 'y', 'z' (e.g. 'xy')"
        )
    return tuple(AXIS_INDEX[a] for a in axes)
