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
* :func:`filter_record` — the filter run over a record at a rate where the bilinear
  realisation meets the standards' tolerances (:func:`internal_factor`), with the start-up
  convention ``initial`` (:func:`check_initial`);
* :func:`start_warning` — the test for a record that does not start at rest.

Sampling rate
-------------
The bilinear transform maps the whole analog frequency axis onto 0 … fs/2, so the digital
response falls below the analog one towards the Nyquist frequency: at fs = 250 Hz the ISO 2631-1
Wk weighting is 16 %, 30 % and 58 % low in the 50, 63 and 80 Hz bands, outside the ISO 8041-1
tolerance, and the ISO 2631-5 spine model is 0.19 low at 40 Hz at fs = 160 Hz, outside its
±0.04. :func:`filter_record` therefore runs the filter at ``L·fs``, ``L`` the smallest whole
number with ``L·fs >= MIN_INTERNAL_RATE_HZ`` (1000 Hz, where the bilinear realisations meet
both tolerances with room to spare, docs/criteria.md): the record is upsampled by ``L`` with
``scipy.signal.resample_poly`` (polyphase FIR, Kaiser window β = 5, the scipy default), filtered,
and every ``L``-th output sample is kept, so the output has the input's length and sample
instants. At ``fs >= 1000`` Hz, ``L = 1`` and the filter runs on the record as it is. The
upsampling filter passes 0 … 0.45 fs within a few per cent and cuts at fs/2; the tests check
the whole chain against the tolerances at one-third-octave frequencies below 0.45 fs.

Start-up (``initial``)
----------------------
A recursive filter needs the state it had before the first sample; the record does not say.

* ``"rest"`` (default): the record starts at rest: the input had been constant and equal to its
  first sample forever before it (``scipy.signal.sosfilt_zi`` scaled by the first sample). A
  record that starts at rest therefore gives no start-up transient whatever its offset (gravity,
  sensor bias). This is the assumption of the ISO 8041-1 reference signals (tone bursts and
  shocks that start from rest) and of every record made by ``sbhm.simulate``.
* ``"periodic"``: the record is one period of a periodic signal: the state is the periodic
  steady state, the one the filter ends in after the record when it started in it. Exact for a
  record of whole periods (a test signal, a machine at constant speed cut at matching points):
  the filter then sees the record's own end as its past. For random vibration cut at an
  arbitrary instant neither start is right (docs/criteria.md: record 2 s more and drop them).
* ``"zero"``: a zero state (the input was 0 before the record); for chunked processing.

:func:`start_warning` tells when ``"rest"`` is doubtful (docs/criteria.md gives the rule).

Units: frequency in Hz, angular frequency in rad/s, time in s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Literal, cast

import numpy as np
from scipy import signal as _sps

from sbhm._checks import finite
from sbhm.errors import InputError

#: 2π.
TWO_PI = 2.0 * math.pi

#: One analog second-order factor ``gain·(b2 s² + b1 s + b0)/(a2 s² + a1 s + a0)`` as
#: ``(b, a, gain)``, ``b`` and ``a`` in powers of s, highest first.
Section = tuple[Sequence[float], Sequence[float], float]

#: Start-up conventions of :func:`filter_record` (module notes).
Initial = Literal["rest", "periodic", "zero"]
INITIAL_CHOICES: tuple[str, ...] = ("rest", "periodic", "zero")

#: Lowest rate at which :func:`filter_record` runs a filter [Hz] (module notes): the bilinear
#: realisations meet the ISO 8041-1 weighting tolerance (margin >= 0.085 of the factor) and the
#: ISO 2631-5 ±0.04 (error <= 0.0042) from this rate up. The project's choice.
MIN_INTERNAL_RATE_HZ = 1000.0

#: :func:`start_warning`: duration [s] of the straight-line fit that gives the initial slope
#: (at least 3 samples), and the two thresholds, as fractions of the record's own spread: the
#: project's choices (docs/criteria.md).
START_FIT_S = 0.010
START_LEVEL_RATIO = 0.25
START_SLOPE_RATIO = 0.25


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


class NotAtRestWarning(UserWarning):
    """A filtered record does not look as if it starts at rest (:func:`start_warning`)."""


def check_initial(initial: Any) -> Initial:
    """The start-up convention, one of :data:`INITIAL_CHOICES`, or :class:`InputError`."""
    if initial not in INITIAL_CHOICES:
        raise InputError(f"initial must be 'rest', 'periodic' or 'zero', got {initial!r}")
    return cast(Initial, initial)


def internal_factor(fs: float) -> int:
    """Upsampling factor ``L >= 1``: the smallest whole number with ``L·fs >= 1000`` Hz."""
    return max(1, int(math.ceil(MIN_INTERNAL_RATE_HZ / fs * (1.0 - 1e-12))))


def periodic_state(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Initial state ``z0`` of ``sosfilt`` for which the state after ``x`` is ``z0`` again.

    The state after ``n`` samples is ``M z0 + z_f``, ``z_f`` the state reached from zero and
    ``M = M1^n`` the free map (``M1`` the one-step map, found by stepping each unit state once
    with zero input). ``z0 = (I − M)^{-1} z_f``; ``I − M`` is regular because every pole lies
    inside the unit circle.
    """
    n_sec = sos.shape[0]
    k = 2 * n_sec
    _, zf = _sps.sosfilt(sos, x, zi=np.zeros((n_sec, 2)))
    basis = np.zeros((n_sec, k, 2))
    for m in range(k):
        basis[m // 2, m, m % 2] = 1.0
    _, step = _sps.sosfilt(sos, np.zeros((k, 1)), axis=-1, zi=basis)
    m1 = np.transpose(step, (0, 2, 1)).reshape(k, k)  # column m: the state after one step from unit state m
    free = np.linalg.matrix_power(m1, x.size)
    z0 = np.linalg.solve(np.eye(k) - free, np.asarray(zf).reshape(k))
    return z0.reshape(n_sec, 2)


def filter_record(sos_at: Callable[[float], np.ndarray], x: np.ndarray, fs: float, initial: str, dc_gain: float) -> np.ndarray:
    """Run the filter whose sections at rate ``r`` are ``sos_at(r)`` over the record ``x``
    sampled at ``fs`` [Hz], at the internal rate ``L·fs`` (module notes), with start-up
    ``initial``; ``dc_gain`` is the filter's gain at 0 Hz. Returns the output at the input's
    sample instants (same length).

    A constant is taken out before the resampling and its exact response (``dc_gain`` times it)
    put back: the first sample for ``"rest"``, the mean for ``"periodic"``; so an offset such as
    gravity passes exactly, not through the upsampling filter's ripple.
    """
    factor = internal_factor(fs)
    sos = sos_at(fs * factor)
    offset = float(x[0]) if initial == "rest" else float(np.mean(x)) if initial == "periodic" else 0.0
    u = x - offset
    if factor > 1:
        pad = "wrap" if initial == "periodic" else "edge" if initial == "rest" else "constant"
        u = _sps.resample_poly(u, factor, 1, padtype=pad)
    if initial == "periodic":
        y, _ = _sps.sosfilt(sos, u, zi=periodic_state(sos, u))
    else:  # "rest" (state at rest at the offset, which is taken out) or "zero"
        y = _sps.sosfilt(sos, u)
    return np.asarray(y)[::factor] + dc_gain * offset


def start_warning(x: np.ndarray, fs: float, what: str) -> str | None:
    """A sentence when the record ``x`` [any unit, sampled at ``fs`` Hz] does not look as if it
    starts at rest, else ``None``.

    The rule (the project's, docs/criteria.md): with ``σ`` the record's standard deviation,
    the first sample is more than ``START_LEVEL_RATIO·σ`` (0.25 σ) from the record's mean, or the
    initial slope (least-squares line over the first ``START_FIT_S`` = 10 ms, at least 3 samples)
    is more than ``START_SLOPE_RATIO`` (0.25) times the r.m.s. of the same slope estimate over
    the whole record. A record of stationary vibration cut at a random instant trips it with
    probability about 97 % (value and slope are then two independent normal variables); a
    record whose first 10 ms are at rest never does; an event that begins at the very first
    sample looks like a record cut in the middle of motion and trips it too.
    """
    sigma = float(np.std(x))
    if not sigma > 0.0:
        return None
    level = abs(float(x[0]) - float(np.mean(x))) / sigma
    n = max(3, int(round(START_FIT_S * fs)))
    slope_ratio = 0.0
    if x.size > n:
        k = np.arange(n) - 0.5 * (n - 1)
        kernel = k / float(np.sum(k * k))  # least-squares slope per sample
        slopes = np.correlate(x, kernel, mode="valid")
        rms = float(np.sqrt(np.mean(slopes * slopes)))
        slope_ratio = abs(float(slopes[0])) / rms if rms > 0.0 else 0.0
    if level <= START_LEVEL_RATIO and slope_ratio <= START_SLOPE_RATIO:
        return None
    return (
        f"{what}: the record does not start at rest (first sample {level:.2f} standard deviations from the mean, "
        f"initial slope {slope_ratio:.2f} times its r.m.s.), so the filter's start-up transient (1-2 s) enters the result; "
        "record 2 s more before the part of interest and drop them, use initial='periodic' for a record of whole periods, "
        "or check_start=False for one known to start at rest"
    )


__all__ = [
    "INITIAL_CHOICES",
    "MIN_INTERNAL_RATE_HZ",
    "NotAtRestWarning",
    "START_FIT_S",
    "START_LEVEL_RATIO",
    "START_SLOPE_RATIO",
    "Initial",
    "Section",
    "TWO_PI",
    "bilinear_section",
    "check_initial",
    "evaluate_sections",
    "filter_record",
    "frequencies",
    "internal_factor",
    "periodic_state",
    "positive_rate",
    "sampling_rate",
    "start_warning",
]
