"""Argument conversion for the Python layer: shapes and types only (the physics is
validated in C). Each function names the argument it refuses (a ValueError), so that every
public function that takes the same kind of value refuses it with the same words."""

from __future__ import annotations

import math
import operator
import os

import numpy as np

from . import errors
from ._ffi import lib

UINT64_MAX = 2**64 - 1


def to_double(value):
    """``float(value)``, a number too large for a double becoming +-inf: the library then
    refuses it as it refuses any other infinite value, with that value's error class."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def float_array(name, value):
    try:
        arr = np.asarray(value)
        if np.iscomplexobj(arr):
            raise ValueError("complex values are not accepted (the imaginary parts would be "
                             "dropped)")
        try:
            arr = np.asarray(arr, dtype=np.float64)
        except OverflowError:  # Python ints beyond the double range (an object array)
            arr = np.array([to_double(x) for x in arr.ravel()], dtype=np.float64).reshape(
                arr.shape)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: cannot convert to an array of floats ({exc})") from None
    # (np.ascontiguousarray alone would turn a scalar into shape (1,))
    return np.ascontiguousarray(arr) if arr.ndim else arr


def vectors(name, value, n):
    arr = float_array(name, value)
    if arr.shape != (n, 2):
        raise ValueError(f"{name} must have shape (N, 2) = ({n}, 2), got shape {arr.shape}")
    return arr


def per_disc(name, value, n):
    """(scalar, None) for a scalar, (None, array) for shape (n,)."""
    arr = float_array(name, value)
    if arr.ndim == 0:
        return float(arr), None
    if arr.shape != (n,):
        raise ValueError(
            f"{name} must be a scalar or have shape (N,) = ({n},), got shape {arr.shape}"
        )
    return None, arr


def species(value, n):
    arr = np.asarray(value)
    if arr.ndim == 0:
        arr = np.full(n, arr)
    if arr.shape != (n,):
        raise ValueError(
            f"species must be a scalar or have shape (N,) = ({n},), got shape {arr.shape}"
        )
    if arr.dtype.kind == "b":
        arr = arr.astype(np.int64)
    elif arr.dtype.kind == "f":
        if arr.size and not (np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))):
            bad = int(np.flatnonzero(~(np.isfinite(arr) & (arr == np.round(arr))))[0])
            raise ValueError(f"species must be integers; species[{bad}] = {arr[bad]!r}")
    elif arr.dtype.kind not in "iu":
        raise ValueError(f"species must be integers, got dtype {arr.dtype}")
    info = np.iinfo(np.int32)
    if arr.size and (arr.min() < info.min or arr.max() > info.max):
        bad = int(np.flatnonzero((arr < info.min) | (arr > info.max))[0])
        raise ValueError(f"species must fit in 32 bits; species[{bad}] = {arr[bad]!r}")
    return np.ascontiguousarray(arr, dtype=np.int32)


def images(value, n):
    arr = np.asarray(value)
    if arr.shape != (n, 2):
        raise ValueError(f"images must have shape (N, 2) = ({n}, 2), got shape {arr.shape}")
    if arr.dtype.kind == "f":
        if arr.size and not (np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))):
            raise ValueError("images must be whole numbers")
    elif arr.dtype.kind not in "iub":
        raise ValueError(f"images must be integers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def periodic_mask(periodic) -> int:
    """EDMD_PERIODIC_* mask from a bool (both axes) or a pair (x, y) of bools."""
    if isinstance(periodic, (str, bytes)):
        raise ValueError(f"periodic must be a bool or a pair (x, y) of bools, got {periodic!r}")
    if np.ndim(periodic) == 0:
        px = py = bool(periodic)
    else:
        pair = tuple(periodic)
        if len(pair) != 2:
            raise ValueError(f"periodic must be a bool or a pair (x, y) of bools, got {periodic!r}")
        px, py = bool(pair[0]), bool(pair[1])
    return (lib.EDMD_PERIODIC_X if px else 0) | (lib.EDMD_PERIODIC_Y if py else 0)


def box(box):
    arr = float_array("box", box)
    if arr.ndim == 0:
        arr = np.array([float(arr), float(arr)])
    if arr.shape != (2,):
        raise ValueError(
            f"box must be a pair (Lx, Ly) (or a scalar for a square), got shape {arr.shape}"
        )
    return float(arr[0]), float(arr[1])


def pair(name, value):
    """A pair of floats (x, y), e.g. an acceleration; ValueError naming `name` otherwise."""
    arr = float_array(name, value)
    if arr.shape != (2,):
        raise ValueError(f"{name} must be a pair (x, y), got shape {arr.shape}")
    return float(arr[0]), float(arr[1])


def count(name, value):
    """A non-negative integer that fits in uint64, or None."""
    if value is None:
        return None
    try:
        k = operator.index(value)
    except TypeError:
        if isinstance(value, float) and value.is_integer():
            k = int(value)
        else:
            raise ValueError(f"{name} must be a non-negative integer, got {value!r}") from None
    if not 0 <= k <= UINT64_MAX:
        raise ValueError(f"{name} must be a non-negative integer below 2**64, got {value!r}")
    return k


def number(name, value):
    """A required real number (a parameter or a setter's value)."""
    if value is None:
        raise ValueError(f"{name} must be a number, got None")
    return opt_float(name, value)


def opt_float(name, value):
    if value is None:
        return None
    try:
        return to_double(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None


def c_path(path) -> bytes:
    """A path as the bytes the library opens. The C string would end at an embedded NUL and
    name another file: refused, as open() refuses it."""
    raw = os.fsencode(path)
    if b"\0" in raw:
        raise errors.InvalidArgumentError(f"path {path!r}: embedded null byte", lib.EDMD_EINVAL)
    return raw
