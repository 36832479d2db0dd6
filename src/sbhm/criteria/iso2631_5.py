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
  ISO 2631-1 weightings (:mod:`sbhm.criteria.iso2631_1`). It runs at 1000 Hz or more: a record
  sampled more slowly is upsampled for the filtering (:mod:`sbhm.criteria.filtering`), so the
  realisation is within ±0.04 of the exact model's magnitude up to 40 Hz at every accepted rate
  (the tolerance ISO 2631-5:2018 §5.2 sets for a realisation of the model, docs/criteria.md).
  The response peaks are taken at the record's own samples, as the standard's digital procedure
  does. Start-up ``initial`` as there (``"rest"``, ``"periodic"``, ``"zero"``), with the same
  warning when a record does not look as if it starts at rest.
* **R and its conventions** (:func:`risk_factor`, keyword ``convention``): the standard's
  ``R = [Σ_i (Sd N^{1/6}/(Su_i − Sstat))⁶]^{1/6}`` leaves two readings open, and public
  implementations differ by 0.4–1 % in R and up to 2 % in P:

  - ``"annex_c"`` (default, the project's): ``Sstat`` = 0.25 MPa and exposure year ``i`` at age
    ``b + i`` (ages b+1 … b+n). It reproduces both printed results of the Annex C worked example
    (R = 1.22 male, 0.97 female).
  - ``"mz_g"``: ``Sstat = mz·9.81 m/s²`` (0.284 MPa male, 0.245 MPa female) and year ``i`` at age
    ``b + i − 1`` (ages b … b+n−1), the reading of e.g. the phonometry library; it gives
    R = 1.220 male but 0.962 female for the worked example (printed: 0.97).

References
----------
.. [1] ISO 2631-5:2018, Mechanical vibration and shock — Evaluation of human exposure to
   whole-body vibration — Part 5: Method for evaluation of vibration containing multiple shocks.
.. [2] ISO 2631-5:2004 (first edition), Annex C (risk factor R and static stress, 0.25 MPa).
.. [3] ISO 2631-5:2018 Annex C worked example: five 40 m/s² response peaks a day, td = tm, male
   (82 kg), b = 20, n = 20 years, N = 120 days a year: Dzd = 55.97 m/s², R = 1.22, P = 0.37; the
   female (64 kg) variant: Sd = 1.40 MPa, R = 0.97 (the values as quoted in issue 16 and by the
   phonometry library's tests; the project has not seen the printed page).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any, Literal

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
    sampling_rate,
    start_warning,
)
from sbhm.errors import InputError

__all__ = [
    "MIN_FS_SPINE",
    "MIN_DURATION_SPINE",
    "CONVENTIONS",
    "STATIC_STRESS_MPA",
    "G_STATIC",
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
#: ISO 2631-5:2004 ran its spine model, so records made for either edition are accepted. The
#: filter itself runs at 1000 Hz or more (module notes); what a low rate still costs is the
#: sampling of the response peaks (:func:`spine_response`).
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

    Unit DC gain: for slow motion the spine moves with the seat (rigid-body limit), the only
    value for which a spine *acceleration* response reduces to the seat acceleration
    quasi-statically. The project chose it before it could check it; the digital filter of
    ISO 2631-5:2018 Annex D at 256 Hz (its coefficients as transcribed by the phonometry library,
    ``docs/compare_criteria.py``) has DC gain 0.9990 and matches this function's magnitude within
    0.0016 from 0.5 to 80 Hz, which supports it.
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


def spine_response(signal: Any, fs: float, *, initial: Initial = "rest") -> np.ndarray:
    """Spine acceleration response [m/s²] to a vertical seat acceleration (time domain).

    No mean removal here (:func:`iso2631_5` does it). Positive = compression. ``fs`` [Hz] >=
    ``MIN_FS_SPINE`` = 160 Hz; below 1000 Hz the filter runs on the upsampled record and the
    response is returned at the input's samples.

    Notes
    -----
    Accuracy: the filter runs at ``L·fs >= 1000`` Hz, where the bilinear realisation is within
    0.0042 of the exact magnitude up to 40 Hz; with the upsampling filter the whole chain stays
    within 0.0042 too (measured with the tests' multi-sine fit at 160, 256, 500, 1000 and 2000 Hz):
    inside the ±0.04 of ISO 2631-5:2018 §5.2 at every accepted rate. (Run directly at 160 Hz, the bilinear filter was 0.19 low at 40 Hz, and 0.068
    at 256 Hz.) The model's gain stays near 1 up to about 25 Hz (|H| = 0.71 at 20 Hz), so short
    shocks carry energy up there; what a low rate still loses is the sampling of the response
    peaks between the samples. Dz of three 30 m/s² half-sine shocks of 20 ms, against fs = 20 kHz:
    −1.1 % at 256 Hz (−4.8 % with the filter run at 256 Hz), within 0.12 % of the standard's own
    Annex D filter at 256 Hz (``docs/compare_criteria.py``).
    """
    x = series("signal", signal)
    fs = sampling_rate(fs, MIN_FS_SPINE, "the ISO 2631-5 spine model (its 420 rad/s pole needs fs > 134 Hz)")
    return filter_record(spine_sos, x, fs, check_initial(initial), dc_gain=1.0)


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


#: The conventions of :func:`risk_factor` (module notes).
CONVENTIONS: tuple[str, ...] = ("annex_c", "mz_g")
#: Static stress of the ``"annex_c"`` convention [MPa]: ISO 2631-5:2004 Annex C (stress due to
#: gravity); the project assumes it unchanged in the 2018 edition.
STATIC_STRESS_MPA = 0.25
#: Acceleration of the ``"mz_g"`` convention's static stress ``mz·g`` [m/s²], as its implementations use it.
G_STATIC = 9.81


def risk_factor(
    sd: float,
    *,
    sex: str = "male",
    days_per_year: float = 240,
    years: int = 40,
    start_age: float = 20.0,
    static_stress_mpa: float | None = None,
    convention: Literal["annex_c", "mz_g"] = "annex_c",
) -> float:
    """Risk factor ``R = [Σ_{i=1}^{n} (Sd N^{1/6} / (Su_i − Sstat))⁶]^{1/6}``.

    ``Su_i = 6.75 − s_age·age_i`` MPa is the ultimate strength in exposure year ``i``,
    ``N = days_per_year``, ``n = years``, ``b = start_age`` [years], ``Sstat`` the static stress
    (ISO 2631-5:2018; docs/criteria.md). Defaults: see :func:`iso2631_5`.

    ``convention`` (module notes) fixes ``age_i`` and the default ``Sstat``:

    * ``"annex_c"`` (default, the project's): ``age_i = b + i`` (ages b+1 … b+n), ``Sstat`` =
      0.25 MPa. Reproduces both printed results of the Annex C worked example: R = 1.224 → 1.22
      (male), 0.970 → 0.97 (female).
    * ``"mz_g"``: ``age_i = b + i − 1`` (ages b … b+n−1), ``Sstat = mz·9.81`` MPa (0.284 male,
      0.245 female). Gives R = 1.220 (male) and 0.962 (female, printed 0.97) for the example.

    ``static_stress_mpa`` [MPa], when given, replaces the convention's ``Sstat``.

    Raises
    ------
    InputError
        Bad numbers, an unknown convention, or an age at which ``Su_i <= Sstat`` (the formula has
        no meaning there).
    """
    c = _sex(sex)
    if convention not in CONVENTIONS:
        raise InputError(f"convention must be 'annex_c' or 'mz_g', got {convention!r}")
    sd = _positive("Sd [MPa]", sd, allow_zero=True)
    n_days = _positive("days_per_year", days_per_year)
    if n_days > 366:
        raise InputError(f"days_per_year must be <= 366, got {n_days:g}")
    if isinstance(years, bool) or not isinstance(years, (int, np.integer)) or years < 1:
        raise InputError(f"years must be a whole number >= 1, got {years!r}")
    b = _positive("start_age [years]", start_age, allow_zero=True)
    sstat = _static_stress(static_stress_mpa, c, convention)
    first = 1 if convention == "annex_c" else 0
    ages = b + np.arange(first, int(years) + first, dtype=float)
    margin = SU0_MPA - c.s_age * ages - sstat
    if np.any(margin <= 0.0):
        last = float(ages[-1])
        raise InputError(
            f"start_age + years = {last:g} years is too old: the ultimate strength 6.75 - {c.s_age:g} x age "
            f"falls to the static stress {sstat:g} MPa"
        )
    return float(np.sum((sd * n_days ** (1.0 / 6.0) / margin) ** 6) ** (1.0 / 6.0))


def _static_stress(static_stress_mpa: float | None, c: SexConstants, convention: str) -> float:
    if static_stress_mpa is not None:
        return _positive("static_stress_mpa", static_stress_mpa, allow_zero=True)
    return STATIC_STRESS_MPA if convention == "annex_c" else c.mz * G_STATIC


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
        The inputs used (``measurement_s`` after defaulting to the record duration,
        ``static_stress_mpa`` after defaulting to the convention's).
    convention, initial : str
        The R convention (:func:`risk_factor`) and the filter start-up used.
    warnings : tuple of str
        Sentences about the evaluation, for a report's ``"warnings"`` (the start-up warning).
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
    convention: str = "annex_c"
    initial: str = "rest"
    warnings: tuple[str, ...] = ()


def iso2631_5(
    signal: Any,
    fs: float,
    *,
    sex: Literal["male", "female"] = "male",
    daily_exposure_s: float,
    measurement_s: float | None = None,
    days_per_year: float = 240,
    years: int = 40,
    start_age: float = 20.0,
    static_stress_mpa: float | None = None,
    convention: Literal["annex_c", "mz_g"] = "annex_c",
    initial: Initial = "rest",
    check_start: bool = True,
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
    static_stress_mpa : float, optional
        Static compressive stress Sstat [MPa]; default the convention's: 0.25 MPa for
        ``"annex_c"``, the value of ISO 2631-5:2004 Annex C (stress due to gravity; **the project
        assumes it unchanged in the 2018 edition**), ``mz·9.81`` for ``"mz_g"``.
    convention : {"annex_c", "mz_g"}
        How R reads the standard (:func:`risk_factor`, module notes). ``"annex_c"`` (default)
        reproduces both printed Annex C results.
    initial : {"rest", "periodic", "zero"}
        Filter start-up (module notes), applied to the mean-removed record.
    check_start : bool
        With ``initial="rest"``: warn (:class:`~sbhm.criteria.filtering.NotAtRestWarning`, and
        ``warnings``) when the record does not look as if it starts at rest.

    Constants that are the standard's (ISO 2631-5:2018, docs/criteria.md): the spine model's zero and
    poles, 1.07, mz, Sage, 6.75 MPa, α, β. The model's gain (unit DC gain) was the project's
    decision, supported by the standard's Annex D filter (:func:`spine_response_function`).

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
    start = check_initial(initial)
    if convention not in CONVENTIONS:
        raise InputError(f"convention must be 'annex_c' or 'mz_g', got {convention!r}")
    sstat = _static_stress(static_stress_mpa, c, convention)
    mean = float(np.mean(x))
    spine = spine_response(x - mean, fs, initial=start)
    peaks = positive_peaks(spine)
    dz = acceleration_dose(peaks)
    dzd = daily_dose(dz, td, tm)
    sd = c.mz * dzd
    r = risk_factor(sd, sex=sex, days_per_year=days_per_year, years=years, start_age=start_age,
                    static_stress_mpa=sstat, convention=convention)
    p = injury_probability(r, sex=sex)
    notes: list[str] = []
    if check_start and start == "rest":
        note = start_warning(x, fs, "ISO 2631-5 spine model")
        if note is not None:
            warnings.warn(note, NotAtRestWarning, stacklevel=2)
            notes.append(note)
    return SpineDose(
        dz=dz, dzd=dzd, sd=sd, r=r, probability=p, sex=sex, daily_exposure_s=td,
        measurement_s=tm, days_per_year=float(days_per_year), years=int(years),
        start_age=float(start_age), static_stress_mpa=sstat, fs=fs,
        mean_removed=mean, peaks=peaks, spine=spine, convention=convention, initial=start,
        warnings=tuple(notes),
    )
