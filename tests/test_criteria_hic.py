"""HIC15 / HIC36: the supremum over the signal taken as linear between samples (window ends
anywhere, docs/criteria.md). Closed forms on coarse and non-uniform grids, an independent
brute force on refined grids, window limits, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sbhm.criteria import HIC15_LIMIT, HIC36_LIMIT, hic, hic15, hic36
from sbhm.errors import InputError


def _knots(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Independent of the module: |a| as knots, zero crossings of the linear pieces added."""
    a = np.asarray(a, dtype=float)
    t = np.asarray(t, dtype=float)
    tt, aa = [t[0]], [a[0]]
    for k in range(t.size - 1):
        if a[k] * a[k + 1] < 0:
            tt.append(t[k] + (t[k + 1] - t[k]) * a[k] / (a[k] - a[k + 1]))
            aa.append(0.0)
        tt.append(t[k + 1])
        aa.append(a[k + 1])
    return np.array(tt), np.abs(np.array(aa))


def _exact_f(a: np.ndarray, t: np.ndarray, t1: float, t2: float) -> float:
    """HIC of the one window [t1, t2] of the piecewise-linear signal: t1 and t2 inserted as knots,
    trapezoid over the knots between (exact for a piecewise-linear integrand)."""
    tk, ak = _knots(a, t)
    g = np.concatenate([[t1], tk[(tk > t1) & (tk < t2)], [t2]])
    ag = np.interp(g, tk, ak)
    s = float(np.sum(0.5 * (ag[1:] + ag[:-1]) * np.diff(g)))
    return (t2 - t1) * (max(s, 0.0) / (t2 - t1)) ** 2.5


def _pairs(tg: np.ndarray, ag: np.ndarray, w: float) -> float:
    """Best window over pairs of points of the grid ``tg`` (values ``ag`` >= 0), every lag."""
    v = np.concatenate([[0.0], np.cumsum(0.5 * (ag[1:] + ag[:-1]) * np.diff(tg))])
    best, lag = 0.0, 1
    while lag < tg.size:
        d = tg[lag:] - tg[:-lag]
        ok = d <= w * (1 + 1e-9)
        if not ok.any():
            break
        f = np.where(ok, np.maximum(v[lag:] - v[:-lag], 0.0) ** 2.5 / d**1.5, 0.0)
        best = max(best, float(f.max()))
        lag += 1
    return best


def _sample_pairs(a: np.ndarray, t: np.ndarray, w: float) -> float:
    """The earlier definition: windows between sample instants only (a lower bound)."""
    return _pairs(np.asarray(t, dtype=float), np.abs(np.asarray(a, dtype=float)), w)


def _refined(a: np.ndarray, t: np.ndarray, w: float, k: int) -> float:
    """Windows between the points of a grid with every segment cut into ``k`` equal parts: a
    lower bound of the supremum that converges to it as k grows."""
    tk, ak = _knots(a, t)
    fine = np.concatenate([np.linspace(tk[m], tk[m + 1], k, endpoint=False) for m in range(tk.size - 1)] + [tk[-1:]])
    return _pairs(fine, np.interp(fine, tk, ak), w)


def _trapezoid(height: float, plateau: float, edge: float) -> float:
    """Closed form: HIC of a plateau of ``height`` lasting ``plateau`` with linear edges of
    ``edge`` (symmetric; window not binding). The optimum reaches ε into each edge where
    a = 0.6 S/D, i.e. 1.4 ε² + (L − 0.8 h) ε − 0.4 L h = 0; then S = A L + 2 A (ε − ε²/(2h)),
    D = L + 2 ε."""
    L, h = plateau, edge
    eps = (-(L - 0.8 * h) + math.sqrt((L - 0.8 * h) ** 2 + 2.24 * L * h)) / 2.8
    s = height * L + 2 * height * (eps - eps * eps / (2 * h))
    d = L + 2 * eps
    return s**2.5 / d**1.5


@pytest.mark.parametrize("window", [0.015, 0.036])
def test_constant_acceleration_gives_a_to_the_2_5_times_w(window: float) -> None:
    # a constant a over longer than W: every window gives (t2-t1) a^2.5, so the longest
    # (W exactly, a whole number of 0.1 ms steps) wins. 1e-12: rounding of the cumulative
    # integral.
    t = np.arange(1001) * 1e-4
    a = np.full(t.size, 60.0)
    r = hic(a, t, window)
    assert r.value == pytest.approx(60.0**2.5 * window, rel=1e-12)
    assert r.t2 - r.t1 == pytest.approx(window, abs=1e-12)
    assert r.window == window


def test_rectangular_pulse_shorter_than_the_window() -> None:
    # A 10 ms plateau of 80 g (linear 0.2 ms edges) inside a 15 ms window: the closed form of
    # the trapezoid (1e-12: rounding), between the plateau alone and plateau + both edges at full
    # height.
    t = np.arange(0, 0.06, 2e-4)
    a = np.interp(t, [0, 0.02, 0.0202, 0.0302, 0.0304, 0.06], [0, 0, 80, 80, 0, 0])
    r = hic15(a, t)
    assert 80.0**2.5 * 0.010 <= r.value <= 80.0**2.5 * 0.0104
    assert r.value == pytest.approx(_trapezoid(80.0, 0.010, 2e-4), rel=1e-12)
    assert r.value == pytest.approx(_exact_f(a, t, r.t1, r.t2), rel=1e-12)


def test_50_g_step_sampled_at_1_khz() -> None:
    # The example: 50 g for 10 ms (11 samples at 1 kHz, so 1 ms linear edges). Between
    # sample instants the best window is the plateau, 0.010·50^2.5 = 176.8; the signal those
    # samples describe has HIC15 = 183.9 (closed form of the trapezoid), its window reaching
    # 0.409 ms into each edge.
    t = np.arange(0, 0.031, 1e-3)
    a = np.where((t > 0.0095) & (t < 0.0205), 50.0, 0.0)
    r = hic15(a, t)
    assert _sample_pairs(a, t, 0.015) == pytest.approx(176.78, abs=0.01)
    assert r.value == pytest.approx(_trapezoid(50.0, 0.010, 1e-3), rel=1e-12)
    assert round(r.value, 1) == 183.9
    assert r.t1 == pytest.approx(0.010 - 4.0929e-4, abs=1e-7)
    assert r.t2 == pytest.approx(0.020 + 4.0929e-4, abs=1e-7)


@pytest.mark.parametrize("lag", [8, 13, 14])
def test_plateau_of_any_length_on_a_coarse_grid(lag: int) -> None:
    # A plateau of 90 g over `lag` steps of 1 ms, zero outside (so 1 ms linear edges): the
    # closed form of the trapezoid, also for lag 14 whose optimal window (14.81 ms) is just
    # inside W = 15 ms.
    dt = 1e-3
    t = np.arange(60) * dt
    a = np.zeros(t.size)
    a[20:21 + lag] = 90.0
    r = hic15(a, t)
    assert r.value == pytest.approx(_trapezoid(90.0, lag * dt, dt), rel=1e-12)
    assert r.t2 - r.t1 <= 0.015
    assert r.value > 90.0**2.5 * lag * dt  # more than the plateau between samples


def test_window_bound_on_a_coarse_grid() -> None:
    # The same 14 ms plateau with W = 14.5 ms: the window is bound (D = W) and on D = W the
    # best window has a(t1) = a(t2): by symmetry ε = 0.25 ms into each edge, a = 90 (1 − ε/h),
    # S = 90 (0.014 + 2 (ε − ε²/(2h))), HIC = S^2.5/W^1.5.
    dt, w = 1e-3, 0.0145
    t = np.arange(60) * dt
    a = np.zeros(t.size)
    a[20:35] = 90.0
    r = hic(a, t, w)
    eps = 0.25e-3
    s = 90.0 * (0.014 + 2 * (eps - eps * eps / (2 * dt)))
    assert r.value == pytest.approx(s**2.5 / w**1.5, rel=1e-12)
    assert r.t2 - r.t1 == pytest.approx(w, rel=1e-9)
    assert r.t1 == pytest.approx(0.020 - eps, abs=1e-9)


@pytest.mark.parametrize("rise, fall", [(0.007, 0.013), (0.010, 0.010), (0.016, 0.004)])
def test_triangle_on_nine_uneven_samples(rise: float, fall: float) -> None:
    # A triangle of 100 g rising over `rise` and falling over `fall` (T = 20 ms), given by 9
    # samples at uneven times on its edges (the same piecewise-linear signal as its 3 corners).
    # On the level a(t1) = a(t2) = u A: D = T (1 − u), S = A T (1 − u²)/2, and a = 0.6 S/D gives
    # u = 3/7 whatever the asymmetry: HIC = A^2.5 T (20/49)^2.5/(4/7)^1.5 = 492.8 (D = 11.4 ms,
    # inside W = 15 ms). With W = 8 ms the window binds: u = 1 − W/T, HIC = W (S/W)^2.5.
    peak, total = 100.0, rise + fall
    t = np.concatenate([rise * np.array([0.0, 0.31, 0.55, 1.0]), rise + fall * np.array([0.2, 0.5, 0.93, 1.0]), [total + 0.004]])
    a = np.interp(t, [0.0, rise, total], [0.0, peak, 0.0])
    r = hic15(a, t)
    free = peak**2.5 * total * (20 / 49) ** 2.5 / (4 / 7) ** 1.5
    assert r.value == pytest.approx(free, rel=1e-12)
    assert r.t2 - r.t1 == pytest.approx(4 / 7 * total, rel=1e-9)
    w = 0.008
    u = 1 - w / total
    s = peak * total * (1 - u * u) / 2
    assert hic(a, t, w).value == pytest.approx(w * (s / w) ** 2.5, rel=1e-12)
    assert hic(a, t, w).value > _sample_pairs(a, t, w)


def test_zero_crossing_inside_a_sample_step() -> None:
    # a from -A to +A in one step T: |a| is a V with its zero at T/2, not the constant A that the
    # two samples' magnitudes give. Best window: the whole step (S = A T/2; ∂f/∂t2 > 0 at T), so
    # HIC = A^2.5 T / 2^2.5 for W >= T; the knot at the crossing makes it exact.
    A, T = 80.0, 0.010
    r = hic15([-A, A], [0.0, T])
    assert r.value == pytest.approx(A**2.5 * T / 2**2.5, rel=1e-12)
    assert (r.t1, r.t2) == (0.0, T)


@pytest.mark.parametrize("window", [0.003, 0.015, 0.036])
def test_half_sine_matches_a_refined_brute_force(window: float) -> None:
    # A 20 ms half-sine of 100 g on a 0.5 ms grid: at least the sample-pair value, at least and
    # within 1e-5 of the windows between the points of the grid refined 40 times (the measured
    # gap is below 1e-7: the optimum is smooth, the refined grid within 6 µs of it), and the
    # reported window gives the value (1e-12).
    t = np.arange(0, 0.05, 5e-4)
    a = np.where((t > 0.01) & (t < 0.03), 100.0 * np.sin(np.pi * (t - 0.01) / 0.02), 0.0)
    r = hic(a, t, window)
    fine = _refined(a, t, window, 40)
    assert r.value >= _sample_pairs(a, t, window)
    assert fine * (1 - 1e-12) <= r.value <= fine * (1 + 1e-5)
    assert r.value == pytest.approx(_exact_f(a, t, r.t1, r.t2), rel=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_random_signals_on_uneven_time_match_a_refined_brute_force(seed: int) -> None:
    # Non-uniform time and jagged signals with zero stretches exercise every kind of candidate
    # and the pruning: the value is at least every window between points of the grid refined 80
    # times, and within 2e-4 of it (measured gaps up to 1.5e-4 when D = W, where the refined
    # grid's error is first order in its step); the reported window gives the value (1e-12); no
    # random small move of (t1, t2) does better.
    rng = np.random.default_rng(seed)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(2e-4, 1.5e-3, 70))])
    a = rng.gamma(2.0, 30.0, t.size) * (rng.uniform(size=t.size) < 0.7)
    moves = np.random.default_rng(100 + seed).normal(0, 3e-5, (300, 2))
    for window in (0.015, 0.036):
        r = hic(a, t, window)
        fine = _refined(a, t, window, 80)
        assert fine * (1 - 1e-12) <= r.value <= fine * (1 + 2e-4)
        assert r.value == pytest.approx(_exact_f(a, t, r.t1, r.t2), rel=1e-12)
        for d1, d2 in moves:
            x1, x2 = r.t1 + d1, r.t2 + d2
            if t[0] <= x1 < x2 <= t[-1] and x2 - x1 <= window:
                assert _exact_f(a, t, x1, x2) <= r.value * (1 + 1e-12)


def test_pruned_search_on_a_long_record() -> None:
    # 5 000 samples at 10 kHz, a head strike on vibration noise: at least the full search over
    # sample pairs and within 1e-4 of it (at 10 kHz the windows between samples miss little), and
    # the reported window gives the value.
    rng = np.random.default_rng(11)
    t = np.arange(5000) * 1e-4
    a = np.abs(rng.normal(0, 3, t.size)) + np.where(np.abs(t - 0.25) < 0.004, 150 * np.cos(np.pi * (t - 0.25) / 0.008), 0)
    for window in (0.015, 0.036):
        r = hic(a, t, window)
        full = _sample_pairs(a, t, window)
        assert full <= r.value <= full * (1 + 1e-4)
        assert r.value == pytest.approx(_exact_f(a, t, r.t1, r.t2), rel=1e-12)


def test_windows_never_exceed_w_and_hic36_bounds_hic15() -> None:
    t = np.arange(0, 0.2, 1e-4)
    a = 40 + 30 * np.sin(2 * np.pi * 15 * t)
    r15, r36 = hic15(a, t), hic36(a, t)
    assert 0 < r15.t2 - r15.t1 <= 0.015 + 1e-12
    assert 0 < r36.t2 - r36.t1 <= 0.036 + 1e-12
    assert r36.value >= r15.value


def test_magnitude_is_used() -> None:
    # A 1-D head acceleration is signed; its resultant is |a|.
    t = np.arange(0, 0.05, 5e-4)
    a = np.where((t > 0.01) & (t < 0.03), 100.0 * np.sin(np.pi * (t - 0.01) / 0.02), 0.0)
    assert hic15(-a, t).value == hic15(a, t).value


def test_zero_signal() -> None:
    r = hic15(np.zeros(50), np.arange(50) * 1e-3)
    assert (r.value, r.t1, r.t2) == (0.0, 0.0, 0.0)


def test_criteria() -> None:
    t = np.arange(1001) * 1e-4
    a = np.full(t.size, 60.0)  # HIC15 = 418.3, HIC36 = 1004
    c15, c36 = hic15(a, t).criterion(), hic36(a, t).criterion()
    assert (c15.name, c15.limit, c15.passed) == ("hic15", HIC15_LIMIT, True)
    assert (c36.name, c36.limit, c36.passed) == ("hic36", HIC36_LIMIT, False)
    assert HIC15_LIMIT == 700.0 and HIC36_LIMIT == 1000.0
    assert c36.margin == pytest.approx((1000 - 60**2.5 * 0.036) / 1000, rel=1e-12)
    assert "FMVSS 208" in c15.source
    other = hic(a, t, 0.010)
    with pytest.raises(InputError, match="no standard limit"):
        other.criterion()
    assert other.criterion(limit=500.0).limit == 500.0


@pytest.mark.parametrize("window", [0.0, -0.015, math.nan, "long"])
def test_bad_window_is_refused(window: object) -> None:
    with pytest.raises(InputError, match="HIC window"):
        hic(np.ones(10), np.arange(10) * 1e-3, window)  # type: ignore[arg-type]


def test_window_shorter_than_the_sampling_fits_between_samples() -> None:
    # Windows end anywhere, so a 5 ms window fits inside a 10 ms sample step: a constant a gives
    # W a^2.5 exactly. (The search over sample pairs refused this.)
    r = hic(np.full(10, 60.0), np.arange(10) * 1e-2, 0.005)
    assert r.value == pytest.approx(60.0**2.5 * 0.005, rel=1e-12)
    assert r.t2 - r.t1 == pytest.approx(0.005, rel=1e-9)


@pytest.mark.parametrize(
    "a, t, match",
    [
        ([], [], "at least 2 samples"),
        ([1.0], [0.0], "at least 2 samples"),
        ([1.0, math.inf], [0.0, 1.0], "finite"),
        ([1.0, 2.0], [0.0, math.nan], "finite"),
        ([1.0, 2.0], [0.0, 1e-3, 2e-3], "the time column has 3 values but the signal has 2"),
        ([1.0, 2.0, 3.0], [0.0, 2e-3, 1e-3], "strictly increasing"),
        (["x", "y"], [0.0, 1.0], "numbers"),
    ],
)
def test_bad_input_is_refused(a: object, t: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        hic15(a, t)
