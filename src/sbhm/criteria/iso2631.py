"""Whole-body vibration and repeated-shock criteria: ISO 2631-1:1997 and ISO 2631-5:2018.

ISO 2631-1:1997 (vibration)
    :func:`weighting_response` (the exact analog weighting), :func:`weighting_sos` and
    :func:`weight` (its time-domain realisation), :func:`running_rms` and
    :func:`vibration_metrics` (weighted r.m.s. ``a_w``, MTVV, VDV, crest factor).

ISO 2631-5:2018 (repeated shocks, vertical axis only)
    :func:`spine_response_function` (exact analog seat-to-spine transfer function),
    :func:`spine_sos` and :func:`spine_response` (its time-domain realisation),
    :func:`positive_peaks`, the formula functions :func:`acceleration_dose`,
    :func:`daily_dose`, :func:`risk_factor`, :func:`injury_probability`, and
    :func:`iso2631_5` which chains them.

Conventions
-----------
* Accelerations in m/s², time in s, frequency in Hz, stress in MPa.
* The vertical signal is **positive upward** (docs/physics.md §1; ISO basicentric z, buttocks → head),
  so a positive spine response is **compression** of the spine.
* Time-domain filters are the bilinear transform of the analog filters, one second-order section
  per analog factor, all prewarped at one frequency ``f_p``: the frequency of the filter's
  maximum gain (:data:`PREWARP_HZ`). The digital response is then the analog one on the warped
  axis ``f_a = f_p·tan(π f/fs)/tan(π f_p/fs)``: exact (magnitude and phase) at 0 and at ``f_p``,
  and the waveform error in the main band is second order in f/fs. (Prewarping each factor at its
  own corner instead would make the 100 Hz corner exact but shift every in-band frequency of the
  low-pass factor by a few per cent, i.e. a phase error of ~1 % at 20–30 Hz for fs = 1000 Hz;
  it was tried and rejected.) They run as one ``scipy.signal.sosfilt`` pass over the whole array
  (O(n) time, one output array of memory); :func:`weighting_sos` / :func:`spine_sos` give the
  sections for chunked use with ``sosfilt(..., zi=...)``.
* **Start-up**: by default (``initial="steady"``) each filter starts in the steady state it would
  have reached had the input been constant and equal to its first sample forever before the
  record (``scipy.signal.sosfilt_zi`` scaled by the first sample). A record that starts at rest
  therefore produces no start-up transient, whatever its offset (gravity, sensor bias).
  ``initial="zero"`` starts from a zero state (the input is taken as 0 before the record).

Facts and formulas: ``docs/criteria.md``.

References
----------
.. [1] ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 1: General requirements. Annex A (weighting definitions),
   Table 3 (weighting factors), §6.3 (running r.m.s., MTVV, VDV), §6.2.1 (crest factor).
.. [2] ISO 8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1,
   Table (weighting parameters f1 … Q6; same values as [1]).
.. [3] ISO 2631-5:2018, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 5: Method for evaluation of vibration containing multiple shocks.
.. [4] ISO 2631-5:2004 (first edition), Annex C (risk factor R and static stress, 0.25 MPa).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy import signal as _sps

from sbhm._checks import finite, series
from sbhm.errors import InputError

__all__ = [
    "WEIGHTINGS",
    "MIN_FS_WEIGHTING",
    "MIN_FS_SPINE",
    "MIN_DURATION_SPINE",
    "PREWARP_HZ",
    "SPINE_ZERO",
    "SPINE_POLES",
    "SEX_CONSTANTS",
    "WeightingParameters",
    "SexConstants",
    "VibrationMetrics",
    "SpineDose",
    "weighting_response",
    "weighting_sos",
    "weight",
    "running_rms",
    "vibration_metrics",
    "spine_response_function",
    "spine_sos",
    "spine_response",
    "positive_peaks",
    "acceleration_dose",
    "daily_dose",
    "risk_factor",
    "injury_probability",
    "iso2631_5",
]

_TWO_PI = 2.0 * math.pi
_INITIAL = ("steady", "zero")


# ---------------------------------------------------------------------------------------------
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
#: (computed from the exact responses: Wk 1.0545 at 6.17 Hz, Wd 1.0126 at 1.09 Hz, spine model
#: 1.586 at 4.71 Hz).
PREWARP_HZ: dict[str, float] = {"k": 6.17, "d": 1.09, "spine": 4.71}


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
    w1, w2, w3, w4 = (_TWO_PI * f for f in (p.f1, p.f2, p.f3, p.f4))
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / p.q1, w1 * w1], 1.0),  # high-pass
        ([0.0, 0.0, w2 * w2], [1.0, w2 / p.q2, w2 * w2], 1.0),  # low-pass
        ([0.0, 1.0 / w3, 1.0], [1.0 / (w4 * w4), 1.0 / (p.q4 * w4), 1.0], 1.0),  # a-v
    ]
    if p.f5 is not None:
        w5, w6 = _TWO_PI * p.f5, _TWO_PI * p.f6
        sections.append(
            ([1.0 / (w5 * w5), 1.0 / (p.q5 * w5), 1.0], [1.0 / (w6 * w6), 1.0 / (p.q6 * w6), 1.0],
             (w5 / w6) ** 2)
        )
    return sections


def _eval_sections(sections, f_hz: np.ndarray) -> np.ndarray:
    s = 1j * _TWO_PI * f_hz
    h = np.ones_like(s)
    for b, a, gain in sections:
        h = h * gain * np.polyval(b, s) / np.polyval(a, s)
    return h


def _frequencies(f_hz) -> np.ndarray:
    try:
        f = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise InputError("frequency f_hz must be numbers [Hz]") from None
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequency f_hz must be finite and >= 0 [Hz]")
    return f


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
    f = _frequencies(f_hz)
    return _eval_sections(_analog_weighting_sections(p), f)


def _bilinear_prewarped(b, a, gain: float, w_p: float, fs: float) -> np.ndarray:
    """Second-order analog section ``gain·(b2 s² + b1 s + b0)/(a2 s² + a1 s + a0)`` to a digital
    biquad by the bilinear transform prewarped at ``w_p`` [rad/s], 0 < w_p < π fs:
    ``s = c (1 − z⁻¹)/(1 + z⁻¹)`` with ``c = w_p / tan(w_p / (2 fs))``, so that the digital
    response at ``w_p`` equals the analog one exactly. Returns one SOS row ``[b0 b1 b2 1 a1 a2]``.
    """
    c = w_p / math.tan(w_p / (2.0 * fs))
    b2, b1, b0 = (float(x) for x in b)
    a2, a1, a0 = (float(x) for x in a)
    c2 = c * c
    num = np.array([b2 * c2 + b1 * c + b0, 2.0 * (b0 - b2 * c2), b2 * c2 - b1 * c + b0]) * gain
    den = np.array([a2 * c2 + a1 * c + a0, 2.0 * (a0 - a2 * c2), a2 * c2 - a1 * c + a0])
    return np.concatenate([num / den[0], den / den[0]])


def _check_fs(fs, minimum: float, what: str) -> float:
    x = _fs_number(fs)
    if x < minimum:
        raise InputError(f"sampling rate fs must be >= {minimum:g} Hz for {what}, got {x:g} Hz")
    return x


def _fs_number(fs) -> float:
    return finite("sampling rate fs [Hz]", fs, minimum=0.0, strict=True)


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
    fs = _check_fs(fs, MIN_FS_WEIGHTING, f"the ISO 2631-1 {p.name} weighting (2.5 x its 100 Hz band limit)")
    wp = _TWO_PI * PREWARP_HZ[p.name[1:]]
    rows = [_bilinear_prewarped(b, a, g, wp, fs) for b, a, g in _analog_weighting_sections(p)]
    return np.vstack(rows)


def _initial(initial: str) -> str:
    if initial not in _INITIAL:
        raise InputError(f"initial must be 'steady' or 'zero', got {initial!r}")
    return initial


def _sosfilt(sos: np.ndarray, x: np.ndarray, initial: str) -> np.ndarray:
    if initial == "steady":
        zi = _sps.sosfilt_zi(sos) * x[0]
        y, _ = _sps.sosfilt(sos, x, zi=zi)
        return y
    return _sps.sosfilt(sos, x)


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
    return _sosfilt(sos, x, _initial(initial))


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
    fs = _fs_number(fs)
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
        fs = _fs_number(fs)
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
# ISO 2631-5:2018 seat-to-spine model and dose
# ---------------------------------------------------------------------------------------------

#: Zero of the z-axis seat-to-spine transfer function, (ω [rad/s], ζ). ISO 2631-5:2018; docs/criteria.md.
SPINE_ZERO: tuple[float, float] = (34.0, 0.35)
#: Pole pairs of the z-axis seat-to-spine transfer function, (ω [rad/s], ζ). ISO 2631-5:2018;
#: docs/criteria.md.
SPINE_POLES: tuple[tuple[float, float], ...] = (
    (31.0, 0.21),
    (230.0, 0.88),
    (260.0, 0.80),
    (320.0, 0.40),
    (380.0, 0.75),
    (420.0, 0.65),
)

#: Lowest sampling rate accepted for the spine model [Hz]. The fastest pole pair (420 rad/s,
#: 66.8 Hz) must lie below the Nyquist frequency for a sampled record to carry the model's
#: dynamics at all (fs > 133.7 Hz), and 160 Hz is, to the project's knowledge, the rate at which
#: ISO 2631-5:2004 ran its spine model, so records made for either edition are accepted. At 160 Hz the realisation is coarse (within
#: 1 % in complex value only up to 10 Hz; Dz of 20-ms shocks 12 % low, see
#: :func:`spine_response`); the project recommends fs >= 1000 Hz.
MIN_FS_SPINE = 160.0

#: Shortest record accepted by :func:`iso2631_5` [s]: one period of the lowest spine mode,
#: 2π/31 rad/s ≈ 0.203 s (the project's choice: a shorter record cannot contain a full response).
MIN_DURATION_SPINE = _TWO_PI / SPINE_POLES[0][0]


def _spine_sections() -> list[tuple[list[float], list[float], float]]:
    """Analog factors of the spine model, ``(b, a, gain)``.

    ``H(s) = K (s² + 2ζ_z ω_z s + ω_z²) / Π_i (s² + 2ζ_i ω_i s + ω_i²)`` with
    ``K = Π ω_i² / ω_z²`` (unit DC gain), distributed as: section 1 = zero / first pole pair,
    normalised to unit DC gain; sections 2–6 = ``ω_i² / (s² + 2ζ_i ω_i s + ω_i²)``.
    """
    wz, zz = SPINE_ZERO
    sections = []
    for i, (w, z) in enumerate(SPINE_POLES):
        den = [1.0, 2.0 * z * w, w * w]
        if i == 0:
            num = [1.0, 2.0 * zz * wz, wz * wz]
            gain = (w * w) / (wz * wz)
        else:
            num = [0.0, 0.0, w * w]
            gain = 1.0
        sections.append((num, den, gain))
    return sections


def spine_response_function(f_hz) -> np.ndarray:
    """Exact (analog) complex response of the ISO 2631-5:2018 z-axis seat-to-spine model.

    ``H(s) = K (s² + 2·0.35·34 s + 34²) / Π_i (s² + 2ζ_i ω_i s + ω_i²)``, poles (ω_i, ζ_i) =
    (31, 0.21), (230, 0.88), (260, 0.80), (320, 0.40), (380, 0.75), (420, 0.65) rad/s, and
    ``K = Π ω_i² / 34²`` so that ``H(0) = 1``.

    The gain is **the project's decision**: docs/criteria.md gives only the zero and poles. Unit DC gain
    means that for slow motion the spine moves with the seat (rigid-body limit), the only value
    for which a spine *acceleration* response reduces to the seat acceleration quasi-statically;
    check it against the standard's text before relying on absolute dose values.
    """
    f = _frequencies(f_hz)
    return _eval_sections(_spine_sections(), f)


def spine_sos(fs: float) -> np.ndarray:
    """Second-order sections of the time-domain spine model (bilinear, all sections prewarped at
    ``PREWARP_HZ["spine"]`` = 4.71 Hz, the resonance peak). Raises :class:`InputError` for
    ``fs < MIN_FS_SPINE`` (160 Hz)."""
    fs = _check_fs(fs, MIN_FS_SPINE, "the ISO 2631-5 spine model (its 420 rad/s pole needs fs > 134 Hz)")
    wp = _TWO_PI * PREWARP_HZ["spine"]
    return np.vstack([_bilinear_prewarped(b, a, g, wp, fs) for b, a, g in _spine_sections()])


def spine_response(signal, fs: float, *, initial: Literal["steady", "zero"] = "steady") -> np.ndarray:
    """Spine acceleration response [m/s²] to a vertical seat acceleration (time domain).

    No mean removal here (:func:`iso2631_5` does it). Positive = compression.

    Notes
    -----
    Discretisation error against :func:`spine_response_function` for this implementation,
    magnitude | complex (phase included); exact at 0 and at the 4.71 Hz prewarp frequency:

    ==========  ================  ===============  ===============  ===============
    fs [Hz]     10 Hz             20 Hz            30 Hz            40 Hz
    ==========  ================  ===============  ===============  ===============
    160         0.18 | 1.2 %      2.1 | 15 %       15 | 58 %        57 | 110 %
    250         0.07 | 0.5 %      0.8 | 6 %        5.5 | 23 %       22 | 55 %
    500         0.02 | 0.12 %     0.2 | 1.5 %      1.3 | 5.6 %      5.2 | 14 %
    1000        0.005 | 0.03 %    0.05 | 0.4 %     0.3 | 1.4 %      1.3 | 3.5 %
    2000        < 0.01 %          0.01 | 0.09 %    0.08 | 0.35 %    0.3 | 0.9 %
    ==========  ================  ===============  ===============  ===============

    The model's gain stays near 1 up to about 25 Hz (|H| = 0.71 at 20 Hz), so short shocks
    need high rates. Effect on Dz of two 30 m/s² half-sine shocks, against fs = 20 kHz (input
    sampling and filter together): 20-ms shocks −12 % at 160 Hz, −5 % at 250 Hz, −1.8 % at
    500 Hz, −0.3 % at 1000 Hz; 50-ms shocks within 0.7 % from 160 Hz. Use fs >= 1000 Hz for
    shocks shorter than about 50 ms.
    """
    x = series("signal", signal)
    return _sosfilt(spine_sos(fs), x, _initial(initial))


def positive_peaks(response) -> np.ndarray:
    """Positive (compression) peaks of a response between successive zero crossings.

    Each maximal run of consecutive samples with ``response > 0`` contributes its maximum; a
    sample equal to 0 ends a run. Runs cut by the start or the end of the record count (the
    record's ends act as crossings). Negative excursions contribute nothing. O(n).
    """
    y = series("response", response)
    pos = y > 0.0
    if not pos.any():
        return np.zeros(0)
    d = np.diff(pos.astype(np.int8))
    starts = np.flatnonzero(d == 1) + 1
    if pos[0]:
        starts = np.concatenate(([0], starts))
    # The maximum over [start_i, start_{i+1}) is attained in the positive run that opens it:
    # the rest of that interval is <= 0.
    return np.maximum.reduceat(y, starts)


@dataclass(frozen=True)
class SexConstants:
    """Sex-specific ISO 2631-5:2018 constants (docs/criteria.md).

    ``mz`` [MPa per m/s²] converts the daily dose to the compressive stress dose; ``s_age``
    [MPa per year] is the loss of ultimate strength with age (``Su = 6.75 − s_age·age`` MPa);
    ``alpha``, ``beta`` are the Weibull parameters of ``P = 1 − exp(−(R/α)^β)``.
    """

    mz: float
    s_age: float
    alpha: float
    beta: float


#: ISO 2631-5:2018 constants per sex; docs/criteria.md.
SEX_CONSTANTS: dict[str, SexConstants] = {
    "male": SexConstants(mz=0.029, s_age=0.052, alpha=1.613, beta=2.799),
    "female": SexConstants(mz=0.025, s_age=0.039, alpha=0.959, beta=3.709),
}

#: Ultimate strength of the lumbar spine at age 0 [MPa] (``Su = 6.75 − s_age·age``); ISO 2631-5.
SU0_MPA = 6.75
#: Constant of the acceleration dose ``Dz = 1.07 (Σ A_i⁶)^{1/6}``; ISO 2631-5:2018, docs/criteria.md.
DZ_FACTOR = 1.07


def _sex(sex: str) -> SexConstants:
    if sex not in SEX_CONSTANTS:
        raise InputError(f"sex must be 'male' or 'female', got {sex!r}")
    return SEX_CONSTANTS[sex]


def acceleration_dose(peaks) -> float:
    """``Dz = 1.07 (Σ A_i⁶)^{1/6}`` [m/s²] over the positive spine-response peaks ``A_i``
    (ISO 2631-5:2018; docs/criteria.md). Zero for no peaks. Peaks must be finite and >= 0."""
    a = np.asarray(peaks, dtype=float).ravel()
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise InputError("peaks must be finite and >= 0 [m/s²]")
    if a.size == 0:
        return 0.0
    top = float(a.max())
    if top == 0.0:
        return 0.0
    # Scaled sixth-power sum: no overflow for large peaks.
    return DZ_FACTOR * top * float(np.sum((a / top) ** 6)) ** (1.0 / 6.0)


def daily_dose(dz: float, daily_exposure_s: float, measurement_s: float) -> float:
    """``Dzd = Dz (td/tm)^{1/6}`` [m/s²]: the dose of a measured period ``tm`` [s] scaled to a
    daily exposure ``td`` [s] (ISO 2631-5:2018; docs/criteria.md)."""
    dz = _positive("Dz [m/s²]", dz, allow_zero=True)
    td = _positive("daily_exposure_s", daily_exposure_s)
    tm = _positive("measurement_s", measurement_s)
    return dz * (td / tm) ** (1.0 / 6.0)


def _positive(name: str, value, *, allow_zero: bool = False) -> float:
    return finite(name, value, minimum=0.0, strict=not allow_zero)


def risk_factor(
    sd: float,
    *,
    sex: str = "male",
    days_per_year: float = 240,
    years: int = 40,
    start_age: float = 20.0,
    static_stress_mpa: float = 0.25,
) -> float:
    """Risk factor ``R = [Σ_{i=1}^{n} (Sd N^{1/6} / (Su_i − Sstat))⁶]^{1/6}``.

    ``Su_i = 6.75 − s_age (b + i)`` MPa is the ultimate strength in exposure year ``i`` at age
    ``b + i`` (``b = start_age``), ``N = days_per_year``, ``n = years``, ``Sstat`` the static
    stress (ISO 2631-5:2018; docs/criteria.md). Defaults: see :func:`iso2631_5`.

    Raises
    ------
    InputError
        Bad numbers, or an age at which ``Su_i <= Sstat`` (the formula has no meaning there).
    """
    c = _sex(sex)
    sd = _positive("Sd [MPa]", sd, allow_zero=True)
    n_days = _positive("days_per_year", days_per_year)
    if n_days > 366:
        raise InputError(f"days_per_year must be <= 366, got {n_days:g}")
    if isinstance(years, bool) or not isinstance(years, (int, np.integer)) or years < 1:
        raise InputError(f"years must be a whole number >= 1, got {years!r}")
    b = _positive("start_age [years]", start_age, allow_zero=True)
    sstat = _positive("static_stress_mpa", static_stress_mpa, allow_zero=True)
    ages = b + np.arange(1, int(years) + 1, dtype=float)
    margin = SU0_MPA - c.s_age * ages - sstat
    if np.any(margin <= 0.0):
        last = float(ages[-1])
        raise InputError(
            f"start_age + years = {last:g} years is too old: the ultimate strength 6.75 - {c.s_age:g} x age "
            f"falls to the static stress {sstat:g} MPa"
        )
    return float(np.sum((sd * n_days ** (1.0 / 6.0) / margin) ** 6) ** (1.0 / 6.0))


def injury_probability(r: float, *, sex: str = "male") -> float:
    """``P = 1 − exp(−(R/α)^β)`` with (α, β) = (1.613, 2.799) male, (0.959, 3.709) female
    (ISO 2631-5:2018; docs/criteria.md)."""
    c = _sex(sex)
    r = _positive("R", r, allow_zero=True)
    return float(-np.expm1(-((r / c.alpha) ** c.beta)))


@dataclass(frozen=True)
class SpineDose:
    """ISO 2631-5:2018 evaluation of one vertical seat-acceleration record.

    Attributes
    ----------
    dz : float
        Acceleration dose of the record [m/s²].
    dzd : float
        Daily acceleration dose [m/s²].
    sd : float
        Daily compressive stress dose ``mz·Dzd`` [MPa].
    r : float
        Risk factor over the exposure years [-].
    probability : float
        Probability of an adverse health effect (lumbar spine) [-], 0 … 1.
    peaks : numpy.ndarray
        The positive spine-response peaks ``A_i`` used [m/s²].
    spine : numpy.ndarray
        Spine acceleration response [m/s²] (of the mean-removed record); not in repr/equality.
    mean_removed : float
        The mean subtracted from the input before filtering [m/s²].
    sex, daily_exposure_s, measurement_s, days_per_year, years, start_age, static_stress_mpa, fs
        The inputs used (``measurement_s`` after defaulting to the record duration).
    """

    dz: float
    dzd: float
    sd: float
    r: float
    probability: float
    sex: str
    daily_exposure_s: float
    measurement_s: float
    days_per_year: float
    years: int
    start_age: float
    static_stress_mpa: float
    fs: float
    mean_removed: float
    peaks: np.ndarray = field(repr=False, compare=False)
    spine: np.ndarray = field(repr=False, compare=False)


def iso2631_5(
    signal,
    fs: float,
    *,
    sex: Literal["male", "female"] = "male",
    daily_exposure_s: float,
    measurement_s: float | None = None,
    days_per_year: float = 240,
    years: int = 40,
    start_age: float = 20.0,
    static_stress_mpa: float = 0.25,
    initial: Literal["steady", "zero"] = "steady",
) -> SpineDose:
    """ISO 2631-5:2018 (z axis): spine response, Dz, Dzd, Sd, R and probability.

    Steps: subtract the record's mean; filter with the seat-to-spine model
    (:func:`spine_response`); take the positive peaks between zero crossings
    (:func:`positive_peaks`); ``Dz = 1.07 (Σ A_i⁶)^{1/6}``; ``Dzd = Dz (td/tm)^{1/6}``;
    ``Sd = mz Dzd``; ``R`` (:func:`risk_factor`); ``P = 1 − exp(−(R/α)^β)``.

    Parameters
    ----------
    signal : array_like
        Vertical seat acceleration [m/s²], positive upward, uniformly sampled, finite; at least
        ``MIN_DURATION_SPINE`` (≈ 0.203 s) long. **Mean removal is enforced**: the record's mean
        (gravity, sensor offset) is always subtracted and reported as ``mean_removed``.
    fs : float
        Sampling rate [Hz], >= ``MIN_FS_SPINE`` = 160 Hz (1000 Hz or more recommended).
    sex : {"male", "female"}
        Selects mz, Sage, α, β (ISO 2631-5:2018).
    daily_exposure_s : float
        Daily exposure duration td [s] (required: no default).
    measurement_s : float, optional
        Duration tm [s] the record represents; default the record duration ``n / fs``.
    days_per_year : float
        Exposure days per year N. Default 240: **the project's choice** (a common working year of
        48 weeks × 5 days), not a value fixed by the standard.
    years : int
        Years of exposure n. Default 40: **the project's choice** (a working life).
    start_age : float
        Age b at the start of exposure [years]. Default 20: **the project's choice**.
    static_stress_mpa : float
        Static compressive stress Sstat [MPa]. Default 0.25 MPa, the value of ISO 2631-5:2004
        Annex C (stress due to gravity); **the project assumes it unchanged in the 2018 edition**.
    initial : {"steady", "zero"}
        Filter start-up (module notes).

    Constants that are the standard's (ISO 2631-5:2018, docs/criteria.md): the spine model's zero and
    poles, 1.07, mz, Sage, 6.75 MPa, α, β. The model's gain (unit DC gain) is the project's
    decision (:func:`spine_response_function`).

    Raises
    ------
    InputError
        Bad sampling rate (< 160 Hz), NaN/inf samples, record shorter than ≈ 0.203 s, bad sex,
        non-positive durations, or an age range where ``Su <= Sstat``.
    """
    x = series("signal", signal)
    c = _sex(sex)
    fs = _check_fs(fs, MIN_FS_SPINE, "the ISO 2631-5 spine model (its 420 rad/s pole needs fs > 134 Hz)")
    duration = x.size / fs
    if duration < MIN_DURATION_SPINE:
        raise InputError(
            f"record is {duration:g} s long; ISO 2631-5 needs at least {MIN_DURATION_SPINE:.3f} s "
            "(one period of the 31 rad/s spine mode)"
        )
    td = _positive("daily_exposure_s", daily_exposure_s)
    tm = duration if measurement_s is None else _positive("measurement_s", measurement_s)
    mean = float(np.mean(x))
    spine = spine_response(x - mean, fs, initial=initial)
    peaks = positive_peaks(spine)
    dz = acceleration_dose(peaks)
    dzd = daily_dose(dz, td, tm)
    sd = c.mz * dzd
    r = risk_factor(sd, sex=sex, days_per_year=days_per_year, years=years, start_age=start_age,
                    static_stress_mpa=static_stress_mpa)
    p = injury_probability(r, sex=sex)
    return SpineDose(
        dz=dz, dzd=dzd, sd=sd, r=r, probability=p, sex=sex, daily_exposure_s=td,
        measurement_s=tm, days_per_year=float(days_per_year), years=int(years),
        start_age=float(start_age), static_stress_mpa=float(static_stress_mpa), fs=fs,
        mean_removed=mean, peaks=peaks, spine=spine,
    )
