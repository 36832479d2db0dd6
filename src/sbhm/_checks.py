"""Input checks shared by every layer: one sentence naming the field, as
:class:`~sbhm.errors.InputError` requires (exit code 2 from the command line)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sbhm.errors import InputError


def finite(name: str, value: float, *, minimum: float | None = None, strict: bool = False) -> float:
    """Return ``value`` as float, or raise :class:`InputError` naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {x}")
    if minimum is not None:
        if strict and not x > minimum:
            raise InputError(f"{name} must be > {minimum:g}, got {x:g}")
        if not strict and not x >= minimum:
            raise InputError(f"{name} must be >= {minimum:g}, got {x:g}")
    return x


def series(name: str, values: Any, *, min_samples: int = 2) -> np.ndarray:
    """Return ``values`` as a finite 1-D float array of at least ``min_samples`` samples.

    The one input check of sampled signals (``name`` starts each message)."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers") from None
    if arr.ndim != 1:
        raise InputError(f"{name} must be one-dimensional, got an array of shape {arr.shape}")
    if arr.size < min_samples:
        raise InputError(
            f"{name} needs at least {min_samples} sample{'s' if min_samples > 1 else ''}, got {arr.size}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{name} must be finite (no NaN or inf): sample {i} is {arr[i]}")
    return arr


def time_column(time: Any, n: int, what: str) -> np.ndarray:
    """Validate a time column [s]: finite, strictly increasing, ``n`` samples long."""
    t = series(f"{what}: time [s]", time, min_samples=1)
    if t.size != n:
        raise InputError(f"{what}: the time column has {t.size} values but the signal has {n}")
    if np.any(np.diff(t) <= 0.0):
        raise InputError(f"{what}: time [s] must be strictly increasing")
    return t


__all__ = ["finite", "series", "time_column"]
