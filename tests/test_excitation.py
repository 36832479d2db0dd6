"""Base-motion excitations (docs/physics.md §5): analytic values, consistency of u0, v0, a0,
validation, CSV records, and the compiled kernel's ``base_motion`` against ``evaluate``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

import sbhm
from sbhm import GRAVITY, InputError
from sbhm.excitation import PiecewiseAcceleration
from sbhm.solvers import kernel
from sbhm.solvers.packing import pack_excitation

G = 9.80665  # standard gravity [m/s^2], written out so a wrong GRAVITY would show


def _ev(exc, t):
    u, v, a = exc.evaluate(np.atleast_1d(np.asarray(t, dtype=float)))
    return u, v, a


def _check_integrals(exc, t_end, t_begin=-0.01, h=2e-6, knots=()):
    """u0 is the integral of v0 from rest (trapezoid on a fine grid that contains the knots)."""
    grid = np.unique(np.concatenate([np.arange(t_begin, t_end, h), np.asarray(knots, dtype=float), [0.0]]))
    u, v, _ = exc.evaluate(grid)
    integral = cumulative_trapezoid(v, grid, initial=0.0)
    scale = max(1.0, float(np.max(np.abs(u))))
    np.testing.assert_allclose(u, integral, rtol=0, atol=1e-8 * scale)
    return grid


def _check_accel_by_fd(exc, times, knots, h=1e-7):
    """a0 equals the central difference of v0 at points away from the knots."""
    times = np.asarray([t for t in times if np.min(np.abs(np.asarray(knots) - t)) > 1e-4])
    assert times.size > 10
    _, vp, _ = exc.evaluate(times + h)
    _, vm, _ = exc.evaluate(times - h)
    _, _, a = exc.evaluate(times)
    scale = max(1.0, float(np.max(np.abs(a))))
    np.testing.assert_allclose((vp - vm) / (2 * h), a, rtol=0, atol=1e-6 * scale)


# --------------------------------------------------------------------------- upthrow

V, RISE, FLIGHT, STOP, E, START = 10.0, 0.020, 0.050, 0.005, 0.3, 0.01
V_F = V - G * FLIGHT  # velocity when the roof is met: 10 - 9.80665 * 0.05 = 9.5096675 m/s
T1, T2, T3 = START + RISE, START + RISE + FLIGHT, START + RISE + FLIGHT + STOP  # 0.03, 0.08, 0.085 s


@pytest.fixture(scope="module")
def throw():
    return sbhm.upthrow(peak_velocity=V, rise_time=RISE, flight_time=FLIGHT, stop_time=STOP, restitution=E, start=START)


def test_gravity_constant():
    assert GRAVITY == G


def test_upthrow_velocity_at_phase_ends(throw):
    _, v, _ = _ev(throw, [0.0, START, START + RISE / 2, T1, T2, T3, T3 + 0.1])
    assert v[0] == 0.0 and v[1] == 0.0  # at rest until start
    assert v[2] == pytest.approx(V / 2, rel=1e-12)  # ramp halfway: 5 m/s
    assert v[3] == pytest.approx(V, rel=1e-12)  # end of throw: V
    assert v[4] == pytest.approx(V_F, rel=1e-12)  # end of flight: V - g T_f
    assert v[5] == pytest.approx(-E * V_F, rel=1e-12)  # after the roof stop: -e v_f = -2.8529 m/s
    assert v[6] == pytest.approx(-E * V_F - G * 0.1, rel=1e-12)  # free fall for 0.1 s


def test_upthrow_acceleration_by_phase(throw):
    _, _, a = _ev(throw, [-0.001, START / 2, START + 0.01, T1 + 0.02, T2 + 0.002, T3 + 0.3])
    assert a[0] == 0.0 and a[1] == 0.0
    assert a[2] == pytest.approx(V / RISE, rel=1e-12)  # 500 m/s^2
    assert a[3] == pytest.approx(-G, rel=1e-12)
    # roof stop: (-(e v_f) - v_f) / stop = -1.3 * 9.5096675 / 0.005 = -2472.51355 m/s^2
    assert a[4] == pytest.approx(-2472.51355, rel=1e-9)
    assert a[5] == pytest.approx(-G, rel=1e-12)


def test_upthrow_displacement_is_exact_integral(throw):
    u, _, _ = _ev(throw, [T1])
    assert u[0] == pytest.approx(V * RISE / 2, rel=1e-12)  # 0.1 m over the ramp
    grid = _check_integrals(throw, 0.4, knots=(START, T1, T2, T3))
    _check_accel_by_fd(throw, grid[::997], (0.0, START, T1, T2, T3))


def test_upthrow_defaults_and_no_flight():
    exc = sbhm.upthrow()
    # defaults V = 10 m/s, rise 20 ms, flight 50 ms, stop 5 ms, e = 0.3, start 0
    _, v, _ = _ev(exc, [0.02, 0.07, 0.075])
    assert v.tolist() == pytest.approx([10.0, V_F, -0.3 * V_F], rel=1e-12)
    assert exc.breakpoints == pytest.approx((0.0, 0.02, 0.07, 0.075))
    # no flight phase: the stop follows the throw, reversing V to -e V
    exc0 = sbhm.upthrow(peak_velocity=5.0, flight_time=0.0, restitution=0.5)
    _, v, _ = _ev(exc0, [0.02, 0.025, 0.035])
    assert v.tolist() == pytest.approx([5.0, -2.5, -2.5 - G * 0.01], rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"peak_velocity": -5.0}, "peak_velocity"),
        ({"peak_velocity": 0.0}, "peak_velocity"),
        ({"peak_velocity": math.nan}, "peak_velocity"),
        ({"restitution": 1.2}, "restitution"),
        ({"restitution": -0.1}, "restitution"),
        ({"restitution": math.nan}, "restitution"),
        ({"flight_time": 1.1}, "flight_time"),  # 10 / g = 1.0197 s: v_f < 0
        ({"peak_velocity": 5.0, "flight_time": 5.0 / G}, "flight_time"),  # v_f = 0 exactly
        ({"rise_time": 0.0}, "rise_time"),
        ({"stop_time": math.inf}, "stop_time"),
        ({"start": -0.1}, "start"),
        ({"flight_time": "long"}, "flight_time"),
    ],
)
def test_upthrow_validation(kwargs, field):
    with pytest.raises(InputError, match=field):
        sbhm.upthrow(**kwargs)


# --------------------------------------------------------------------------- tables and records


def test_velocity_table():
    exc = sbhm.velocity_table([0.0, 0.01, 0.03, 0.05], [0.0, 2.0, 2.0, -1.0])
    u, v, a = _ev(exc, [0.005, 0.02, 0.04, 0.1, 0.01, 0.03, 0.05])
    assert v[:4].tolist() == pytest.approx([1.0, 2.0, 0.5, -1.0], rel=1e-12)  # constant after the end
    assert a[:4].tolist() == pytest.approx([200.0, 0.0, -150.0, 0.0], abs=1e-9)
    # u(0.01) = 0.01, u(0.03) = 0.01 + 2 * 0.02 = 0.05, u(0.05) = 0.05 + 0.5 * 0.02 = 0.06,
    # u(0.1) = 0.06 - 1 * 0.05 = 0.01
    assert u[[4, 5, 6, 3]].tolist() == pytest.approx([0.01, 0.05, 0.06, 0.01], rel=1e-12)
    _check_integrals(exc, 0.1, knots=(0.01, 0.03, 0.05))
    with pytest.raises(InputError, match="rest"):
        sbhm.velocity_table([0.0, 1.0], [1.0, 1.0])
    with pytest.raises(InputError, match=">= 0"):
        sbhm.velocity_table([-1.0, 1.0], [0.0, 1.0])
    with pytest.raises(InputError, match="increasing"):
        sbhm.velocity_table([0.0, 0.2, 0.1], [0.0, 1.0, 1.0])
    with pytest.raises(InputError, match="2 samples"):
        sbhm.velocity_table([0.0], [0.0])
    with pytest.raises(InputError, match="finite"):
        sbhm.velocity_table([0.0, math.nan], [0.0, 1.0])
    with pytest.raises(InputError, match="values"):
        sbhm.velocity_table([0.0, 0.1, 0.2], [0.0, 1.0])


def test_acceleration_record_triangle():
    # triangle pulse 0 -> 100 -> 0 m/s^2 over 20 ms: delta-V = 0.5 * 0.02 * 100 = 1 m/s
    exc = sbhm.acceleration_record([0.0, 0.01, 0.02], [0.0, 100.0, 0.0])
    u, v, a = _ev(exc, [0.005, 0.01, 0.02, 0.03])
    assert a.tolist() == pytest.approx([50.0, 100.0, 0.0, 0.0], abs=1e-9)
    # on the rise a = 1e4 t: v = 5e3 t^2 (0.5 at 10 ms), u = 5e3 t^3 / 3 (1/600 m at 10 ms)
    assert v.tolist() == pytest.approx([0.125, 0.5, 1.0, 1.0], rel=1e-12)
    # by symmetry u(20 ms) = 1/600 + 0.5 * 0.01 + (0.005 - 1/600) = 0.01 m; then + 1 m/s * 10 ms
    assert u.tolist() == pytest.approx([5e3 * 0.005**3 / 3, 1 / 600, 0.01, 0.02], rel=1e-12)
    grid = _check_integrals(exc, 0.05, knots=(0.01, 0.02))
    _check_accel_by_fd(exc, grid[::331], (0.0, 0.01, 0.02))


def test_displacement_record_spline():
    t = np.linspace(0.0, 0.2, 21)
    d = 0.003 + 0.02 * np.sin(2 * np.pi * 5 * t) * np.exp(-10 * t)  # offset 3 mm is the reference
    exc = sbhm.displacement_record(t, d)
    u, v, a = exc.evaluate(t)
    # reproduces the samples at the knots, relative to the first one
    np.testing.assert_allclose(u, d - d[0], rtol=0, atol=1e-13)
    # starts and ends at rest (clamped spline), and stays at the last position
    assert v[0] == pytest.approx(0.0, abs=1e-13) and v[-1] == pytest.approx(0.0, abs=1e-12)
    u_after, v_after, a_after = _ev(exc, [0.25, 1.0])
    assert u_after == pytest.approx(np.full(2, d[-1] - d[0]), abs=1e-13)
    assert np.all(a_after == 0.0) and v_after == pytest.approx([0.0, 0.0], abs=1e-12)
    # between knots it is the C2 cubic spline itself (piecewise-linear acceleration)
    spline = CubicSpline(t, d - d[0], bc_type="clamped")
    tm = np.linspace(0.0, 0.2, 1001)[:-1]
    um, vm, am = exc.evaluate(tm)
    np.testing.assert_allclose(um, spline(tm), rtol=0, atol=1e-13)
    np.testing.assert_allclose(vm, spline(tm, 1), rtol=0, atol=1e-11)
    np.testing.assert_allclose(am, spline(tm, 2), rtol=0, atol=1e-8)
    # acceleration is linear in each segment: the midpoint value is the mean of the ends
    mid = 0.5 * (t[:-1] + t[1:])
    _, _, a_mid = exc.evaluate(mid)
    left = a[:-1]
    right = spline(t[1:], 2)
    np.testing.assert_allclose(a_mid, 0.5 * (left + right), rtol=0, atol=1e-8)


def test_half_sine():
    peak, dur, start = 100.0, 0.01, 0.005
    exc = sbhm.half_sine(peak, dur, start=start)
    u, v, a = _ev(exc, [0.0, start + dur / 2, start + dur, start + dur + 0.1])
    assert a[1] == pytest.approx(peak, rel=1e-12)
    # (start + dur rounds just below the end, where a = A sin(pi - eps) ~ 1e-13)
    assert a[0] == 0.0 and a[2] == pytest.approx(0.0, abs=1e-9) and a[3] == 0.0
    dv = 2 * peak * dur / math.pi  # 0.63662 m/s
    assert v[2] == pytest.approx(dv, rel=1e-12) and v[3] == pytest.approx(dv, rel=1e-12)
    assert v[1] == pytest.approx(dv / 2, rel=1e-12)  # symmetric pulse: half delta-V at mid
    # u at the end = A T^2 / pi = 3.1831e-3 m, then uniform motion at dv
    assert u[2] == pytest.approx(peak * dur**2 / math.pi, rel=1e-12)
    assert u[3] == pytest.approx(peak * dur**2 / math.pi + dv * 0.1, rel=1e-12)
    grid = _check_integrals(exc, 0.05, knots=(start, start + dur))
    _check_accel_by_fd(exc, grid[::97], (0.0, start, start + dur))
    with pytest.raises(InputError, match="duration"):
        sbhm.half_sine(10.0, 0.0)
    with pytest.raises(InputError, match="peak"):
        sbhm.half_sine(math.nan, 0.01)


def test_sine():
    amp, f = 2.0, 5.0
    w = 2 * math.pi * f  # 10 pi rad/s
    exc = sbhm.sine(amp, f)
    u, v, a = _ev(exc, [-0.1, 0.0, 0.05, 0.1, 1.0])
    assert (u[0], v[0], a[0]) == (0.0, 0.0, 0.0)  # at rest before t = 0
    assert u[1] == 0.0 and v[1] == 0.0 and a[1] == pytest.approx(amp)  # starts at rest
    assert v[2] == pytest.approx(amp / w, rel=1e-12)  # quarter period: A / w = 0.063662 m/s
    assert u[3] == pytest.approx(2 * amp / w**2, rel=1e-12)  # half period: 2 A / w^2 = 4.053 mm
    assert u[4] == pytest.approx(0.0, abs=1e-15)  # five whole periods: no drift
    grid = _check_integrals(exc, 0.5, knots=())
    _check_accel_by_fd(exc, grid[::1013], (0.0,))
    with pytest.raises(InputError, match="frequency"):
        sbhm.sine(1.0, 0.0)
    with pytest.raises(InputError, match="amplitude"):
        sbhm.sine(-1.0, 1.0)
    for tiny in (1e-160, 1e-170):  # A / w^2 overflows (1e-170: w^2 itself underflows to 0)
        with pytest.raises(InputError, match="too low"):
            sbhm.sine(1.0, tiny)
    assert sbhm.sine(0.0, 1e-170).amplitude == 0.0


def test_no_motion():
    u, v, a = _ev(sbhm.no_motion(), [-1.0, 0.0, 3.0])
    assert np.all(u == 0) and np.all(v == 0) and np.all(a == 0)


def test_piecewise_evaluate_accepts_scalar_time():
    u, v, a = sbhm.upthrow().evaluate(0.01)
    assert float(v) == pytest.approx(5.0, rel=1e-12)  # halfway up the 20 ms ramp to 10 m/s


# --------------------------------------------------------------------------- CSV records

ACC_T = [0.0, 0.01, 0.02]
ACC_A = [0.0, 100.0, 0.0]


def _same(exc_a: PiecewiseAcceleration, exc_b: PiecewiseAcceleration) -> None:
    for name in ("t", "a", "s", "v", "u"):
        np.testing.assert_array_equal(getattr(exc_a, name), getattr(exc_b, name))


@pytest.mark.parametrize("header", [True, False])
def test_from_csv_acceleration(tmp_path, header):
    p = tmp_path / "acc.csv"
    rows = "".join(f"{t!r},{a!r}\n" for t, a in zip(ACC_T, ACC_A))
    p.write_text(("time_s, accel_m_s2\n" if header else "") + rows)
    exc = sbhm.from_csv(p)
    _same(exc, sbhm.acceleration_record(ACC_T, ACC_A))
    assert _ev(exc, [0.03])[1][0] == pytest.approx(1.0, rel=1e-12)  # delta-V of the triangle


@pytest.mark.parametrize("header", [True, False])
def test_from_csv_velocity_and_displacement(tmp_path, header):
    t = [0.0, 0.01, 0.03, 0.05]
    y = [0.0, 2.0, 2.0, -1.0]
    p = tmp_path / "sig.csv"
    p.write_text(("t,signal\n" if header else "") + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, y)))
    _same(sbhm.from_csv(p, "velocity"), sbhm.velocity_table(t, y))
    d = [0.001, 0.004, 0.002, 0.0]
    p.write_text(("t,signal\n" if header else "") + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, d)))
    exc = sbhm.from_csv(p, "displacement")
    _same(exc, sbhm.displacement_record(t, d))
    np.testing.assert_allclose(exc.evaluate(np.array(t))[0], np.array(d) - 0.001, atol=1e-15)
    with pytest.raises(InputError, match="quantity"):
        sbhm.from_csv(p, "jerk")


def test_from_csv_column_choice(tmp_path):
    p = tmp_path / "multi.csv"
    p.write_text("time, ax, az\n0.0, 5.0, 0.0\n0.01, 6.0, 100.0\n0.02, 7.0, 0.0\n")
    _same(sbhm.from_csv(p, column="az"), sbhm.acceleration_record(ACC_T, ACC_A))
    _same(sbhm.from_csv(p, column="ax"), sbhm.acceleration_record(ACC_T, [5.0, 6.0, 7.0]))
    with pytest.raises(InputError, match="several"):
        sbhm.from_csv(p)
    with pytest.raises(InputError, match="ay"):
        sbhm.from_csv(p, column="ay")
    with pytest.raises(InputError, match="time"):
        sbhm.from_csv(p, column="time")  # the time column is not a signal
    q = tmp_path / "noheader.csv"
    q.write_text("0.0,1.0\n0.01,2.0\n")
    with pytest.raises(InputError, match="column"):
        sbhm.from_csv(q, column="az")


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,a\n0,0\n0.01,abc\n0.02,0\n", "numbers"),  # non-numeric cell
        ("0,0\n0.01,1\n0.02,2\n0.03,2,5\n", "columns"),  # ragged row
        ("0,0\n0.01\n0.02,0\n", "columns"),  # short row
        ("0\n0.01\n0.02\n", "time column and a signal"),  # single column
        ("time\n0\n0.01\n", "time column and a signal"),  # single column with header
        ("0,0\n0.02,1\n0.01,2\n", "increasing"),  # non-monotonic time
        ("0,0\n0.01,0\n0.01,1\n", "increasing"),  # repeated time
        ("0,0\n0.01,nan\n0.02,0\n", "finite"),  # NaN
        ("", "empty"),
        ("# only a comment\n\n", "empty"),
        ("t,a\n", "2 samples"),  # a header and no data
    ],
)
def test_from_csv_malformed(tmp_path, text, message):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=message):
        sbhm.from_csv(p)


def test_from_csv_reads_units_from_the_header(tmp_path):
    # issue 11: `simulate --excitation csv` read `time [ms]` as seconds and `a [g]` as m/s^2
    p = tmp_path / "g.csv"
    p.write_text("time [ms],a [g]\n0,0\n10,10.19716213\n20,0\n")
    exc = sbhm.from_csv(p)
    np.testing.assert_allclose(exc.t, ACC_T, rtol=1e-15)
    np.testing.assert_allclose(exc.a[:2], [0.0, 100.0], rtol=1e-9)
    v = tmp_path / "v.csv"
    v.write_text("t_ms,v (mm/s)\n0,0\n10,2000\n30,2000\n")
    _same(sbhm.from_csv(v, "velocity"), sbhm.velocity_table([0.0, 0.01, 0.03], [0.0, 2.0, 2.0]))
    # a unit for a column without one; one that contradicts the header is refused
    q = tmp_path / "plain.csv"
    q.write_text("t,a\n0,0\n0.01,1\n0.02,0\n")
    np.testing.assert_allclose(sbhm.from_csv(q, unit="g").a[1], GRAVITY, rtol=1e-15)
    with pytest.raises(InputError, match="header says 'g' but units= says 'm/s2'"):
        sbhm.from_csv(p, unit="m/s2")
    with pytest.raises(InputError, match="holds acceleration values but its unit is 'kN'"):
        sbhm.from_csv(q, unit="kN")
    w = tmp_path / "w.csv"
    w.write_text("t,a [furlong]\n0,0\n0.01,1\n")
    with pytest.raises(InputError, match="unknown unit 'furlong'"):
        sbhm.from_csv(w)


def test_from_csv_missing_file(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        sbhm.from_csv(tmp_path / "nope.csv")


# --------------------------------------------------------------------------- kernel == Python


def _kernel_eval(exc, times):
    pe = pack_excitation(exc)
    out = np.zeros(3)
    res = np.zeros((len(times), 3))
    for i, t in enumerate(times):
        if pe.code == kernel.EXC_PIECEWISE:
            seg = int(np.searchsorted(pe.t, t, side="right")) - 1
        else:
            seg = 0 if t >= 0.0 else -1
        kernel.base_motion(float(t), seg, pe.code, pe.params, pe.t, pe.a, pe.s, pe.v, pe.u, out)
        res[i] = out
    return res


@pytest.mark.parametrize(
    "exc",
    [
        sbhm.upthrow(start=0.01),
        sbhm.upthrow(peak_velocity=5.0),
        sbhm.velocity_table([0.0, 0.01, 0.03, 0.05], [0.0, 2.0, 2.0, -1.0]),
        sbhm.acceleration_record([0.005, 0.01, 0.02, 0.04], [0.0, 100.0, -30.0, 10.0]),
        sbhm.displacement_record(np.linspace(0.0, 0.1, 11), np.sin(np.linspace(0.0, 3.0, 11)) * 0.01),
        sbhm.no_motion(),
        sbhm.half_sine(150.0, 0.008, start=0.003),
        sbhm.sine(3.0, 7.5),
    ],
    ids=["upthrow-start", "upthrow", "velocity", "acceleration", "displacement", "none", "half-sine", "sine"],
)
def test_kernel_base_motion_matches_evaluate(exc):
    rng = np.random.default_rng(7)
    times = np.concatenate([[-0.02, 0.0], rng.uniform(-0.01, 0.3, 300), np.asarray(exc.breakpoints)])
    got = _kernel_eval(exc, times)
    u, v, a = exc.evaluate(times)
    want = np.column_stack([u, v, a])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    if not isinstance(exc, PiecewiseAcceleration) or exc.t.size > 1:
        assert np.max(np.abs(want[:, 1])) > 0.01  # the comparison saw real motion


def test_csv_with_byte_order_mark_keeps_its_first_sample(tmp_path):
    # Spreadsheet programs write a UTF-8 BOM; it must not turn the first row into a header.
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeff0,0\n0.01,100\n0.02,0\n".encode("utf-8"))
    t, a = sbhm.excitation.read_signal_csv(path)
    np.testing.assert_array_equal(t, [0.0, 0.01, 0.02])
    np.testing.assert_array_equal(a, [0.0, 100.0, 0.0])


def test_overflowing_excitation_is_refused():
    with pytest.raises(sbhm.InputError, match="not finite"):
        sbhm.upthrow(peak_velocity=1e308)
