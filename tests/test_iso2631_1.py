"""ISO 2631-1:1997 weightings and metrics (docs/criteria.md).

Sources of the reference numbers are given next to each test. The frequency-weighting
formulas and parameters are those of ISO 2631-1:1997 Annex A / ISO 8041 (docs/criteria.md).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import signal as sps

from sbhm.criteria.filtering import NotAtRestWarning, periodic_state
from sbhm.criteria.iso2631_1 import (
    MIN_FS_WEIGHTING,
    running_rms,
    vibration_metrics,
    weight,
    weighting_response,
    weighting_sos,
)
from sbhm.errors import InputError

# --------------------------------------------------------------------------- ISO 2631-1 Table 3

#: ISO 2631-1:1997 Table 3, weighting factors x 1000 at the nominal one-third-octave band
#: centres, written as printed (the number of digits fixes the rounding unit).
#: Confidence: the Wk entries 0.5–80 Hz agree with several independent transcriptions of the
#: table found in public code (e.g. 0.418, 0.459, …, 1.039, 1.054, 1.036, …, 0.132); the entries
#: below 0.5 Hz and above 80 Hz, and the Wd entries, are from the table as remembered by the
#: author of this test and are corroborated only by agreeing with the formula to the last digit
#: (as every listed entry does, to within the rounding, except the two noted below).
TABLE3_WK = {
    0.1: "31.2", 0.125: "48.6", 0.16: "79.0", 0.2: "121", 0.25: "182", 0.315: "263",
    0.4: "352", 0.5: "418", 0.63: "459", 0.8: "477", 1.0: "482", 1.25: "484", 1.6: "494",
    2.0: "531", 2.5: "631", 3.15: "804", 4.0: "967", 5.0: "1039", 6.3: "1054", 8.0: "1036",
    10.0: "988", 12.5: "902", 16.0: "768", 20.0: "636", 25.0: "513", 31.5: "405", 40.0: "314",
    50.0: "246", 63.0: "186", 80.0: "132", 100.0: "88.7", 125.0: "54.0", 160.0: "28.5",
    200.0: "15.2", 250.0: "7.90", 315.0: "3.98", 400.0: "1.95",
}
#: Wd, same source. 10 Hz is left out: transcriptions disagree (212 in some, 201/202 in others;
#: the formula gives 201.7, so "212" looks like a misprint or a transcription error).
TABLE3_WD = {
    0.1: "62.4", 0.125: "97.3", 0.16: "158", 0.2: "243", 0.25: "365", 0.315: "530",
    0.4: "713", 0.5: "853", 0.63: "944", 0.8: "992", 1.0: "1011", 1.25: "1008", 1.6: "968",
    2.0: "890", 2.5: "776", 3.15: "642", 4.0: "512", 5.0: "409", 6.3: "323", 8.0: "253",
    12.5: "161", 16.0: "125", 20.0: "100", 25.0: "80.0", 31.5: "63.2", 40.0: "49.4",
    50.0: "38.8", 63.0: "29.5", 80.0: "21.1", 100.0: "14.1", 125.0: "8.63", 160.0: "4.55",
    200.0: "2.43", 250.0: "1.26", 315.0: "0.64", 400.0: "0.31",
}
#: Entries where the printed value departs from the exact formula (evaluated at the nominal
#: frequency) by more than half a rounding unit, with the departure in units: Wk 1.25 Hz
#: (formula 484.55 -> would print 485) and 16 Hz (formula 768.70 -> 769). They are allowed one
#: unit; every other entry must match within half a unit (i.e. round to the printed value).
TABLE3_OFF_BY_ONE = {("k", 1.25), ("k", 16.0)}


def _unit(printed: str) -> float:
    """Rounding unit of a printed number: '54.0' -> 0.1, '1039' -> 1, '0.31' -> 0.01."""
    return 10.0 ** -len(printed.split(".")[1]) if "." in printed else 1.0


@pytest.mark.parametrize(
    "weighting,f,printed",
    [("k", f, v) for f, v in TABLE3_WK.items()] + [("d", f, v) for f, v in TABLE3_WD.items()],
)
def test_weighting_magnitude_matches_iso2631_1_table3(weighting, f, printed):
    """|W(j 2π f)| x 1000 at the nominal band centre against ISO 2631-1:1997 Table 3.

    The table is computed at the *nominal* centre frequencies: at the exact ones
    (10^(n/10)) e.g. Wk(16 Hz) would be 774, not 768.
    """
    computed = 1000.0 * abs(complex(weighting_response(f, weighting)))
    table = float(printed)
    allowed = (1.0 if (weighting, f) in TABLE3_OFF_BY_ONE else 0.5) * _unit(printed) + 1e-9
    assert abs(computed - table) <= allowed, (weighting, f, computed, table)


def test_wd_at_iso8041_reference_frequency():
    """Wd at its ISO 8041 reference frequency, ω = 100 rad/s (15.915 Hz): 0.1261 (ISO 8041
    reference-frequency table, as listed by ZETLAB's 'frequency weighting functions' page),
    4 significant digits."""
    value = abs(complex(weighting_response(100.0 / (2.0 * math.pi), "d")))
    assert value == pytest.approx(0.1261, abs=0.00005)


def test_weighting_shape_limits():
    """Structure of the analog weightings: zero DC gain (band-limiting high-pass), Wk's upward
    step makes Wk(1 Hz) ≈ (2.37/3.35)² x Wd-like plateau, names with or without 'W'."""
    assert abs(weighting_response(0.0, "k")) == 0.0
    assert abs(weighting_response(0.0, "d")) == 0.0
    np.testing.assert_allclose(weighting_response([1.0, 8.0], "Wk"), weighting_response([1.0, 8.0], "k"))
    # Wk at 1 Hz sits on the lower step plateau (2.37/3.35)² = 0.5005, reduced slightly by the
    # high-pass (|Hh(1 Hz)| = 0.987) and the a-v transition: 0.482 (Table 3).
    assert (2.37 / 3.35) ** 2 > abs(weighting_response(1.0, "k")) > 0.47
    with pytest.raises(InputError, match="weighting"):
        weighting_response(1.0, "b")
    with pytest.raises(InputError):
        weighting_response(-1.0, "k")


# --------------------------------------------------------------------------- time-domain filter


def _fit_sine(y: np.ndarray, t: np.ndarray, f: float) -> complex:
    """Complex amplitude c of y ≈ Re(c e^{j2πft}) by least squares."""
    basis = np.column_stack([np.cos(2 * np.pi * f * t), -np.sin(2 * np.pi * f * t)])
    (re, im), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(re, im)


@pytest.mark.parametrize("weighting", ["k", "d"])
@pytest.mark.parametrize("fs", [1000.0, 4000.0])
def test_time_domain_weighting_matches_exact_response_for_sines(weighting, fs):
    """Sines well inside the band (1–31.5 Hz): amplitude *and* phase of the steady-state
    output agree with the exact analog response within 1 % (complex error)."""
    t = np.arange(int(12 * fs)) / fs  # 12 s; the slowest mode (0.4 Hz high-pass) has decayed
    tail = t >= 9.0
    for f in (1.0, 2.0, 5.0, 8.0, 16.0, 31.5):
        y = weight(np.cos(2 * np.pi * f * t), fs, weighting)
        c = _fit_sine(y[tail], t[tail], f)
        h = complex(weighting_response(f, weighting))
        assert abs(c - h) / abs(h) < 0.01, (weighting, fs, f, c, h)


def test_time_domain_error_grows_towards_nyquist_as_documented():
    """The sections at fs = 250 Hz themselves lose about 15 % at 50 Hz (digital below analog),
    while below 5 Hz the loss is tiny; this is why weight() runs them at 1000 Hz or more."""
    fs = 250.0
    _, h = sps.sosfreqz(weighting_sos(fs, "k"), worN=[2.0, 50.0], fs=fs)
    ratio = np.abs(h) / np.abs(weighting_response([2.0, 50.0], "k"))
    assert abs(ratio[0] - 1) < 1e-3
    assert 0.82 < ratio[1] < 0.87


def test_chunked_filtering_equals_whole_record():
    """Streaming use: sosfilt in chunks carrying zi gives the same output as one pass. At
    fs = 1000 Hz weight() runs weighting_sos(fs) on the record itself."""
    fs = 1000.0
    rng = np.random.default_rng(1)
    x = rng.normal(size=5000)
    whole = weight(x, fs, "k", initial="zero")
    sos = weighting_sos(fs, "k")
    zi = np.zeros((sos.shape[0], 2))
    parts = []
    for chunk in np.array_split(x, 7):
        y, zi = sps.sosfilt(sos, chunk, zi=zi)
        parts.append(y)
    np.testing.assert_allclose(np.concatenate(parts), whole, rtol=0, atol=1e-12)


def test_low_rate_filters_the_upsampled_record():
    """Below 1000 Hz weight() is: upsample by L (resample_poly), run weighting_sos(L fs), keep
    every L-th sample. At 500 Hz, L = 2; at 250 Hz, L = 4."""
    rng = np.random.default_rng(2)
    x = rng.normal(size=3000)
    for fs, factor in ((500.0, 2), (250.0, 4)):
        up = sps.resample_poly(x, factor, 1, padtype="constant")
        expected = sps.sosfilt(weighting_sos(fs * factor, "k"), up)[::factor]
        np.testing.assert_allclose(weight(x, fs, "k", initial="zero"), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("fs", [1000.0, 250.0, 400.0])
def test_rest_start_rejects_an_offset_without_transient(fs):
    """initial='rest': a constant offset (gravity) changes nothing when the record starts at
    rest, also when the record is upsampled for the filtering (250 and 400 Hz: the offset is
    taken out before the resampling); with initial='zero' the same offset produces a large
    start-up transient. Quiet part checked: the first second, less, below 1000 Hz, the 10 input
    samples before the onset that the zero-phase upsampling filter (half-length 10 samples)
    lets the onset reach."""
    t = np.arange(int(5 * fs)) / fs
    s = np.where(t > 1.0, np.sin(2 * np.pi * 4.0 * (t - 1.0)), 0.0)
    g = 9.80665
    quiet = int(fs) if fs >= 1000.0 else int(fs) - 10
    np.testing.assert_allclose(weight(s + g, fs, "k"), weight(s, fs, "k"), rtol=0, atol=1e-9)
    assert np.max(np.abs(weight(s + g, fs, "k")[:quiet])) < 1e-9
    assert np.max(np.abs(weight(s + g, fs, "k", initial="zero")[:quiet])) > 1.0


# --------------------------------------------------------------------------- ISO 8041-1 tolerance at every rate

#: ISO 8041-1:2017 Table 4 (transition frequencies of Wk and Wd, 10^(k/10) Hz with k = -6, -2,
#: 18, 22) and Table 5 (limits on the factor: +12 %/-11 % between ft2 and ft3, +26 %/-21 % in the
#: skirts, +26 % and no lower limit outside), as transcribed by the phonometry library (the
#: project has not seen the printed tables). Written out here, independently of the module.
FT = (10 ** -0.6, 10 ** -0.2, 10 ** 1.8, 10 ** 2.2)


def _iso8041_band(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    upper = np.where((f >= FT[1]) & (f <= FT[2]), 0.12, 0.26)
    lower = np.where((f >= FT[1]) & (f <= FT[2]), -0.11, np.where((f > FT[0]) & (f < FT[3]), -0.21, -1.0))
    return upper, lower


def _multisine_gain(fs: float, freqs: np.ndarray, run) -> np.ndarray:
    """|gain| at each of ``freqs`` of the system ``run(x, fs)``: a sum of unit cosines (random
    phases) through it, 30 s, the first 12 s dropped (the 0.4 Hz high-pass transient has then
    decayed to e^(-1.78·12) ≈ 5e-10), joint least squares on the rest, read at a rate >= 1 kHz."""
    t = np.arange(int(30.0 * fs)) / fs
    phase = np.random.default_rng(7).uniform(0, 2 * np.pi, freqs.size)
    x = np.sum(np.cos(2 * np.pi * freqs[:, None] * t + phase[:, None]), axis=0)
    y = run(x, fs)
    step = max(1, int(fs // 1000))
    keep = np.flatnonzero(t >= 12.0)[::step]
    arg = 2 * np.pi * freqs[None, :] * t[keep, None] + phase[None, :]
    coef, *_ = np.linalg.lstsq(np.hstack([np.cos(arg), np.sin(arg)]), y[keep], rcond=None)
    return np.hypot(coef[: freqs.size], coef[freqs.size:])


#: Every rate class weight() treats differently: the minimum 250 Hz (L = 4), rates that are not
#: whole numbers, the edges of each factor (L = 4, 3, 2), 1000 Hz and above (L = 1).
ACCEPTED_RATES = [250.0, 256.0, 333.3, 400.0, 499.9, 500.0, 512.0, 999.0, 1000.0, 1024.0, 2000.0, 4096.0]


@pytest.mark.parametrize("weighting", ["k", "d"])
@pytest.mark.parametrize("fs", ACCEPTED_RATES)
def test_weighting_meets_iso8041_tolerance_at_every_accepted_rate(weighting, fs):
    """The magnitude of weight() at the one-third-octave frequencies 10^(k/10) from 0.25 Hz (ft1)
    up to 0.45 fs (the band the upsampling filter passes; 112 Hz at 250 Hz, past the 0.5–80 Hz
    nominal range) and at most 400 Hz lies inside the ISO 8041-1 tolerance band around the
    exact weighting. (Before the internal upsampling, fs = 250 Hz gave −16 %, −30 %, −58 % at
    50, 63, 80 Hz.)"""
    k = np.arange(-6, 27)
    freqs = 10.0 ** (k / 10.0)
    freqs = freqs[freqs < 0.45 * fs]
    gain = _multisine_gain(fs, freqs, lambda x, rate: weight(x, rate, weighting))
    ratio = gain / np.abs(weighting_response(freqs, weighting)) - 1.0
    upper, lower = _iso8041_band(freqs)
    bad = (ratio > upper) | (ratio < lower)
    assert not bad.any(), list(zip(freqs[bad].round(2), ratio[bad].round(3)))


def test_a_50_hz_sine_at_250_hz_has_the_weighted_rms():
    """The issue's example: a unit 50 Hz sine sampled at 250 Hz has a_w = |Wk(50 Hz)|/√2 =
    0.1738 m/s² (Table 3: 0.246); it gave 0.1469 (−15.5 %) before the upsampling. Within 2 %:
    the measured loss of the chain at 50 Hz and 250 Hz is 1.2 % (upsampling filter and the
    bilinear sections at 1 kHz together), rest start, 20 s so the onset is negligible."""
    fs, f = 250.0, 50.0
    t = np.arange(int(20 * fs)) / fs
    m = vibration_metrics(np.sin(2 * np.pi * f * t), fs, "k", check_start=False)
    exact = abs(complex(weighting_response(f, "k"))) / math.sqrt(2)
    assert exact == pytest.approx(0.1738, abs=5e-5)
    assert m.a_w == pytest.approx(exact, rel=0.02)


def test_weighting_sampling_rate_refused():
    with pytest.raises(InputError, match="250"):
        weight(np.zeros(1000), 200.0, "k")
    with pytest.raises(InputError, match="250"):
        weighting_sos(MIN_FS_WEIGHTING - 1.0, "d")
    for bad in (0.0, -100.0, float("nan"), float("inf"), "fast"):
        with pytest.raises(InputError, match="sampling rate"):
            weight(np.zeros(1000), bad, "k")
    weighting_sos(MIN_FS_WEIGHTING, "k")  # the minimum itself is accepted


# --------------------------------------------------------------------------- ISO 2631-1 metrics


def test_metrics_of_a_sine_closed_form():
    """Pass-through (weighting=None), cosine of amplitude A over an integer number of periods,
    sampled on the peaks: a_w = A/√2, MTVV = A/√2 (the 1-s window holds 4 whole periods),
    VDV = (∫A⁴cos⁴ dt)^{1/4} = A (3T/8)^{1/4}, crest factor √2. With N = 250 samples per period
    the rectangle sums of cos² and cos⁴ are exact, so the match is to rounding."""
    A, f, fs, T = 2.0, 4.0, 1000.0, 10.0
    t = np.arange(int(T * fs)) / fs
    m = vibration_metrics(A * np.cos(2 * np.pi * f * t), fs, weighting=None)
    assert m.a_w == pytest.approx(A / math.sqrt(2), rel=1e-12)
    assert m.mtvv == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert m.vdv == pytest.approx(A * (3 * T / 8) ** 0.25, rel=1e-12)
    assert m.crest_factor == pytest.approx(math.sqrt(2), rel=1e-12)
    assert m.duration == pytest.approx(T)
    assert m.weighting == "none"
    assert m.mtvv_ratio == pytest.approx(1.0, rel=1e-9)
    assert m.vdv_ratio == pytest.approx((3 / 8) ** 0.25 * 2 ** 0.5, rel=1e-9)  # VDV/(a_w T^¼)


def test_metrics_of_a_weighted_sine():
    """Wk-weighted sine at 5 Hz for 60 s: a_w and VDV equal the closed forms for
    a sine of amplitude |Wk(5 Hz)|·A (1.039·A, Table 3) within 1 % (the start-up transient is
    small in a 60-s record). The MTVV does see the onset transient (the first windows lie
    slightly above the steady value), so the running r.m.s. is checked against the closed form
    after 3 s (5 whole periods per 1-s window) and the MTVV bounded by it; likewise the crest
    factor. A sine that starts at its first sample trips the start-up check (its slope is not
    zero there), as documented: the check cannot tell an onset at sample 0 from a cut."""
    A, f, fs, T = 1.5, 5.0, 1000.0, 60.0
    t = np.arange(int(T * fs)) / fs
    with pytest.warns(NotAtRestWarning, match="does not start at rest"):
        m = vibration_metrics(A * np.sin(2 * np.pi * f * t), fs, "k")
    assert len(m.warnings) == 1 and m.initial == "rest"
    aw = abs(complex(weighting_response(f, "k"))) * A
    assert m.a_w == pytest.approx(aw / math.sqrt(2), rel=0.01)
    steady = running_rms(m.weighted, fs)[int(3 * fs):]
    np.testing.assert_allclose(steady, aw / math.sqrt(2), rtol=1e-3)
    assert aw / math.sqrt(2) <= m.mtvv < 1.03 * aw / math.sqrt(2)
    assert m.vdv == pytest.approx(aw * (3 * T / 8) ** 0.25, rel=0.01)
    # the crest factor sees the onset overshoot (3 %); the steady peak gives √2
    assert math.sqrt(2) <= m.crest_factor < 1.05 * math.sqrt(2)
    assert np.max(np.abs(m.weighted[int(3 * fs):])) / m.a_w == pytest.approx(math.sqrt(2), rel=0.01)
    assert m.weighting == "k"
    assert m.weighted.shape == t.shape


def test_running_rms_and_mtvv_locate_a_burst():
    """A 1-s burst of a sine (amplitude 3) in silence: the running r.m.s. peaks at 3/√2 for the
    window that covers exactly the burst, and MTVV/a_w reflects the intermittency."""
    fs = 400.0
    n = int(10 * fs)
    x = np.zeros(n)
    i0 = int(4 * fs)
    k = np.arange(int(fs))
    x[i0 : i0 + int(fs)] = 3.0 * np.sin(2 * np.pi * 5.0 * k / fs)
    rr = running_rms(x, fs, 1.0)
    assert rr.size == n - int(fs) + 1
    assert rr.max() == pytest.approx(3 / math.sqrt(2), rel=1e-12)
    assert int(np.argmax(rr)) == i0
    m = vibration_metrics(x, fs, weighting=None)
    assert m.mtvv_time == pytest.approx((i0 + fs - 1) / fs)
    assert m.mtvv_ratio == pytest.approx(math.sqrt(10), rel=1e-9)  # a_w = (3/√2)/√10


def test_metrics_bad_input():
    fs = 1000.0
    x = np.sin(np.arange(3000) / 50.0)
    bad = x.copy()
    bad[17] = np.nan
    with pytest.raises(InputError, match="sample 17"):
        vibration_metrics(bad, fs, "k")
    with pytest.raises(InputError, match="shorter"):
        vibration_metrics(x[:999], fs, "k")  # 0.999 s < tau = 1 s
    with pytest.raises(InputError, match="at least 2"):
        vibration_metrics(x[:1], fs, weighting=None)
    with pytest.raises(InputError, match="one-dimensional"):
        vibration_metrics(np.ones((2, 2000)), fs, "k")
    with pytest.raises(InputError, match="tau"):
        vibration_metrics(x, fs, "k", tau=0.0)
    with pytest.raises(InputError, match="weighting"):
        vibration_metrics(x, fs, "z")
    with pytest.raises(InputError, match="initial must be 'rest', 'periodic' or 'zero'"):
        vibration_metrics(x, fs, "k", initial="warm")
    with pytest.raises(InputError, match="initial"):
        weight(x, fs, "k", initial="steady")  # the earlier name of "rest"
    # a zero signal: a_w = 0, crest factor undefined (NaN), no exception
    m = vibration_metrics(np.zeros(2000), fs, weighting=None)
    assert m.a_w == 0.0 and math.isnan(m.crest_factor)


# --------------------------------------------------------------------------- start-up


@pytest.mark.parametrize("fs", [1000.0, 250.0])
def test_record_cut_mid_vibration_warns_and_periodic_start_is_exact(fs):
    """A 1 Hz cosine (whole periods, 20 s) on top of gravity, Wd: the record starts at a peak,
    in the middle of the motion. With initial='rest' the filter takes the past as held at the
    first sample, and the start-up transient raises the MTVV by 14 % (measured) over the steady
    value |Wd(1 Hz)|/√2 of the closed form: the check warns, and the sentence is in warnings.
    With initial='periodic' the record is one period of the steady state, so a_w, MTVV and
    VDV = |Wd|·(3T/8)^(1/4) are the closed forms: to 1e-6 at 1000 Hz (rounding of the state
    solve), 1e-4 at 250 Hz (the periodic upsampling filter's ripple, measured 2e-5)."""
    f, T, g = 1.0, 20.0, 9.80665
    t = np.arange(int(T * fs)) / fs
    x = np.cos(2 * np.pi * f * t) + g
    w = abs(complex(weighting_response(f, "d")))
    with pytest.warns(NotAtRestWarning, match="Wd weighting: the record does not start at rest"):
        rest = vibration_metrics(x, fs, "d")
    assert len(rest.warnings) == 1 and "initial='periodic'" in rest.warnings[0]
    assert rest.mtvv > 1.10 * w / math.sqrt(2)
    tol = 1e-6 if fs >= 1000.0 else 1e-4
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        per = vibration_metrics(x, fs, "d", initial="periodic")
    assert per.warnings == () and per.initial == "periodic"
    assert per.a_w == pytest.approx(w / math.sqrt(2), rel=tol)
    assert per.mtvv == pytest.approx(w / math.sqrt(2), rel=tol)
    assert per.vdv == pytest.approx(w * (3 * T / 8) ** 0.25, rel=tol)


def test_records_that_start_at_rest_give_no_warning():
    """Rest before the motion (gravity offset, 0.5 s of rest, then a burst or a shock), at 1000 Hz
    and at 250 Hz: no warning, nothing in warnings. check_start=False silences the check."""
    g = 9.80665
    for fs in (1000.0, 250.0):
        t = np.arange(int(4 * fs)) / fs
        burst = g + np.where(t > 0.5, np.sin(2 * np.pi * 4.0 * (t - 0.5)), 0.0)
        shock = g + np.where((t > 0.5) & (t < 0.52), 30.0 * np.sin(np.pi * (t - 0.5) / 0.02), 0.0)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for x in (burst, shock):
                assert vibration_metrics(x, fs, "k").warnings == ()
                assert vibration_metrics(x, fs, "d").warnings == ()
            cut = np.cos(2 * np.pi * t)
            assert vibration_metrics(cut, fs, "d", check_start=False).warnings == ()


def test_band_limited_noise_cut_out_of_a_record_is_flagged():
    """Twenty 20-s pieces of 0.5–2 Hz Gaussian noise cut from a long record at 1000 Hz: the
    rule flags a cut piece with probability about 97 % (value and slope two independent normal
    variables, both within 0.25 σ with probability 0.197² = 3.9 %); at least 16 of the 20 (the
    fixed seeds give 19)."""
    from scipy import signal as sps

    fs = 1000.0
    sos = sps.butter(2, (0.5, 2.0), btype="bandpass", fs=fs, output="sos")
    flagged = 0
    for seed in range(20):
        x = sps.sosfilt(sos, np.random.default_rng(seed).normal(size=int(60 * fs)))[int(30 * fs):int(50 * fs)]
        with warnings.catch_warnings(record=True):
            warnings.simplefilter("always")
            flagged += bool(vibration_metrics(x, fs, "d").warnings)
    assert flagged >= 16


def test_periodic_state_is_the_state_after_the_record():
    """periodic_state(sos, x): starting from it, the state after x is the same state (the
    definition of the periodic steady state), for the Wk sections at 1 kHz and a 3-s random
    record (1e-12 of the state's size)."""
    sos = weighting_sos(1000.0, "k")
    x = np.random.default_rng(3).normal(size=3000)
    z0 = periodic_state(sos, x)
    _, z1 = sps.sosfilt(sos, x, zi=z0)
    np.testing.assert_allclose(z1, z0, rtol=0, atol=1e-12 * np.max(np.abs(z0)))

