"""Repeated shocks: ISO 2631-5:2018 seat-to-spine model and dose, vertical axis (docs/criteria.md).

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
* The time-domain filter is the bilinear transform of the analog model, one second-order section
  per analog factor, all prewarped at the frequency of maximum gain (:data:`PREWARP_HZ`), as the
  ISO 2631-1 weightings (:mod:`sbhm.criteria.iso2631_1`); start-up as there
  (``initial="steady"`` or ``"zero"``).

References
----------
.. [1] ISO 2631-5:2018, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 5: Method for evaluation of vibration containing multiple shocks.
.. [2] ISO 2631-5:2004 (first edition), Annex C (risk factor R and static stress, 0.25 MPa).
"""

from __future__ import annotations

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
    run_sos,
    sampling_rate,
)
from sbhm.errors import InputError

__all__ = [
    "MIN_FS_SPINE",
    "MIN_DURATION_SPINE",
    "PREWARP_HZ",
    "SPINE_ZERO",
    "SPINE_POLES",
    "SEX_CONSTANTS",
    "SexConstants",
    "SpineDose",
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

#: Prewarp frequency of the time-domain spine filter [Hz]: the frequency of its maximum gain
#: (1.586 at 4.71 Hz, computed from the exact response).
PREWARP_HZ = 4.71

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
MIN_DURATION_SPINE = TWO_PI / SPINE_POLES[0][0]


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
    f = frequencies(f_hz)
    return evaluate_sections(_spine_sections(), f)


def spine_sos(fs: float) -> np.ndarray:
    """Second-order sections of the time-domain spine model (bilinear, all sections prewarped at
    ``PREWARP_HZ`` = 4.71 Hz, the resonance peak). Raises :class:`InputError` for
    ``fs < MIN_FS_SPINE`` (160 Hz)."""
    fs = sampling_rate(fs, MIN_FS_SPINE, "the ISO 2631-5 spine model (its 420 rad/s pole needs fs > 134 Hz)")
    wp = TWO_PI * PREWARP_HZ
    return np.vstack([bilinear_section(b, a, g, wp, fs) for b, a, g in _spine_sections()])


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
    return run_sos(spine_sos(fs), x, check_initial(initial))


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
    fs = sampling_rate(fs, MIN_FS_SPINE, "the ISO 2631-5 spine model (its 420 rad/s pole needs fs > 134 Hz)")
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
