"""ISO 2631-5:2018 spine model and dose (docs/criteria.md).

Sources of the reference numbers are given next to each test.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from sbhm.criteria.filtering import NotAtRestWarning
from sbhm.criteria.iso2631_5 import (
    MIN_FS_SPINE,
    SEX_CONSTANTS,
    acceleration_dose,
    daily_dose,
    injury_probability,
    iso2631_5,
    positive_peaks,
    risk_factor,
    spine_response,
    spine_response_function,
    spine_sos,
)
from sbhm.errors import InputError


def _fit_sine(y: np.ndarray, t: np.ndarray, f: float) -> complex:
    """Complex amplitude c of y ≈ Re(c e^{j2πft}) by least squares."""
    basis = np.column_stack([np.cos(2 * np.pi * f * t), -np.sin(2 * np.pi * f * t)])
    (re, im), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(re, im)


# --------------------------------------------------------------------------- ISO 2631-5 spine model


def test_spine_model_unit_dc_gain_and_resonance():
    """K is chosen for unit DC gain (the project's decision, see the module); the 31 rad/s,
    ζ = 0.21 pole pair gives the resonance near 4.9 Hz."""
    assert complex(spine_response_function(0.0)) == pytest.approx(1.0, abs=1e-12)
    f = np.linspace(0.5, 40.0, 4000)
    mag = np.abs(spine_response_function(f))
    assert 4.0 < f[np.argmax(mag)] < 5.5
    # time domain: a unit step settles to 1 (DC gain preserved by the bilinear transform)
    fs = 1000.0
    y = spine_response(np.r_[np.zeros(10), np.ones(4000)], fs)
    assert y[-1] == pytest.approx(1.0, abs=1e-9)


def test_spine_model_constants_as_published():
    """The analog model restated from the list in docs/criteria.md (ISO 2631-5:2018): zero
    (34 rad/s, 0.35), poles (31, 0.21), (230, 0.88), (260, 0.80), (320, 0.40), (380, 0.75),
    (420, 0.65), as H(s) = K (s² + 2ζω s + ω²)/Π(s² + 2ζ_i ω_i s + ω_i²), K for H(0) = 1."""
    zero = (34.0, 0.35)
    poles = [(31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65)]
    f = np.array([0.0, 0.5, 2.0, 4.9, 10.0, 20.0, 37.0, 60.0, 100.0])
    s = 2j * np.pi * f
    quad = lambda w, z: s**2 + 2 * z * w * s + w**2  # noqa: E731
    k = np.prod([w**2 for w, _ in poles]) / zero[0] ** 2
    h = k * quad(*zero) / np.prod([quad(w, z) for w, z in poles], axis=0)
    np.testing.assert_allclose(spine_response_function(f), h, rtol=1e-12, atol=0)


@pytest.mark.parametrize("fs", [1000.0, 5000.0])
def test_spine_time_domain_matches_exact_response(fs):
    """Sines at 2, 4.9, 10 and 20 Hz: steady-state complex amplitude within 1 % of the exact
    analog response."""
    t = np.arange(int(4 * fs)) / fs  # slowest decay 1/(0.21·31) = 0.15 s
    tail = t >= 2.0
    for f in (2.0, 4.9, 10.0, 20.0):
        y = spine_response(np.cos(2 * np.pi * f * t), fs)
        c = _fit_sine(y[tail], t[tail], f)
        h = complex(spine_response_function(f))
        assert abs(c - h) / abs(h) < 0.01, (fs, f, c, h)


def test_positive_peaks_between_zero_crossings():
    """Hand-made response: each positive run gives its maximum; negative runs nothing; a sample
    exactly 0 ends a run; runs cut by the record's ends count."""
    y = np.array([0.5, 1.0, 0.2, -0.3, -1.0, 0.0, 2.0, 3.0, 1.0, 0.0, 0.0, -1.0, 4.0, -2.0,
                  1.0, 0.0, 2.5, 0.5])
    np.testing.assert_array_equal(positive_peaks(y), [1.0, 3.0, 4.0, 1.0, 2.5])
    assert positive_peaks(-np.ones(10)).size == 0
    np.testing.assert_array_equal(positive_peaks(np.ones(5)), [1.0])


def test_dose_chain_hand_worked():
    """Hand-worked ISO 2631-5:2018 chain (formulas docs/criteria.md), numbers chosen to be exact:

    64 peaks of 2 m/s²:  Σ A⁶ = 64·64 = 4096, 4096^{1/6} = 4  ->  Dz = 1.07·4 = 4.28 m/s².
    tm = 450 s, td = 8 h = 28 800 s: td/tm = 64, 64^{1/6} = 2  ->  Dzd = 8.56 m/s².
    male: Sd = 0.029·8.56 = 0.24824 MPa.
    N = 64 days/year (N^{1/6} = 2), one year from age 20 (age 21):
      Su − Sstat = 6.75 − 0.052·21 − 0.25 = 5.408 MPa  ->  R = 0.24824·2/5.408 = 0.0918047.
    two years (ages 21, 22; 5.408 and 5.356 MPa): R = 0.49648·(5.408⁻⁶ + 5.356⁻⁶)^{1/6} = 0.1035536.
    P(R = 0.0918047) = 1 − exp(−(0.0918047/1.613)^2.799) = 3.27959e-4.
    At R = α the Weibull gives P = 1 − 1/e = 0.632121 (male α = 1.613, female α = 0.959).
    female, one year: Sd = 0.025·8.56 = 0.214; Su − Sstat = 6.75 − 0.039·21 − 0.25 = 5.681;
      R = 0.214·2/5.681 = 0.0753388; P = 1 − exp(−(0.0753388/0.959)^3.709) = 7.98511e-5.
    """
    dz = acceleration_dose(np.full(64, 2.0))
    assert dz == pytest.approx(4.28, rel=1e-12)
    dzd = daily_dose(dz, 28_800.0, 450.0)
    assert dzd == pytest.approx(8.56, rel=1e-12)
    sd = SEX_CONSTANTS["male"].mz * dzd
    assert sd == pytest.approx(0.24824, rel=1e-12)
    r1 = risk_factor(sd, sex="male", days_per_year=64, years=1, start_age=20, static_stress_mpa=0.25)
    assert r1 == pytest.approx(0.24824 * 2 / 5.408, rel=1e-12)
    assert r1 == pytest.approx(0.0918047, rel=1e-6)
    r2 = risk_factor(sd, sex="male", days_per_year=64, years=2, start_age=20, static_stress_mpa=0.25)
    assert r2 == pytest.approx(0.1035536, rel=1e-6)
    assert injury_probability(r1, sex="male") == pytest.approx(3.27959e-4, rel=1e-5)
    assert injury_probability(1.613, sex="male") == pytest.approx(1 - math.exp(-1), rel=1e-12)
    assert injury_probability(0.959, sex="female") == pytest.approx(1 - math.exp(-1), rel=1e-12)
    sdf = SEX_CONSTANTS["female"].mz * dzd
    rf = risk_factor(sdf, sex="female", days_per_year=64, years=1, start_age=20)
    assert rf == pytest.approx(0.0753388, rel=1e-6)
    assert injury_probability(rf, sex="female") == pytest.approx(7.98511e-5, rel=1e-5)
    # scaled sum: no overflow for huge peaks, and no peaks -> no dose
    assert acceleration_dose([1e100]) == pytest.approx(1.07e100, rel=1e-12)
    assert acceleration_dose([]) == 0.0


def test_iso2631_5_quasi_static_sine_end_to_end():
    """A slow sine (0.25 Hz, A = 3 m/s², 16 periods, fs = 200 Hz) passes the spine model almost
    unchanged (|H(0.25 Hz)| = 1.0007): 16 positive peaks of A·|H|, so
    Dz = 1.07·A·|H|·16^{1/6} = 1.07·3·2^{2/3}·|H| ≈ 5.10 m/s² (0.2 % for the sampling of the peak
    and the lag). Then Dzd, Sd, R, P follow the formula functions with the defaults stated in the
    docstring (N = 240, 40 years from age 20, Sstat = 0.25 MPa)."""
    A, f, fs, T = 3.0, 0.25, 200.0, 64.0
    t = np.arange(int(T * fs)) / fs
    res = iso2631_5(A * np.sin(2 * np.pi * f * t), fs, daily_exposure_s=8 * 3600.0)
    h = abs(complex(spine_response_function(f)))
    assert res.peaks.size == 16
    np.testing.assert_allclose(res.peaks, A * h, rtol=2e-3)
    assert res.dz == pytest.approx(1.07 * A * h * 16 ** (1 / 6), rel=2e-3)
    assert res.measurement_s == pytest.approx(T)
    assert res.dzd == pytest.approx(res.dz * (8 * 3600.0 / T) ** (1 / 6), rel=1e-12)
    assert res.sd == pytest.approx(0.029 * res.dzd, rel=1e-12)
    ages = 20 + np.arange(1, 41)
    r = (np.sum((res.sd * 240 ** (1 / 6) / (6.75 - 0.052 * ages - 0.25)) ** 6)) ** (1 / 6)
    assert res.r == pytest.approx(r, rel=1e-12)
    assert res.probability == pytest.approx(1 - math.exp(-((r / 1.613) ** 2.799)), rel=1e-12)
    assert (res.days_per_year, res.years, res.start_age, res.static_stress_mpa) == (240, 40, 20, 0.25)
    assert res.spine.shape == t.shape


def test_iso2631_5_mean_removal_enforced():
    """The record's mean is always subtracted: adding gravity (or any offset) to the input
    leaves every result unchanged and is reported as mean_removed."""
    fs = 1000.0
    t = np.arange(int(2.0 * fs)) / fs
    shocks = np.zeros_like(t)
    for t0 in (0.3, 0.9, 1.5):  # three 20-ms half-sine shocks of 40 m/s²
        on = (t >= t0) & (t < t0 + 0.02)
        shocks[on] = 40.0 * np.sin(np.pi * (t[on] - t0) / 0.02)
    base = iso2631_5(shocks, fs, daily_exposure_s=3600.0)
    g = 9.80665
    lifted = iso2631_5(shocks + g, fs, daily_exposure_s=3600.0)
    assert lifted.mean_removed == pytest.approx(base.mean_removed + g, rel=1e-12)
    assert base.mean_removed == pytest.approx(np.mean(shocks), rel=1e-12)
    for name in ("dz", "dzd", "sd", "r", "probability"):
        assert getattr(lifted, name) == pytest.approx(getattr(base, name), rel=1e-9), name
    np.testing.assert_allclose(lifted.spine, base.spine, rtol=0, atol=1e-9)
    # and the mean really is removed: without it the +g offset would pass the unit DC gain and
    # add g to every positive peak (checked on the spine response of the raw record)
    raw = spine_response(shocks + g, fs)
    assert positive_peaks(raw).max() > base.peaks.max() + 0.9 * g
    # female constants are used when asked
    fem = iso2631_5(shocks, fs, sex="female", daily_exposure_s=3600.0)
    assert fem.dz == pytest.approx(base.dz, rel=1e-12)
    assert fem.sd == pytest.approx(0.025 * fem.dzd, rel=1e-12)


def test_iso2631_5_bad_sampling_rate_refused():
    """fs below 160 Hz is refused with a message naming the minimum; 160 Hz itself runs."""
    x = np.sin(np.arange(400) / 10.0)
    for fs in (100.0, 133.0, MIN_FS_SPINE - 0.1):
        with pytest.raises(InputError, match="160 Hz"):
            iso2631_5(x, fs, daily_exposure_s=3600.0)
    with pytest.raises(InputError, match="160 Hz"):
        spine_sos(150.0)
    for fs in (0.0, -1.0, float("nan"), None):
        with pytest.raises(InputError, match="sampling rate"):
            iso2631_5(x, fs, daily_exposure_s=3600.0)
    iso2631_5(np.sin(np.arange(160) / 5.0), MIN_FS_SPINE, daily_exposure_s=3600.0)


def test_iso2631_5_bad_input():
    fs = 1000.0
    x = np.sin(np.arange(1000) / 20.0)
    bad = x.copy()
    bad[3] = np.inf
    with pytest.raises(InputError, match="sample 3"):
        iso2631_5(bad, fs, daily_exposure_s=3600.0)
    with pytest.raises(InputError, match="0.203"):
        iso2631_5(x[:150], fs, daily_exposure_s=3600.0)  # 0.15 s
    with pytest.raises(InputError, match="sex"):
        iso2631_5(x, fs, sex="m", daily_exposure_s=3600.0)
    with pytest.raises(InputError, match="daily_exposure_s"):
        iso2631_5(x, fs, daily_exposure_s=0.0)
    with pytest.raises(InputError, match="measurement_s"):
        iso2631_5(x, fs, daily_exposure_s=3600.0, measurement_s=-5.0)
    with pytest.raises(InputError, match="too old"):
        iso2631_5(x, fs, daily_exposure_s=3600.0, start_age=100, years=40)
    with pytest.raises(InputError, match="years"):
        iso2631_5(x, fs, daily_exposure_s=3600.0, years=2.5)
    with pytest.raises(TypeError):
        iso2631_5(x, fs)  # daily_exposure_s is required


# --------------------------------------------------------------------------- sampling rate


def _multisine_gain(fs: float, freqs: np.ndarray) -> np.ndarray:
    """|gain| of spine_response at each of ``freqs``: unit cosines with random phases, 8 s, the
    first 3 s dropped (slowest decay 1/(0.21·31 rad/s) = 0.15 s), joint least squares."""
    t = np.arange(int(8.0 * fs)) / fs
    phase = np.random.default_rng(5).uniform(0, 2 * np.pi, freqs.size)
    x = np.sum(np.cos(2 * np.pi * freqs[:, None] * t + phase[:, None]), axis=0)
    y = spine_response(x, fs)
    keep = t >= 3.0
    arg = 2 * np.pi * freqs[None, :] * t[keep, None] + phase[None, :]
    coef, *_ = np.linalg.lstsq(np.hstack([np.cos(arg), np.sin(arg)]), y[keep], rcond=None)
    return np.hypot(coef[: freqs.size], coef[freqs.size:])


@pytest.mark.parametrize("fs", [160.0, 200.0, 256.0, 300.0, 400.0, 500.0, 999.0, 1000.0, 2000.0, 4096.0])
def test_spine_model_meets_its_tolerance_at_every_accepted_rate(fs):
    """The realisation's magnitude at 0.5–40 Hz (every 0.5 Hz) within ±0.04 of the exact model's,
    the tolerance issue 16 quotes from ISO 2631-5:2018 §5.2 for a realisation of the model. Before
    the internal upsampling the filter ran at fs and broke it below ~350 Hz (−0.068 at 256 Hz,
    −0.19 at 160 Hz, at 40 Hz)."""
    freqs = np.arange(0.5, 40.01, 0.5)
    gain = _multisine_gain(fs, freqs)
    dev = gain - np.abs(spine_response_function(freqs))
    assert np.max(np.abs(dev)) <= 0.04, (freqs[np.argmax(np.abs(dev))], dev.min(), dev.max())


def _shocks(fs: float, duration: float = 0.02) -> np.ndarray:
    t = np.arange(int(2.0 * fs)) / fs
    x = np.zeros_like(t)
    for t0 in (0.3, 0.9, 1.5):  # three half-sine shocks of 30 m/s²
        on = (t >= t0) & (t < t0 + duration)
        x[on] = 30.0 * np.sin(np.pi * (t[on] - t0) / duration)
    return x


def test_dose_of_short_shocks_at_256_hz():
    """Dz of three 20-ms half-sine shocks sampled at 256 Hz against the same shocks at 20 kHz
    (where sampling and filter are exact to 0.01 %): within 2 %. What is left is the sampling of the
    response peaks (3.9 ms apart on a ~25 ms wide peak; measured −1.1 %). With the filter run at
    256 Hz it was −4.8 %."""
    ref = iso2631_5(_shocks(20_000.0), 20_000.0, daily_exposure_s=3600.0, measurement_s=2.0).dz
    low = iso2631_5(_shocks(256.0), 256.0, daily_exposure_s=3600.0, measurement_s=2.0).dz
    assert low == pytest.approx(ref, rel=0.02)


def test_spine_offset_passes_exactly_at_low_rates():
    """Unit DC gain: a record at rest at an offset gives the offset back exactly (the offset is
    taken out before the upsampling), at 160 Hz as at 1000 Hz."""
    for fs in (160.0, 1000.0):
        np.testing.assert_allclose(spine_response(np.full(400, 9.80665), fs), 9.80665, rtol=0, atol=1e-12)


# --------------------------------------------------------------------------- R and P conventions

#: ISO 2631-5:2018 Annex C worked example, as quoted in issue 16 and by the phonometry library's
#: tests (the project has not seen the printed page): five response peaks of 40 m/s² a day,
#: td = tm, b = 20 years, n = 20 years, N = 120 days a year. Male (82 kg): Dzd = 55.97 m/s²,
#: R = 1.22, P = 0.37. Female (64 kg): Sd = 1.40 MPa, R = 0.97. Printed to 2 decimals, so the
#: check is that the computed value rounds to the printed one.
ANNEX_C = {"dzd": 55.97, "r_male": 1.22, "p_male": 0.37, "sd_female": 1.40, "r_female": 0.97}


def _annex_c_sd(sex: str) -> float:
    dzd = acceleration_dose(np.full(5, 40.0))  # td = tm: Dzd = Dz
    return SEX_CONSTANTS[sex].mz * dzd


def test_annex_c_worked_example_default_convention():
    """The default convention ('annex_c': Sstat = 0.25 MPa, ages b+1 … b+n) reproduces every
    printed value: Dzd 55.968 → 55.97, R 1.2244 → 1.22, P 0.3702 → 0.37, Sd 1.3992 → 1.40,
    R 0.9702 → 0.97."""
    dzd = acceleration_dose(np.full(5, 40.0))
    assert round(dzd, 2) == ANNEX_C["dzd"]
    r_m = risk_factor(_annex_c_sd("male"), sex="male", days_per_year=120, years=20, start_age=20)
    assert round(r_m, 2) == ANNEX_C["r_male"]
    assert round(injury_probability(r_m, sex="male"), 2) == ANNEX_C["p_male"]
    assert round(_annex_c_sd("female"), 2) == ANNEX_C["sd_female"]
    r_f = risk_factor(_annex_c_sd("female"), sex="female", days_per_year=120, years=20, start_age=20)
    assert round(r_f, 2) == ANNEX_C["r_female"]
    # and the formula itself, written out: ages 21 … 40, 0.25 MPa
    ages = 20 + np.arange(1, 21)
    expect = np.sum((_annex_c_sd("male") * 120 ** (1 / 6) / (6.75 - 0.052 * ages - 0.25)) ** 6) ** (1 / 6)
    assert r_m == pytest.approx(expect, rel=1e-12)
    assert r_m == risk_factor(_annex_c_sd("male"), sex="male", days_per_year=120, years=20, start_age=20,
                              convention="annex_c", static_stress_mpa=0.25)


def test_annex_c_worked_example_mz_g_convention():
    """The alternative ('mz_g': Sstat = mz·9.81 MPa, ages b … b+n−1), written out: male
    Sstat = 0.28449 MPa, R = 1.21997 (rounds to the printed 1.22), P = 0.36723; female
    Sstat = 0.24525 MPa, R = 0.96212, which rounds to 0.96, not the printed 0.97: the reason
    the project keeps 'annex_c' as its default."""
    for sex, s_age, printed in (("male", 0.052, 1.22), ("female", 0.039, 0.97)):
        sd = _annex_c_sd(sex)
        mz = SEX_CONSTANTS[sex].mz
        ages = 20 + np.arange(0, 20)
        expect = np.sum((sd * 120 ** (1 / 6) / (6.75 - s_age * ages - mz * 9.81)) ** 6) ** (1 / 6)
        r = risk_factor(sd, sex=sex, days_per_year=120, years=20, start_age=20, convention="mz_g")
        assert r == pytest.approx(expect, rel=1e-12)
        if sex == "male":
            assert round(r, 2) == printed
            assert injury_probability(r, sex="male") == pytest.approx(1 - math.exp(-((r / 1.613) ** 2.799)), rel=1e-12)
        else:
            assert round(r, 2) == 0.96 != printed
    # the two conventions differ by 0.4 % (male) and 0.8 % (female) in R here
    r_a = risk_factor(_annex_c_sd("female"), sex="female", days_per_year=120, years=20, start_age=20)
    r_b = risk_factor(_annex_c_sd("female"), sex="female", days_per_year=120, years=20, start_age=20, convention="mz_g")
    assert r_a / r_b - 1 == pytest.approx(0.0083, abs=5e-4)
    with pytest.raises(InputError, match="convention"):
        risk_factor(1.0, convention="2004")  # type: ignore[arg-type]


def test_iso2631_5_passes_the_convention_through():
    """iso2631_5(convention=...) computes R with that convention and records it and its Sstat."""
    x = _shocks(1000.0)
    a = iso2631_5(x, 1000.0, daily_exposure_s=3600.0)
    b = iso2631_5(x, 1000.0, daily_exposure_s=3600.0, convention="mz_g")
    assert (a.convention, a.static_stress_mpa) == ("annex_c", 0.25)
    assert b.convention == "mz_g" and b.static_stress_mpa == pytest.approx(0.029 * 9.81, rel=1e-12)
    assert b.dz == a.dz and b.sd == a.sd
    assert b.r == pytest.approx(risk_factor(a.sd, convention="mz_g"), rel=1e-12)
    assert a.r == pytest.approx(risk_factor(a.sd), rel=1e-12)
    assert a.r != b.r


# --------------------------------------------------------------------------- start-up


def test_spine_start_up_warning_and_periodic_start():
    """A record that starts in the middle of a 5 Hz vibration warns (the sentence is in
    warnings); the shocks record (at rest for 0.3 s) does not. initial='periodic' on whole
    periods gives the steady response from the first sample: every peak not cut by the record's
    ends is the same to 1e-9 and equals |H(5 Hz)|·A within 5e-4 (the peak is sampled, at most
    1 − cos(π·5/1000) = 1.2e-4 low, and the realisation's magnitude error at 5 Hz is below 1e-4).
    The response lags, so one positive run is split between the end and the start: 21 runs for
    20 periods."""
    fs = 1000.0
    t = np.arange(int(4.0 * fs)) / fs
    x = 10.0 * np.cos(2 * np.pi * 5.0 * t)
    with pytest.warns(NotAtRestWarning, match="ISO 2631-5 spine model"):
        res = iso2631_5(x, fs, daily_exposure_s=3600.0)
    assert len(res.warnings) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert iso2631_5(_shocks(fs), fs, daily_exposure_s=3600.0).warnings == ()
        per = iso2631_5(x, fs, daily_exposure_s=3600.0, initial="periodic")
    h = abs(complex(spine_response_function(5.0)))
    assert per.peaks.size == 21
    assert np.ptp(per.peaks[1:-1]) < 1e-9 * 10.0 * h
    np.testing.assert_allclose(per.peaks[1:-1], 10.0 * h, rtol=5e-4)
    assert per.initial == "periodic" and per.warnings == ()

