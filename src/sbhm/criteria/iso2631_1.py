"""Whole-body vibration: ISO 2631-1:1997 frequency weightings and metrics (docs/criteria.md).

:func:`weighting_response` (the exact analog weighting), :func:`weighting_sos` and
:func:`weight` (its time-domain realisation), :func:`running_rms` and
:func:`vibration_metrics` (weighted r.m.s. ``a_w``, MTVV, VDV, crest factor).

Conventions
-----------
* Accelerations in m/s², time in s, frequency in Hz.
* Time-domain filters are the bilinear transform of the analog filters, one second-order section
  per analog factor, all prewarped at one frequency ``f_p``: the frequency of the filter's
  maximum gain (:data:`PREWARP_HZ`). The digital response is then the analog one on the warped
  axis ``f_a = f_p·tan(π f/fs)/tan(π f_p/fs)``: exact (magnitude and phase) at 0 and at ``f_p``,
  and the waveform error in the main band is second order in f/fs. (Prewarping each factor at its
  own corner instead would make the 100 Hz corner exact but shift every in-band frequency of the
  low-pass factor by a few per cent, i.e. a phase error of ~1 % at 20–30 Hz for fs = 1000 Hz;
  it was tried and rejected.) They run as one ``scipy.signal.sosfilt`` pass over the whole array
  (O(n) time, one output array of memory); :func:`weighting_sos` gives the sections for chunked
  use with ``sosfilt(..., zi=...)``.
* **Start-up**: by default (``initial="steady"``) each filter starts in the steady state it would
  have reached had the input been constant and equal to its first sample forever before the
  record (``scipy.signal.sosfilt_zi`` scaled by the first sample). A record that starts at rest
  therefore produces no start-up transient, whatever its offset (gravity, sensor bias).
  ``initial="zero"`` starts from a zero state (the input is taken as 0 before the record).

References
----------
.. [1] ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 1: General requirements. Annex A (weighting definitions),
   Table 3 (weighting factors), §6.3 (running r.m.s., MTVV, VDV), §6.2.1 (crest factor).
.. [2] ISO 8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1,
   Table (weighting parameters f1 … Q6; same values as [1]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sbhm._checks import finite, series
from sbhm.criteria.filtering import (
    TWO_PI,
    bilinear_section,
    check_initial,
    evaluate_sections,
    frequencies,
    positive_rate,
    run_sos,
    sampling_rate,
)
from sbhm.errors import InputError

__all__ = [
    "WEIGHTINGS",
    "MIN_FS_WEIGHTING",
    "PREWARP_HZ",
    "WeightingParameters",
    "VibrationMetrics",
    "weighting_response",
    "weighting_sos",
    "weight",
    "running_rms",
    "vibration_metrics",
]

# ISO 2631-1:1997 frequency weightings
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of one ISO 2631-1 frequency weighting (Annex A of [1]; Table of [2]).

    ``f5 = f6 = None`` means no upward step (``Hs = 1``). Frequencies in Hz.
    """

    name: str
    f1: float  # band-limiting high-pass corner
    q1: float
    f2: float  # band-limiting low-pass corner
    q2: float
    f3: float  # acceleration-velocity transition: zero
    f4: float  # acceleration-velocity transition: pole pair
    q4: float
    f5: float | None  # upward step: zero pair
    q5: float | None
    f6: float | None  # upward step: pole pair
    q6: float | None


_Q_BUTTER = 1.0 / math.sqrt(2.0)

#: The weightings implemented: ``"k"`` (Wk, vertical z, seated/standing/recumbent health and
#: comfort) and ``"d"`` (Wd, horizontal x and y). ISO 2631-1:1997 Annex A; docs/criteria.md.
WEIGHTINGS: dict[str, WeightingParameters] = {
    "k": WeightingParameters("Wk", 0.4, _Q_BUTTER, 100.0, _Q_BUTTER, 12.5, 12.5, 0.63,
                             2.37, 0.91, 3.35, 0.91),
    "d": WeightingParameters("Wd", 0.4, _Q_BUTTER, 100.0, _Q_BUTTER, 2.0, 2.0, 0.63,
                             None, None, None, None),
}

#: Lowest sampling rate accepted by :func:`weight` [Hz]: 2.5·f2 with f2 = 100 Hz, the
#: band-limiting low-pass corner (the project's rule: the Nyquist frequency, 125 Hz, then lies
#: above the corner). Even at 250 Hz the realisation follows the analog weighting within 1 % only up
#: to about 15 Hz; see :func:`weight` for the band of validity at each rate.
MIN_FS_WEIGHTING = 250.0

#: Prewarp frequency of each time-domain filter [Hz]: the frequency of its maximum gain
#: (computed from the exact responses: Wk 1.0545 at 6.17 Hz, Wd 1.0126 at 1.09 Hz).
PREWARP_HZ: dict[str, float] = {"k": 6.17, "d": 1.09}


def _params(weighting: str) -> WeightingParameters:
    key = weighting.lower() if isinstance(weighting, str) else weighting
    if isinstance(key, str) and key.startswith("w"):
        key = key[1:]
    if key not in WEIGHTINGS:
        raise InputError(f"weighting must be 'k' (Wk, vertical) or 'd' (Wd, horizontal), got {weighting!r}")
    return WEIGHTINGS[key]


def _analog_weighting_sections(p: WeightingParameters) -> list[tuple[list[float], list[float], float]]:
    """Analog factors of the weighting as ``(b, a, gain)``, b and a in powers of s
    (highest first), each factor being ``gain * b(s)/a(s)``.

    ISO 2631-1:1997 Annex A (docs/criteria.md), with ω_i = 2π f_i:
    Hh = s²/(s² + ω1 s/Q1 + ω1²); Hl = ω2²/(s² + ω2 s/Q2 + ω2²);
    Ht = (1 + s/ω3)/(1 + s/(Q4 ω4) + (s/ω4)²);
    Hs = (ω5/ω6)²·(1 + s/(Q5 ω5) + (s/ω5)²)/(1 + s/(Q6 ω6) + (s/ω6)²).
    """
    w1, w2, w3, w4 = (TWO_PI * f for f in (p.f1, p.f2, p.f3, p.f4))
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / p.q1, w1 * w1], 1.0),  # high-pass
        ([0.0, 0.0, w2 * w2], [1.0, w2 / p.q2, w2 * w2], 1.0),  # low-pass
        ([0.0, 1.0 / w3, 1.0], [1.0 / (w4 * w4), 1.0 / (p.q4 * w4), 1.0], 1.0),  # a-v
    ]
    if p.f5 is not None and p.q5 is not None and p.f6 is not None and p.q6 is not None:
        w5, w6 = TWO_PI * p.f5, TWO_PI * p.f6
        sections.append(
            ([1.0 / (w5 * w5), 1.0 / (p.q5 * w5), 1.0], [1.0 / (w6 * w6), 1.0 / (p.q6 * w6), 1.0],
             (w5 / w6) ** 2)
        )
    return sections


def weighting_response(f_hz, weighting: str = "k") -> np.ndarray:
    """Exact (analog) complex frequency response of an ISO 2631-1 weighting.

    Parameters
    ----------
    f_hz : float or array_like
        Frequencies [Hz], >= 0.
    weighting : {"k", "d"}
        ``"k"``: Wk (vertical, z); ``"d"``: Wd (horizontal, x and y).

    Returns
    -------
    numpy.ndarray
        Complex response ``H(j 2π f)`` (same shape as ``f_hz``); ``abs()`` of it is the weighting
        factor of ISO 2631-1:1997 Table 3 (which lists it ×1000 at the nominal one-third-octave
        band centres).

    References
    ----------
    ISO 2631-1:1997 Annex A; ISO 8041-1:2017 (parameters); docs/criteria.md.
    """
    p = _params(weighting)
    f = frequencies(f_hz)
    return evaluate_sections(_analog_weighting_sections(p), f)


def weighting_sos(fs: float, weighting: str = "k") -> np.ndarray:
    """Second-order sections of the time-domain ISO 2631-1 weighting at sampling rate ``fs``.

    One section per analog factor (high-pass, low-pass, a-v transition, upward step for Wk),
    bilinear transform, all prewarped at ``PREWARP_HZ[weighting]`` (Wk 6.17 Hz, Wd 1.09 Hz, the
    frequencies of maximum gain), where the response is exact; so is DC. Use with
    ``scipy.signal.sosfilt`` (and its ``zi`` for chunked, streaming processing).

    Raises
    ------
    InputError
        ``fs < MIN_FS_WEIGHTING`` (250 Hz) or not a positive finite number.
    """
    p = _params(weighting)
    fs = sampling_rate(fs, MIN_FS_WEIGHTING, f"the ISO 2631-1 {p.name} weighting (2.5 x its 100 Hz band limit)")
    wp = TWO_PI * PREWARP_HZ[p.name[1:]]
    rows = [bilinear_section(b, a, g, wp, fs) for b, a, g in _analog_weighting_sections(p)]
    return np.vstack(rows)


def weight(signal, fs: float, weighting: str = "k", *, initial: Literal["steady", "zero"] = "steady") -> np.ndarray:
    """Frequency-weight an acceleration record with ISO 2631-1 Wk or Wd (time domain).

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s²], uniformly sampled, 1-D, finite, at least 2 samples. An offset
        (gravity, bias) is rejected by the weighting itself (zero DC gain) and, with
        ``initial="steady"``, produces no start-up transient.
    fs : float
        Sampling rate [Hz], >= ``MIN_FS_WEIGHTING`` = 250 Hz.
    weighting : {"k", "d"}
        Wk (vertical) or Wd (horizontal).
    initial : {"steady", "zero"}
        Start-up handling (see the module notes).

    Returns
    -------
    numpy.ndarray
        Weighted acceleration ``a_w(t)`` [m/s²], same length.

    Notes
    -----
    Discretisation error: the bilinear transform maps the whole analog frequency axis onto
    0 … fs/2, so the digital weighting falls to exactly 0 at fs/2 where the analog one does not;
    the error grows towards fs/2 and, above the prewarp frequency, is a loss (digital below
    analog). Magnitude error against :func:`weighting_response` for this implementation
    (Wk / Wd):

    ==========  ===============  ==============  ==============  ==============
    fs [Hz]     10 Hz            20 Hz           50 Hz           80 Hz
    ==========  ===============  ==============  ==============  ==============
    250         0.10 / 0.53 %    1.8 / 2.1 %     15.5 %          59 %
    500         0.02 / 0.13 %    0.44 / 0.53 %   3.7 %           14 %
    1000        0.006 / 0.03 %   0.11 / 0.13 %   0.9 %           3.4 %
    2000        < 0.01 %         0.03 %          0.23 %          0.8 %
    5000        < 0.01 %         < 0.01 %        0.04 %          0.13 %
    ==========  ===============  ==============  ==============  ==============

    The complex error (phase included) is larger, e.g. Wk at fs = 1000 Hz: 0.02 % at 10 Hz,
    0.16 % at 20 Hz, 1.25 % at 50 Hz, 4.5 % at 80 Hz (at fs = 250 Hz: 0.36 %, 2.5 %, 21 %, 72 %).
    Below 5 Hz the magnitude error is under 0.15 % at every accepted rate. Band of validity within 1 %
    in magnitude (and in complex value): up to 16 / 14 Hz (14 / 13 Hz) at fs = 250 Hz,
    28 / 27 Hz (25 / 26 Hz) at 500 Hz, 51 Hz (46 Hz) at 1000 Hz, 85 Hz (77 Hz) at 2000 Hz: the
    whole 0.5–80 Hz band of the standard needs fs ≈ 2000 Hz or more. Sampling rates below
    ``MIN_FS_WEIGHTING`` = 250 Hz are refused.

    References
    ----------
    ISO 2631-1:1997 Annex A; ISO 8041-1:2017; docs/criteria.md.
    """
    x = series("signal", signal)
    sos = weighting_sos(fs, weighting)
    return run_sos(sos, x, check_initial(initial))


# ---------------------------------------------------------------------------------------------
# ISO 2631-1 metrics
# ---------------------------------------------------------------------------------------------


def running_rms(a_w, fs: float, tau: float = 1.0) -> np.ndarray:
    """Running r.m.s. with **linear** integration, ISO 2631-1:1997 §6.3.1 equation (2).

    ``a_w(t0) = [ (1/τ) ∫_{t0−τ}^{t0} a_w²(t) dt ]^{1/2}``, evaluated for every sample ``t0`` at
    which a full window of ``m = round(τ·fs)`` samples is available (``len(a_w) − m + 1``
    values; element ``k`` covers samples ``k … k+m−1``). Computed with a cumulative sum: O(n).

    Raises
    ------
    InputError
        ``tau`` not positive, or the record is shorter than ``τ``.
    """
    x = series("a_w", a_w)
    fs = positive_rate(fs)
    tau = _tau(tau, fs)
    m = int(round(tau * fs))
    if x.size < m:
        raise InputError(
            f"record is {x.size / fs:g} s long, shorter than the running r.m.s. integration time tau = {tau:g} s"
        )
    c = np.concatenate(([0.0], np.cumsum(x * x)))
    ms = (c[m:] - c[:-m]) / m
    return np.sqrt(np.maximum(ms, 0.0))


def _tau(tau, fs: float) -> float:
    t = finite("integration time tau [s]", tau, minimum=0.0, strict=True)
    if round(t * fs) < 1:
        raise InputError(f"integration time tau = {t:g} s is shorter than one sample at fs = {fs:g} Hz")
    return t


@dataclass(frozen=True)
class VibrationMetrics:
    """ISO 2631-1:1997 metrics of one weighted acceleration record (SI units).

    Attributes
    ----------
    a_w : float
        Weighted r.m.s. acceleration over the whole record [m/s²] (§6.1, eq. 1).
    mtvv : float
        Maximum transient vibration value: maximum of the linear running r.m.s. with
        integration time ``tau`` [m/s²] (§6.3.1, eqs. 2 and 4).
    vdv : float
        Fourth-power vibration dose value ``(∫ a_w⁴ dt)^{1/4}`` [m/s^1.75] (§6.3.2, eq. 5),
        the integral as the rectangle sum ``Σ a_w⁴ / fs``.
    crest_factor : float
        ``max|a_w| / a_w`` (§6.2.1); NaN when ``a_w = 0``.
    duration : float
        Record duration ``n / fs`` [s] (each sample stands for one interval 1/fs).
    mtvv_time : float
        End time of the 1-s window giving the MTVV [s from the first sample, = (k+m−1)/fs].
    weighting : str
        ``"k"``, ``"d"`` or ``"none"`` (signal taken as already weighted).
    fs, tau : float
        Sampling rate [Hz] and running r.m.s. integration time [s].
    weighted : numpy.ndarray
        The weighted signal ``a_w(t)`` (not part of ``repr`` or equality).
    """

    a_w: float
    mtvv: float
    vdv: float
    crest_factor: float
    duration: float
    mtvv_time: float
    weighting: str
    fs: float
    tau: float
    weighted: np.ndarray = field(repr=False, compare=False)

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w; ISO 2631-1 §6.3.3 suggests the additional methods matter above 1.5."""
        return self.mtvv / self.a_w if self.a_w > 0 else math.nan

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w · T^{1/4}); ISO 2631-1 §6.3.3 suggests the additional methods matter above 1.75."""
        return self.vdv / (self.a_w * self.duration ** 0.25) if self.a_w > 0 else math.nan


def vibration_metrics(
    signal,
    fs: float,
    weighting: str | None = "k",
    *,
    tau: float = 1.0,
    initial: Literal["steady", "zero"] = "steady",
) -> VibrationMetrics:
    """ISO 2631-1:1997 evaluation of one acceleration record: a_w, MTVV, VDV, crest factor.

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s²], uniformly sampled, 1-D, finite.
    fs : float
        Sampling rate [Hz]; >= 250 Hz when a weighting is applied (see :func:`weight`).
    weighting : {"k", "d", None}
        Weighting applied first; ``None`` takes ``signal`` as already weighted (any fs > 0).
    tau : float
        Running r.m.s. integration time [s]; the standard's value is 1 s (default). The record
        must be at least ``tau`` long.
    initial : {"steady", "zero"}
        Filter start-up (module notes).

    Returns
    -------
    VibrationMetrics

    Notes
    -----
    MTVV uses the linear integration of §6.3.1 eq. (2) (the standard also allows exponential
    integration, eq. (3); it is not used here) over full windows only.

    References
    ----------
    ISO 2631-1:1997 §6.1, §6.2.1, §6.3.1, §6.3.2.
    """
    x = series("signal", signal)
    if weighting is None:
        fs = positive_rate(fs)
        aw = x
        wname = "none"
    else:
        p = _params(weighting)
        aw = weight(x, fs, weighting, initial=initial)
        fs = float(fs)
        wname = p.name[1:]
    tau = _tau(tau, fs)
    rr = running_rms(aw, fs, tau)  # raises if the record is shorter than tau
    m = int(round(tau * fs))
    k = int(np.argmax(rr))
    n = aw.size
    a_rms = float(np.sqrt(np.mean(aw * aw)))
    vdv = float((np.sum(aw ** 4) / fs) ** 0.25)
    peak = float(np.max(np.abs(aw)))
    crest = peak / a_rms if a_rms > 0 else math.nan
    return VibrationMetrics(
        a_w=a_rms,
        mtvv=float(rr[k]),
        vdv=vdv,
        crest_factor=crest,
        duration=n / fs,
        mtvv_time=(k + m - 1) / fs,
        weighting=wname,
        fs=fs,
        tau=tau,
        weighted=aw,
    )


# ---------------------------------------------------------------------------------------------
