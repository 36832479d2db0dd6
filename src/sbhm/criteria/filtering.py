"""Digital realisation of the analog filters of the vibration criteria (docs/criteria.md).

The ISO 2631-1 weightings (:mod:`sbhm.criteria.iso2631_1`) and the ISO 2631-5 seat-to-spine
model (:mod:`sbhm.criteria.iso2631_5`) are defined as analog transfer functions, products of
second-order factors ``gain·b(s)/a(s)``. This module holds what both need to run them on a
sampled record:

* :func:`evaluate_sections` — the exact analog response of such a product;
* :func:`bilinear_section` — one factor as a digital biquad (bilinear transform prewarped at
  one frequency);
* :func:`sampling_rate` and :func:`frequencies` — the input checks of a rate and of a
  frequency array;
* :func:`check_initial` and :func:`run_sos` — the start-up convention and one filtering pass.

Units: frequency in Hz, angular frequency in rad/s, time in s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from scipy import signal as _sps

from sbhm._checks import finite
from sbhm.errors import InputError

#: 2π.
TWO_PI = 2.0 * math.pi

#: One analog second-order factor ``gain·(b2 s² + b1 s + b0)/(a2 s² + a1 s + a0)`` as
#: ``(b, a, gain)``, ``b`` and ``a`` in powers of s, highest first.
Section = tuple[Sequence[float], Sequence[float], float]

#: Start-up conventions of :func:`run_sos`.
Initial = Literal["steady", "zero"]
INITIAL_CHOICES: tuple[str, ...] = ("steady", "zero")


def evaluate_sections(sections: Sequence[Section], f_hz: np.ndarray) -> np.ndarray:
    """Exact complex response ``Π gain·b(j2πf)/a(j2πf)`` of analog factors at ``f_hz`` [Hz]."""
    s = 1j * TWO_PI * np.asarray(f_hz, dtype=float)
    h = np.ones_like(s)
    for b, a, gain in sections:
        h = h * gain * np.polyval(b, s) / np.polyval(a, s)
    return h


def frequencies(f_hz: Any) -> np.ndarray:
    """``f_hz`` as a float array, finite and >= 0 [Hz], or :class:`InputError`."""
    try:
        f = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise InputError("frequency f_hz must be numbers [Hz]") from None
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequency f_hz must be finite and >= 0 [Hz]")
    return f


def positive_rate(fs: Any) -> float:
    """A sampling rate as a positive finite float [Hz], or :class:`InputError`."""
    return finite("sampling rate fs [Hz]", fs, minimum=0.0, strict=True)


def sampling_rate(fs: Any, minimum: float, what: str) -> float:
    """A sampling rate [Hz] of at least ``minimum``; the message names ``what`` needs it."""
    x = positive_rate(fs)
    if x < minimum:
        raise InputError(f"sampling rate fs must be >= {minimum:g} Hz for {what}, got {x:g} Hz")
    return x


def bilinear_section(b: Sequence[float], a: Sequence[float], gain: float, w_p: float, fs: float) -> np.ndarray:
    """One analog second-order factor as a digital biquad, bilinear transform prewarped at
    ``w_p`` [rad/s] (0 < w_p < π fs).

    ``s = c (1 − z⁻¹)/(1 + z⁻¹)`` with ``c = w_p / tan(w_p / (2 fs))``, so that the digital
    response at ``w_p`` equals the analog one exactly (and so does the response at 0).
    Returns one SOS row ``[b0 b1 b2 1 a1 a2]`` for ``scipy.signal.sosfilt``.
    """
    c = w_p / math.tan(w_p / (2.0 * fs))
    b2, b1, b0 = (float(x) for x in b)
    a2, a1, a0 = (float(x) for x in a)
    c2 = c * c
    num = np.array([b2 * c2 + b1 * c + b0, 2.0 * (b0 - b2 * c2), b2 * c2 - b1 * c + b0]) * gain
    den = np.array([a2 * c2 + a1 * c + a0, 2.0 * (a0 - a2 * c2), a2 * c2 - a1 * c + a0])
    return np.concatenate([num / den[0], den / den[0]])


def check_initial(initial: Any) -> str:
    """The start-up convention, one of :data:`INITIAL_CHOICES`, or :class:`InputError`."""
    if initial not in INITIAL_CHOICES:
        raise InputError(f"initial must be 'steady' or 'zero', got {initial!r}")
    return str(initial)


def run_sos(sos: np.ndarray, x: np.ndarray, initial: str) -> np.ndarray:
    """One ``sosfilt`` pass over ``x``. ``"steady"``: the state the filter would have reached had
    the input been held at ``x[0]`` forever before the record; ``"zero"``: a zero state."""
    if initial == "steady":
        zi = _sps.sosfilt_zi(sos) * x[0]
        y, _ = _sps.sosfilt(sos, x, zi=zi)
        return np.asarray(y)
    return np.asarray(_sps.sosfilt(sos, x))


__all__ = [
    "INITIAL_CHOICES",
    "Initial",
    "Section",
    "TWO_PI",
    "bilinear_section",
    "check_initial",
    "evaluate_sections",
    "frequencies",
    "positive_rate",
    "run_sos",
    "sampling_rate",
]
