"""Coercion of user input to the arrays and numbers the core takes: types and shapes only.

Values (finite, positive, in range, lengths per joint) are checked once, by the Rust core,
whose errors name the quantity, the joint or index, and the value. Mistakes found here raise
`ArgumentTypeError` (wrong type) or `InvalidArgumentError` (wrong shape).
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

import numpy as np

from ._errors import invalid, shown, wrong_type


def _is_ragged(value) -> bool:
    """A nested list whose rows differ in length (numpy < 1.24 makes an object array of it
    instead of raising, so it is detected here)."""
    if not isinstance(value, (list, tuple)) or not value:
        return False
    lengths = {len(row) if isinstance(row, (list, tuple, np.ndarray)) else -1 for row in value}
    return len(lengths) > 1 or any(_is_ragged(row) for row in value if isinstance(row, (list, tuple)))


def as_float_array(name: str, value, ndim: int) -> np.ndarray:
    """`value` as a C-contiguous float64 array of `ndim` dimensions."""
    if isinstance(value, (str, bytes)):
        raise wrong_type(f"{name} must be numeric, got a {type(value).__name__}", name, value)
    if _is_ragged(value):
        raise invalid(f"{name} must be a rectangular array: its rows differ in length", name)
    try:
        array = np.asarray(value)
    except ValueError as err:  # ragged nested sequences other than lists
        raise invalid(f"{name} must be a rectangular array: {err}", name) from None
    if array.dtype == bool:
        # One rule for every input: a bool is not a number (True is not a limit of 1).
        raise wrong_type(f"{name} must be numeric, got {'a bool' if array.ndim == 0 else 'bools'}", name)
    if array.dtype == object or not np.issubdtype(array.dtype, np.number):
        raise wrong_type(f"{name} must be numeric, got an array of dtype {array.dtype}", name)
    if np.iscomplexobj(array):
        raise wrong_type(f"{name} must be real, got complex values", name)
    if array.ndim != ndim:
        hint = (
            " (rows are via-points, columns joints; one joint is waypoints.reshape(-1, 1))"
            if name == "waypoints"
            else ""
        )
        raise invalid(f"{name} must be {ndim}-D, got shape {array.shape}{hint}", name, value=array.shape)
    return np.array(array, dtype=np.float64, order="C")


def as_joint_vector(name: str, value, n_joints: int) -> np.ndarray:
    """A per-joint vector; a scalar applies to every joint (the core checks the length)."""
    if np.ndim(value) == 0 and not isinstance(value, (str, bytes)):
        return np.full(n_joints, float(as_float_array(name, value, 0)))
    return as_float_array(name, value, 1)


def as_float(name: str, value) -> float:
    """A real number (not a bool); its range is the core's to check."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise wrong_type(f"{name} must be a real number, got {shown(value)} ({type(value).__name__})", name, value)
    return float(value)


def as_int(name: str, value) -> int:
    """An integer (not a bool: `seeds=True` is a mistake)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise wrong_type(f"{name} must be an integer, got {shown(value)} ({type(value).__name__})", name, value)
    return int(value)


def as_joint_names(joint_names, n_joints: int) -> tuple:
    """`joint_names` as a tuple of `n_joints` unique non-empty strings (a `Problem`'s, and
    an export's)."""
    if isinstance(joint_names, (str, bytes)) or not hasattr(joint_names, "__iter__"):
        raise wrong_type(
            f"joint_names must be a sequence of strings, got {shown(joint_names)}", "joint_names", joint_names
        )
    names = tuple(joint_names)
    if len(names) != n_joints:
        raise invalid(
            f"joint_names must have one name per joint ({n_joints}, the waypoints' columns), got {len(names)}",
            "joint_names",
            value=len(names),
        )
    for j, name in enumerate(names):
        if not isinstance(name, str) or not name:
            raise wrong_type(f"joint_names[{j}] must be a non-empty string, got {shown(name)}", "joint_names", name)
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise invalid(f"joint_names must be unique; {shown(repeated[0])} is repeated", "joint_names", value=repeated[0])
    return names


def as_flag(name: str, value) -> bool:
    """A flag: True or False (numpy's bools too), never a number or a string (``"no"`` is
    truthy)."""
    if not isinstance(value, (bool, np.bool_)):
        raise wrong_type(f"{name} must be True or False, got {shown(value)} ({type(value).__name__})", name, value)
    return bool(value)


def as_time_limit(value):
    """None, or a positive finite number of seconds."""
    if value is None:
        return None
    seconds = as_float("time_limit", value)
    if not (math.isfinite(seconds) and seconds > 0):
        raise invalid(f"time_limit must be a positive number of seconds, got {shown(value)}", "time_limit", value=value)
    return seconds


def as_path(name: str, value) -> Path:
    """A file system path: a str or an os.PathLike (not bytes, not a number)."""
    if not isinstance(value, (str, os.PathLike)):
        raise wrong_type(f"{name} must be a path (str or os.PathLike), got {type(value).__name__}", name)
    return Path(value)


def as_tolerance_rows(value, shape) -> np.ndarray:
    """`via_tolerance` as (m, N) rows: a scalar or one value per joint for the intermediate
    via-points (the first and last exact), or (m, N) as given. The core checks the values."""
    m, n = shape
    try:
        ndim = np.ndim(value)
    except ValueError:  # ragged rows: as_float_array names the mistake
        ndim = 2
    if isinstance(value, (str, bytes)) or ndim > 2:
        raise wrong_type(
            f"via_tolerance must be a scalar, one value per joint or an (m, N) array, got {shown(value)}",
            "via_tolerance",
        )
    if ndim == 2:
        rows = as_float_array("via_tolerance", value, 2)
        if rows.shape != (m, n):
            raise invalid(
                f"via_tolerance must be a scalar, {n} values (one per joint) or shape ({m}, {n}) (one per "
                f"via-point and joint), got shape {rows.shape}",
                "via_tolerance",
                value=rows.shape,
            )
        return rows
    row = as_joint_vector("via_tolerance", value, n)
    if row.shape != (n,):
        raise invalid(
            f"via_tolerance must have {n} values (one per joint), got {row.shape[0]}", "via_tolerance", value=row.shape
        )
    rows = np.zeros((m, n))
    rows[1:-1] = row
    return rows
