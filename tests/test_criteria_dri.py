"""DRI (Stech & Payne 1969): analytic step and impulse, linearity, independent integration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sbhm.criteria import DRI_LIMIT_MIL_S_9479, DRI_LIMIT_STANAG_4569, dri
from sbhm.criteria.dri import DRI_OMEGA, DRI_ZETA, G
from sbhm.errors import InputError

W, Z = DRI_OMEGA, DRI_ZETA
SQ = math.sqrt(1 - Z * Z)


def _shock(t: np.ndarray) -> np.ndarray:
    """An upthrow-like seat acceleration [m/s^2]: 20 ms ramp to 10 m/s, flight at -g, a
    5 ms roof stop, then the fall (docs/physics.md §5 defaults)."""
    a = np.zeros_like(t)
    a[(t >= 0.01) & (t < 0.03)] = 10.0 / 0.02
    a[(t >= 0.03) & (t < 0.08)] = -G
    vf = 10.0 - G * 0.05
    a[(t >= 0.08) & (t < 0.085)] = -(vf + 0.3 * vf) / 0.005
    a[t >= 0.085] = -G
    return a


def test_constants() -> None:
    assert (W, Z, G) == (52.9, 0.224, 9.80665)
    assert DRI_LIMIT_STANAG_4569 == 17.7
    assert DRI_LIMIT_MIL_S_9479 == 18.0


@pytest.mark.parametrize("fs", [1_000.0, 20_000.0])
def test_one_g_step_gives_the_analytic_overshoot(fs: float) -> None:
    # A 1 g step from rest: x(t) = g/w^2 [1 - e^{-zwt}(cos wd t + z/sqrt(1-z^2) sin wd t)],
    # peak 1 + exp(-z pi / sqrt(1 - z^2)) times the static g/w^2 at t = pi/wd. The
    # integration is exact for this (piecewise-constant) input and the peak is refined
    # between samples, so even 1 kHz sampling holds 1e-12 (rounding) on the value and
    # 1e-9 s on the time (the peak is flat there: x' = 0).
    t = np.arange(0, 0.5, 1 / fs)
    r = dri(np.full(t.size, G), t)
    expected = 1 + math.exp(-Z * math.pi / SQ)
    assert expected == pytest.approx(1.4857, abs=1e-4)
    assert r.value == pytest.approx(expected, rel=1e-12)
    assert r.time_s == pytest.approx(math.pi / (W * SQ), abs=1e-9)
    # The samples themselves follow the closed form (exact integration: 1e-12 relative).
    wd = W * SQ
    closed = G / W**2 * (1 - np.exp(-Z * W * t) * (np.cos(wd * t) + Z / SQ * np.sin(wd * t)))
    np.testing.assert_allclose(r.compression, closed, rtol=0, atol=1e-12 * G / W**2)


@pytest.mark.parametrize("before", [False, True])
def test_peak_refinement_between_samples(before: bool) -> None:
    # Coarse grids (~1 kHz) where no sample falls on the peak t* = pi/wd: the largest
    # sample is below the true peak, and the refined value is the analytic one (1e-12)
    # whether the peak lies after the largest sample (step dt = t*/60.2) or before it
    # (dt = t*/60.8). Both sides of the refinement are used.
    tpk = math.pi / (W * SQ)
    dt = tpk / (60.2 if before else 60.8)
    t = np.arange(0, 0.5, dt)
    r = dri(np.full(t.size, G), t)
    k = int(np.argmax(r.compression))
    assert (t[k] < tpk) == before
    assert W**2 * r.compression.max() / G < r.value - 1e-7
    assert r.value == pytest.approx(1 + math.exp(-Z * math.pi / SQ), rel=1e-12)
    assert r.time_s == pytest.approx(tpk, abs=1e-9)


def test_short_pulse_limit() -> None:
    # An impulse dV gives x = dV e^{-zwt} sin(wd t)/wd, maximal where tan(wd t) = sqrt(1-z^2)/z:
    # x_max = dV/w exp(-z atan(sqrt(1-z^2)/z)/sqrt(1-z^2)), so DRI = (w/g) exp(...) dV.
    k = W / G * math.exp(-Z * math.atan(SQ / Z) / SQ)
    assert k == pytest.approx(3.96, abs=5e-3)  # the number docs/criteria.md quotes
    # A 50 us half-sine of about 2 m/s: the finite duration changes the peak by
    # O((w tau)^2) = 7e-6 times a small factor (1.7e-7 measured), so 1e-6 relative. dV is the area of the input as sampled
    # (trapezoid: the integrator treats the input as piecewise linear), 3e-4 below the
    # half-sine's own 2 m/s at 50 samples per pulse.
    tau = 5e-5
    t = np.arange(0.0, 0.2, tau / 50)
    a = np.where(t < tau, 2.0 * math.pi / (2 * tau) * np.sin(math.pi * t / tau), 0.0)
    dv = float(np.trapezoid(a, t))
    assert dv == pytest.approx(2.0, rel=1e-3)
    assert dri(a, t).value == pytest.approx(k * dv, rel=1e-6)
    # Twice as short: the deviation from the impulse limit falls about 4-fold, O(tau^2).
    tau2 = tau / 2
    a2 = np.where(t < tau2, 2.0 * math.pi / (2 * tau2) * np.sin(math.pi * t / tau2), 0.0)
    e1 = abs(dri(a, t).value / (k * dv) - 1)
    e2 = abs(dri(a2, t).value / (k * float(np.trapezoid(a2, t))) - 1)
    assert 2.5 < e1 / e2 < 6


def test_linear_in_amplitude_and_superposition() -> None:
    # The model is linear: scaling the input scales the history (1e-12: rounding), and
    # histories add.
    t = np.arange(0.0, 0.3, 1e-4)
    a = _shock(t)
    b = 30.0 * np.sin(2 * np.pi * 6.0 * t)
    r1, r3 = dri(a, t), dri(3.0 * a, t)
    np.testing.assert_allclose(r3.compression, 3.0 * r1.compression, rtol=0, atol=1e-12 * np.abs(r3.compression).max())
    assert r3.value == pytest.approx(3.0 * r1.value, rel=1e-12)
    np.testing.assert_allclose(dri(a + b, t).compression, r1.compression + dri(b, t).compression,
                               rtol=0, atol=1e-12 * np.abs(r3.compression).max())


@pytest.mark.parametrize("uniform", [True, False])
def test_independent_integration_agrees(uniform: bool) -> None:
    # solve_ivp (DOP853, rtol 1e-12) on the same equation with the input interpolated
    # linearly between samples, integrated sample interval by interval so that no step
    # straddles a kink of the input. Agreement 1e-8 of the peak: the ODE solver's error.
    if uniform:
        t = np.arange(0.0, 0.2, 2e-4)
    else:
        rng = np.random.default_rng(3)
        t = np.concatenate([[0.0], np.cumsum(rng.uniform(5e-5, 4e-4, 800))])
    a = _shock(t)
    r = dri(a, t)

    def rhs(s: float, y: np.ndarray) -> list[float]:
        return [y[1], float(np.interp(s, t, a)) - 2 * Z * W * y[1] - W * W * y[0]]

    y = np.zeros(2)
    ref = [0.0]
    for k in range(t.size - 1):
        sol = solve_ivp(rhs, (t[k], t[k + 1]), y, method="DOP853", rtol=1e-12, atol=1e-15)
        y = sol.y[:, -1]
        ref.append(y[0])
    ref_arr = np.array(ref)
    scale = np.abs(ref_arr).max()
    np.testing.assert_allclose(r.compression, ref_arr, rtol=0, atol=1e-8 * scale)
    assert r.value == pytest.approx(W**2 * ref_arr.max() / G, rel=1e-3)  # refined >= sampled
    assert r.value >= W**2 * ref_arr.max() / G - 1e-8


def test_one_g_baseline() -> None:
    # initial="1g": input a + g from the static compression g/w^2. Linear model: the
    # history is the rest one plus g/w^2, the value the rest one plus 1 (1e-12), and the
    # criterion compares the rest-convention DRI.
    t = np.arange(0.0, 0.3, 1e-4)
    a = _shock(t)
    rest, one = dri(a, t), dri(a, t, initial="1g")
    np.testing.assert_allclose(one.compression - rest.compression, G / W**2, rtol=1e-9)
    assert one.value == pytest.approx(rest.value + 1.0, rel=1e-12)
    assert one.criterion().value == pytest.approx(rest.criterion().value, rel=1e-12)
    # At rest the 1g model stays at its static compression: DRI 1.
    still = dri(np.zeros(100), np.arange(100) * 1e-3, initial="1g")
    np.testing.assert_allclose(still.compression, G / W**2, rtol=1e-12)
    assert still.value == pytest.approx(1.0, rel=1e-12)


def test_sign_convention() -> None:
    # Upward seat acceleration compresses the spine (x > 0); a downward one extends it,
    # and from rest the maximum compression is then the initial 0: DRI 0.
    t = np.arange(0.0, 0.2, 1e-4)
    up, down = dri(np.full(t.size, 50.0), t), dri(np.full(t.size, -50.0), t)
    assert up.compression[100] > 0 > down.compression[100]
    assert down.value == 0.0 and down.time_s == 0.0


def test_criterion() -> None:
    t = np.arange(0.0, 0.3, 1e-4)
    r = dri(_shock(t), t)
    c = r.criterion()
    assert c.name == "dri" and c.unit == "" and c.limit == 17.7
    assert "STANAG 4569" in c.source
    assert c.margin == pytest.approx((17.7 - r.value) / 17.7, rel=1e-12)
    assert c.passed == (r.value <= 17.7)
    m = r.criterion(DRI_LIMIT_MIL_S_9479)
    assert m.limit == 18.0 and "MIL-S-9479" in m.source
    assert set(c.to_dict()) == {"value", "limit", "unit", "source", "passed", "margin"}
    # This shock (10 m/s in 20 ms, ~51 g) is well above the limit.
    assert not dri(3 * _shock(t), t).criterion().passed


@pytest.mark.parametrize(
    "a, t, match",
    [
        ([], [], "at least 2 samples"),
        ([1.0], [0.0], "at least 2 samples"),
        ([1.0, math.nan], [0.0, 1.0], "finite"),
        ([1.0, 2.0], [0.0, math.nan], "finite"),
        ([1.0, 2.0, 3.0], [0.0, 1.0], "the time column has 2 values but the signal has 3"),
        ([1.0, 2.0, 3.0], [0.0, 2.0, 1.0], "strictly increasing"),
        ([1.0, 2.0, 3.0], [0.0, 1.0, 1.0], "strictly increasing"),
        (np.zeros((2, 2)), [0.0, 1.0], "one-dimensional"),
    ],
)
def test_bad_input_is_refused(a: object, t: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        dri(a, t)


def test_bad_options_are_refused() -> None:
    t = np.arange(10) * 1e-3
    with pytest.raises(InputError, match="initial must be 'rest' or '1g'"):
        dri(np.zeros(10), t, initial="2g")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="zeta"):
        dri(np.zeros(10), t, zeta=1.0)
    with pytest.raises(InputError, match="omega"):
        dri(np.zeros(10), t, omega=-1.0)
    with pytest.raises(InputError, match="omega"):
        dri(np.zeros(10), t, omega="fast")  # type: ignore[arg-type]
