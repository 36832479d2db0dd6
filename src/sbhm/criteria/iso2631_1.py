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
  it was tried and rejected.) :func:`weight` runs them at 1000 Hz or more, upsampling a record
  sampled more slowly (:mod:`sbhm.criteria.filtering`), so that the weighting meets the ISO 8041-1
  tolerance (:data:`ISO8041_TOLERANCE`) at every accepted rate; :func:`weighting_sos` gives the
  sections at any rate for chunked use with ``sosfilt(..., zi=...)``.
* **Start-up** (``initial``, :mod:`sbhm.criteria.filtering`): ``"rest"`` (default, the assumption
  of the ISO 8041-1 reference signals) takes the input as held at its first sample before the
  record, so an offset (gravity, sensor bias) gives no transient; ``"periodic"`` takes the
  record as one period of a periodic signal (exact for a record of whole periods);
  ``"zero"`` starts from a zero state. With ``"rest"``, :func:`vibration_metrics` warns
  (:class:`~sbhm.criteria.filtering.NotAtRestWarning`, and ``VibrationMetrics.warnings``) when
  the record does not look as if it starts at rest: the start-up transient of a record cut in
  the middle of vibration lasts 1–2 s and can become the MTVV.

References
----------
.. [1] ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 1: General requirements. Annex A (weighting definitions),
   Table 3 (weighting factors), §6.3 (running r.m.s., MTVV, VDV), §6.2.1 (crest factor).
.. [2] ISO 8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1:
   General purpose vibration meters. Weighting parameters f1 … Q6 (same values as [1]); Table 4
   (transition frequencies) and Table 5 (tolerance limits on the weighting factor).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sbhm._checks import finite, series
from sbhm.criteria.filtering import (
    TWO_PI,
    Initial,
    NotAtRestWarning,
    bilinear_section,
    check_initial,
    evaluate_sections,
    filter_record,
    frequencies,
    positive_rate,
    sampling_rate,
    start_warning,
)
from sbhm.errors import InputError

__all__ = [
    "WEIGHTINGS",
    "ISO8041_TOLERANCE",
    "MIN_FS_WEIGHTING",
    "PREWARP_HZ",
    "WeightingParameters",
    "VibrationMetrics",
    "weighting_response",
    "weighting_sos",
    "weighting_tolerance",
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
#: above the corner, and 0.45 fs = 112 Hz, the top of the band the tests check, above the
#: 0.5–80 Hz nominal range of ISO 8041-1).
MIN_FS_WEIGHTING = 250.0


@dataclass(frozen=True)
class ToleranceBand:
    """ISO 8041-1:2017 tolerance on a weighting factor, Tables 4 and 5 of [2].

    ``transitions`` = (ft1, ft2, ft3, ft4) [Hz]. Between ft2 and ft3 the factor may be
    ``central`` = (+12 %, −11 %) off the exact weighting; between ft1 and ft2 and between ft3
    and ft4, ``skirt`` = (+26 %, −21 %); outside, only the upper limit +26 % holds (the standard's
    −100 %). Fractions, not per cent.
    """

    transitions: tuple[float, float, float, float]
    central: tuple[float, float]
    skirt: tuple[float, float]
    tail_upper: float


#: ISO 8041-1:2017 Tables 4 and 5 for Wk and Wd (whole-body weightings): transition frequencies
#: 10^(-0.6), 10^(-0.2), 10^(1.8), 10^(2.2) Hz (0.251, 0.631, 63.1, 158 Hz). The values as
#: transcribed by an independent public implementation (the phonometry library), not checked by
#: the project against the printed standard (docs/criteria.md).
ISO8041_TOLERANCE = ToleranceBand(
    transitions=(10.0 ** -0.6, 10.0 ** -0.2, 10.0 ** 1.8, 10.0 ** 2.2),
    central=(0.12, -0.11),
    skirt=(0.26, -0.21),
    tail_upper=0.26,
)


def weighting_tolerance(f_hz: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(upper, lower)``: the ISO 8041-1 limits on ``|W_measured|/|W_exact| − 1`` at ``f_hz``
    [Hz] for Wk and Wd (:data:`ISO8041_TOLERANCE`); ``lower = -1`` where the standard sets none."""
    f = frequencies(f_hz)
    band = ISO8041_TOLERANCE
    ft1, ft2, ft3, ft4 = band.transitions
    upper = np.full(f.shape, band.tail_upper)
    lower = np.full(f.shape, -1.0)
    skirt = ((f > ft1) & (f < ft2)) | ((f > ft3) & (f < ft4))
    central = (f >= ft2) & (f <= ft3)
    upper[skirt], lower[skirt] = band.skirt
    upper[central], lower[central] = band.central
    return upper, lower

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


def weight(signal: Any, fs: float, weighting: str = "k", *, initial: Initial = "rest") -> np.ndarray:
    """Frequency-weight an acceleration record with ISO 2631-1 Wk or Wd (time domain).

    Parameters
    ----------
    signal : array_like
        Acceleration [m/s²], uniformly sampled, 1-D, finite, at least 2 samples. An offset
        (gravity, bias) is rejected by the weighting itself (zero DC gain) and, with
        ``initial="rest"``, produces no start-up transient.
    fs : float
        Sampling rate [Hz], >= ``MIN_FS_WEIGHTING`` = 250 Hz. Below 1000 Hz the record is
        upsampled for the filtering and the output taken at the input's samples
        (:mod:`sbhm.criteria.filtering`).
    weighting : {"k", "d"}
        Wk (vertical) or Wd (horizontal).
    initial : {"rest", "periodic", "zero"}
        Start-up handling (module notes).

    Returns
    -------
    numpy.ndarray
        Weighted acceleration ``a_w(t)`` [m/s²], same length.

    Notes
    -----
    Accuracy: the filter runs at ``L·fs >= 1000`` Hz, where the bilinear realisation is within
    the ISO 8041-1 tolerance (:func:`weighting_tolerance`) up to 0.45 × its rate with a margin of
    at least 0.085 of the weighting factor; the upsampling filter below 1000 Hz adds little below
    0.45 fs. Magnitude error of the whole chain against :func:`weighting_response`, measured with
    the tests' multi-sine fit (Wk; Wd within 0.05 % of the same):

    ==========  ==========  ==========  ==========  ==========  ==========
    fs [Hz]     10 Hz       20 Hz       50 Hz       80 Hz       100 Hz
    ==========  ==========  ==========  ==========  ==========  ==========
    250         +0.1 %      −0.1 %      −0.9 %      −3.2 %      −6.5 %
    500         +0.03 %     −0.01 %     −0.9 %      −3.3 %      −6.6 %
    1000        −0.01 %     −0.1 %      −0.9 %      −3.4 %      −6.6 %
    2000        < 0.01 %    −0.03 %     −0.2 %      −0.8 %      −1.7 %
    ==========  ==========  ==========  ==========  ==========  ==========

    (Run directly at fs = 250 Hz the sections lost 15.5 % at 50 Hz and 59 % at 80 Hz.) The
    error in complex value (phase included) is larger, e.g. Wk at 1000 Hz: 0.02 % at 10 Hz,
    0.16 % at 20 Hz, 1.25 % at 50 Hz, 4.5 % at 80 Hz.

    References
    ----------
    ISO 2631-1:1997 Annex A; ISO 8041-1:2017; docs/criteria.md.
    """
    x = series("signal", signal)
    p = _params(weighting)
    fs = sampling_rate(fs, MIN_FS_WEIGHTING, f"the ISO 2631-1 {p.name} weighting (2.5 x its 100 Hz band limit)")
    key = p.name[1:]
    return filter_record(lambda rate: weighting_sos(rate, key), x, fs, check_initial(initial), dc_gain=0.0)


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
    initial : str
        The filter start-up used (``"rest"``, ``"periodic"``, ``"zero"``; ``"none"`` unweighted).
    warnings : tuple of str
        Sentences about the evaluation, for a report's ``"warnings"``: today the start-up
        warning of :func:`sbhm.criteria.filtering.start_warning` (empty when none).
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
    initial: str = "rest"
    warnings: tuple[str, ...] = ()

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w; ISO 2631-1 §6.3.3 suggests the additional methods matter above 1.5."""
        return self.mtvv / self.a_w if self.a_w > 0 else math.nan

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w · T^{1/4}); ISO 2631-1 §6.3.3 suggests the additional methods matter above 1.75."""
        return self.vdv / (self.a_w * self.duration ** 0.25) if self.a_w > 0 else math.nan


def vibration_metrics(
    signal: Any,
    fs: float,
    weighting: str | None = "k",
    *,
    tau: float = 1.0,
    initial: Initial = "rest",
    check_start: bool = True,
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
    initial : {"rest", "periodic", "zero"}
        Filter start-up (module notes). ``"rest"`` (default) suits a record that starts at rest
        (a shock, a simulation from rest); ``"periodic"`` a record of whole periods.
    check_start : bool
        With ``initial="rest"``: test whether the record looks as if it starts at rest
        (:func:`sbhm.criteria.filtering.start_warning`) and, if not, warn
        (:class:`~sbhm.criteria.filtering.NotAtRestWarning`) and put the sentence into
        ``warnings``. Pass ``False`` when the record is known to start at rest (a simulation).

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
    notes: list[str] = []
    if weighting is None:
        fs = positive_rate(fs)
        aw = x
        wname = start = "none"
    else:
        p = _params(weighting)
        start = check_initial(initial)
        aw = weight(x, fs, weighting, initial=initial)
        fs = float(fs)
        wname = p.name[1:]
    tau = _tau(tau, fs)
    rr = running_rms(aw, fs, tau)  # raises if the record is shorter than tau
    if weighting is not None and check_start and start == "rest":
        note = start_warning(x, fs, f"ISO 2631-1 W{wname} weighting")
        if note is not None:
            warnings.warn(note, NotAtRestWarning, stacklevel=2)
            notes.append(note)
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
        initial=start,
        warnings=tuple(notes),
    )


# ---------------------------------------------------------------------------------------------
