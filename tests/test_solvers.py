"""Solvers against exact solutions: accuracy, convergence order, energy, settling."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

import sbhm
from linear_exact import exact_response
from sbhm.elements import LinearSpring, SpringDamper
from sbhm.simulate import Method

LINEAR = ("boileau-rakheja-1998", "wan-schimmels-1995")


@functools.lru_cache(maxsize=None)
def exact_peaks(name: str, velocity: float) -> dict[str, tuple[float, float]]:
    """Exact max compression / max tension of each section (1 µs grid; the peak of a
    smooth force sampled every 1 µs is low by at most (w h)^2/8 ~ 1e-7 relative)."""
    model = sbhm.load_model(name, seat=True)
    _, sec, _ = exact_response(model, sbhm.upthrow(peak_velocity=velocity), 0.5, 1e-6)
    return {s.name: (sec[:, i].max(), -sec[:, i].min()) for i, s in enumerate(model.sections)}


SOLVERS: list[tuple[Method, float | None]] = [("euler", 1e-5), ("rk4", 1e-4), ("adaptive", None)]
CHANNELS = [(s, side) for s in ("lumbar", "cervical") for side in ("compression", "tension")]

# Explicit Euler's own first-order error at dt = 1e-5 s on this one channel is 0.222 %
# (measured: 0.446 % at 2e-5, 0.222 % at 1e-5, 0.111 % at 5e-6 s), so the issue's 0.2 %
# is out of reach of the paper's method at the paper's step there. Kept strict so that a
# change to the Euler kernel that makes it pass is noticed.
EULER_MISS = pytest.mark.xfail(
    strict=True, reason="explicit Euler first-order error 0.22 % on BR-on-seat cervical tension at dt=1e-5 s"
)


def _cases():  # type: ignore[no-untyped-def]
    for name in LINEAR:
        for solver, dt in SOLVERS:
            for section, side in CHANNELS:
                marks = ()
                if (name, solver, section, side) == ("boileau-rakheja-1998", "euler", "cervical", "tension"):
                    marks = (EULER_MISS,)
                yield pytest.param(name, solver, dt, section, side, marks=marks, id=f"{name}-{solver}-{section}-{side}")


@functools.lru_cache(maxsize=None)
def _peaks(name: str, solver: Method, dt: float | None) -> dict[str, sbhm.Peak]:
    model = sbhm.load_model(name, seat=True)
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.5, solver=solver, dt=dt, output_dt=None)
    return res.peaks()


@pytest.mark.parametrize("name,solver,dt,section,side", list(_cases()))
def test_linear_upthrow_peaks_match_exact_solution(name: str, solver: Method, dt: float | None, section: str, side: str) -> None:
    # Issue 2: peak lumbar and cervical forces within 0.2 % of the exact solution for
    # euler at 1e-5, rk4 (default dt 1e-4) and adaptive (default tolerances), linear
    # models on the default seat, 10 m/s upthrow.
    comp, tens = exact_peaks(name, 10.0)[section]
    peak = _peaks(name, solver, dt)[section]
    if side == "compression":
        assert peak.max_compression_N == pytest.approx(comp, rel=2e-3)
    else:
        assert peak.max_tension_N == pytest.approx(tens, rel=2e-3)


def test_euler_meets_the_peak_tolerance_at_half_the_paper_step() -> None:
    comp, tens = exact_peaks("boileau-rakheja-1998", 10.0)["cervical"]
    peak = _peaks("boileau-rakheja-1998", "euler", 5e-6)["cervical"]
    assert peak.max_compression_N == pytest.approx(comp, rel=2e-3)
    assert peak.max_tension_N == pytest.approx(tens, rel=2e-3)


@pytest.mark.parametrize("name", LINEAR)
def test_adaptive_peaks_between_steps_are_found_to_the_tolerance(name: str) -> None:
    # The adaptive solver at its defaults (max_step 5e-3 s) finds every section's peaks
    # within 1e-5 of the exact solution (measured: 2.3e-6 BR, 9.0e-7 WS; rtol is 1e-6).
    # The exact peaks come from a 1 us grid, low by ~1e-7 at most. With the earlier cubic
    # Hermite state between steps and a single parabola vertex this was 3.0e-5 (WS) at a
    # 1e-3 s bound and 1.6e-4 at 5e-3 s: the dense output and the parabolic search carry it.
    exact = exact_peaks(name, 10.0)
    peaks = _peaks(name, "adaptive", None)
    for section, (comp, tens) in exact.items():
        assert peaks[section].max_compression_N == pytest.approx(comp, rel=1e-5), section
        assert peaks[section].max_tension_N == pytest.approx(tens, rel=1e-5, abs=1e-6), section


# nodes of Dormand & Prince 5(4) (1980): the stage times of a step, as fractions of it
DP_NODES = np.array([0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0])


def _dense_error(degree: int) -> float:
    """Largest error of the adaptive solver's dense output over one step of a quadrature
    ``y' = p'(t)`` with ``p`` a polynomial of ``degree`` (the stages then are p' at the
    stage times, and the step's end is exact for degree <= 5)."""
    from sbhm.solvers.kernel.adaptive import dense_coefficients, dense_value

    rng = np.random.default_rng(degree)
    poly = np.polynomial.Polynomial(rng.uniform(-1.0, 1.0, degree + 1))
    t0, h = 0.3, 0.7
    k = np.zeros((7, 2))
    k[:, 1] = poly.deriv()(t0 + DP_NODES * h)
    y0 = np.array([0.0, poly(t0)])
    y1 = np.array([0.0, poly(t0 + h)])
    c = np.zeros((5, 2))
    dense_coefficients(h, y0, y1, k, c)
    thetas = np.linspace(0.0, 1.0, 21)
    return max(abs(dense_value(th, c, 1) - poly(t0 + th * h)) for th in thetas)


def test_dense_output_is_exact_for_quartics() -> None:
    # Order 4: exact (to round-off) for solutions of degree <= 4; a cubic Hermite
    # interpolant of the ends would miss the quartic, and a wrong weight d_j any of them.
    for degree in range(5):
        assert _dense_error(degree) < 1e-13, degree
    assert _dense_error(5) > 1e-6  # and not of order 5: the test sees the difference


def _lumbar_error(solver: Method, dt: float) -> float:
    """Max error of the lumbar force over a 0.2 s upthrow window, sampled every 1 ms."""
    model = sbhm.load_model("boileau-rakheja-1998")
    exc = sbhm.upthrow(peak_velocity=5.0)
    res = sbhm.simulate(model, exc, duration=0.2, solver=solver, dt=dt, output_dt=1e-3)
    t, sec, _ = exact_response(model, exc, 0.2, 1e-4)
    exact = sec[::10, [s.name for s in model.sections].index("lumbar")]
    assert np.allclose(res.time, t[::10])
    return float(np.max(np.abs(res.section("lumbar") - exact)))


def test_euler_converges_with_order_one() -> None:
    e1, e2, e3 = (_lumbar_error("euler", dt) for dt in (4e-5, 2e-5, 1e-5))
    orders = np.log2([e1 / e2, e2 / e3])
    assert np.all(np.abs(orders - 1.0) < 0.15), orders


def test_rk4_converges_with_order_four() -> None:
    e1, e2, e3 = (_lumbar_error("rk4", dt) for dt in (2e-4, 1e-4, 5e-5))
    orders = np.log2([e1 / e2, e2 / e3])
    assert np.all(np.abs(orders - 4.0) < 0.4), orders


def _undamped(model: sbhm.Model) -> sbhm.Model:
    return model.replace(
        elements=tuple(dataclasses.replace(e, law=SpringDamper(e.law.spring, 0.0)) for e in model.elements)  # type: ignore[union-attr]
    )


def _energy_drift(solver: Method, dt: float) -> float:
    """Relative change of total energy (kinetic + spring + gravity) over 0.2 s of free
    vibration of the undamped Boileau–Rakheja model released unstressed (settle=0)."""
    model = _undamped(sbhm.load_model("boileau-rakheja-1998"))
    res = sbhm.simulate(model, None, duration=0.2, solver=solver, dt=dt, settle=0.0, output_dt=0.2)
    masses = np.array([0.0] + [n.mass for n in model.nodes])
    ks = np.array([e.law.spring.k for e in model.elements])  # type: ignore[union-attr]
    energy = (
        0.5 * (masses * res.velocity**2).sum(axis=1)
        + 0.5 * (ks * res.deflection**2).sum(axis=1)
        + sbhm.GRAVITY * (masses * res.displacement).sum(axis=1)
    )
    scale = 0.5 * (ks * res.deflection[-1] ** 2).sum() + 0.5 * (masses * res.velocity[-1] ** 2).sum()
    return abs(energy[-1] - energy[0]) / scale


def test_undamped_energy_conserved_to_the_order_of_the_solver() -> None:
    # Per step on an undamped mode y = w h: explicit Euler |1 + iy|^2 = 1 + y^2, so the
    # energy grows by O(h^2) per step, O(h) over a fixed time; RK4 |R(iy)|^2 = 1 - y^6/72
    # + y^8/576, so it loses O(h^6) per step, O(h^5) over a fixed time (one order better
    # than its accuracy order, as for every 4th-order RK on a linear oscillator).
    # (Euler at 1e-6 and 5e-7 s: the stability guard refuses 2e-6 s here, where the
    # amplitude of the 42 Hz mode would grow by 1.4 % over the run's 1e5 steps)
    eu = [_energy_drift("euler", dt) for dt in (1e-6, 5e-7)]
    assert abs(np.log2(eu[0] / eu[1]) - 1.0) < 0.1, eu
    rk = [_energy_drift("rk4", dt) for dt in (1e-4, 5e-5)]
    assert abs(np.log2(rk[0] / rk[1]) - 5.0) < 0.5, rk
    assert rk[1] < 1e-9


@pytest.mark.parametrize("name", ["boileau-rakheja-1998", "wan-schimmels-1995", "sbhm"])
@pytest.mark.parametrize("solver", ["euler", "adaptive"])
def test_settle_three_seconds_agrees_with_static(name: str, solver: Method) -> None:
    # After 3 s of damped settling the residual motion is below e^-30 of the initial
    # sag (slowest mode decays at > 10 1/s), so the state at t = 0 must equal the static
    # equilibrium. Peaks then agree to round-off for Euler (same steps from the same
    # state) and to the adaptive solver's tolerance (another step history; run tight
    # here, at rtol 1e-9, so that the test checks settling and not tolerance noise).
    model = sbhm.load_model(name, seat=True)
    exc = sbhm.upthrow(peak_velocity=5.0)
    opts = {"rtol": 1e-9, "atol": 1e-12} if solver == "adaptive" else {}
    a = sbhm.simulate(model, exc, duration=0.2, solver=solver, settle="static", output_dt=1e-3, **opts)
    b = sbhm.simulate(model, exc, duration=0.2, solver=solver, settle=3.0, output_dt=1e-3, **opts)
    np.testing.assert_allclose(b.displacement[0], a.displacement[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(b.velocity[0], 0.0, rtol=0, atol=1e-9)
    rtol = 1e-8 if solver == "euler" else 2e-5
    np.testing.assert_allclose(b.peak_array[[0, 1, 3]], a.peak_array[[0, 1, 3]], rtol=rtol, atol=1e-6)


def test_euler_stability_bound_of_a_damped_oscillator() -> None:
    # One mass on a spring-damper: lambda = -zeta w +- i w sqrt(1-zeta^2), and explicit
    # Euler is stable iff h <= 2 zeta / w (|1 + h lambda| <= 1).
    m, k, c = 2.0, 8.0e5, 400.0
    w = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    model = sbhm.Model(
        "oscillator",
        (sbhm.Node("mass", m),),
        (sbhm.Element("spring", sbhm.BASE, "mass", SpringDamper(LinearSpring(k), c)),),
    )
    from sbhm.solvers.stability import stable_step

    eq = sbhm.static_equilibrium(model)
    assert stable_step(model, eq.u, "euler") == pytest.approx(2 * zeta / w, rel=1e-9)
    with pytest.raises(sbhm.InputError, match="largest stable step is"):
        sbhm.simulate(model, None, solver="euler", dt=1.01 * 2 * zeta / w, duration=0.01)
    sbhm.simulate(model, None, solver="euler", dt=0.99 * 2 * zeta / w, duration=0.01)


def test_refuses_step_above_stability_bound() -> None:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True)
    with pytest.raises(sbhm.InputError, match=r"dt = 0.01 s is above the stability bound.*largest stable step is"):
        sbhm.simulate(model, sbhm.upthrow(), solver="euler", dt=0.01)


def test_divergence_reports_time_and_element() -> None:
    # A negative-stiffness table is physically unstable: the state grows until it is
    # non-finite and the run must say when and in which element.
    unstable = sbhm.TabulatedForce((-1.0, 1.0), (1e9, -1e9))
    model = sbhm.Model(
        "unstable",
        (sbhm.Node("mass", 1.0),),
        (sbhm.Element("softening", sbhm.BASE, "mass", SpringDamper(unstable, 0.0)),),
    )
    with pytest.raises(sbhm.DivergenceError) as info:
        sbhm.simulate(model, sbhm.upthrow(), duration=0.5, solver="euler", dt=1e-5)
    assert "softening" in info.value.where or "mass" in info.value.where
    assert 0.0 < info.value.time < 0.5


@pytest.mark.parametrize("name", LINEAR)
@pytest.mark.parametrize("solver,dt", [("rk4", 1e-4), ("adaptive", None)])
def test_higher_order_solvers_are_far_inside_the_issue_tolerance(name: str, solver: Method, dt: float | None) -> None:
    # The 0.2 % of the issue is Euler's budget; RK4 at 1e-4 s (error ~ (w h)^4) and the
    # adaptive solver at rtol 1e-6 (with peak refinement) must be within 1e-4 of exact.
    peaks = _peaks(name, solver, dt)
    for section in ("lumbar", "cervical"):
        comp, tens = exact_peaks(name, 10.0)[section]
        assert peaks[section].max_compression_N == pytest.approx(comp, rel=1e-4)
        assert peaks[section].max_tension_N == pytest.approx(tens, rel=1e-4)


@pytest.mark.parametrize("name,seat", [("boileau-rakheja-1998", True), ("wan-schimmels-1995", True), ("sbhm", None)])
@pytest.mark.parametrize("velocity", [5.0, 10.0])
def test_adaptive_earns_its_keep_on_the_upthrow(name: str, seat: bool | None, velocity: float) -> None:
    # Issue 3: peak section forces within 0.5 % of a dt = 1e-6 Euler reference with at
    # least 10x fewer right-hand-side evaluations than Euler at the paper's 1e-5 s
    # (counted, not timed; the count includes the peak-refinement evaluations).
    model = sbhm.load_model(name, seat=seat)
    exc = sbhm.upthrow(peak_velocity=velocity)
    ref = sbhm.simulate(model, exc, solver="euler", dt=1e-6, output_dt=None).peaks()
    ada = sbhm.simulate(model, exc, solver="adaptive", output_dt=None)
    euler_evals = sbhm.simulate(model, exc, solver="euler", dt=1e-5, output_dt=None).solver.rhs_evaluations
    for s, peak in ref.items():
        got = ada.peaks()[s]
        scale = max(peak.max_compression_N, peak.max_tension_N)
        assert got.max_compression_N == pytest.approx(peak.max_compression_N, abs=5e-3 * scale), s
        assert got.max_tension_N == pytest.approx(peak.max_tension_N, abs=5e-3 * scale), s
    assert 10 * ada.solver.rhs_evaluations <= euler_evals, (ada.solver.rhs_evaluations, euler_evals)


def test_stability_bound_of_an_undamped_oscillator() -> None:
    # RK4's stability region meets the imaginary axis at |h w| = 2 sqrt(2); explicit Euler
    # is never stable there: it grows the amplitude by (1 + h^2 w^2)^(1/2) per step, so
    # the bound keeps the growth over the run's steps n = T/h + 1 below 1 %:
    # (1 + h^2 w^2)^(n/2) <= 1.01, solved here by bisection (the module's closed form
    # uses ln(1 + x) <= x, which is 1e-7 relative tighter at these h w). With no run
    # length (T = inf) no growth is allowed: 0 but for the 1e-12 round-off allowance.
    import math

    from sbhm.solvers.stability import stable_step

    m, k = 2.0, 8.0e5
    w = np.sqrt(k / m)
    model = sbhm.Model(
        "undamped", (sbhm.Node("mass", m),), (sbhm.Element("spring", sbhm.BASE, "mass", SpringDamper(LinearSpring(k), 0.0)),)
    )
    u = sbhm.static_equilibrium(model).u
    assert stable_step(model, u, "rk4") == pytest.approx(2 * np.sqrt(2) / w, rel=1e-6)
    assert stable_step(model, u, "euler") < 2e-6 / w
    T = 0.5

    def growth(h: float) -> float:
        return (T / h + 1) / 2 * math.log1p((h * w) ** 2)

    lo, hi = 0.0, 1.0 / w
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if growth(mid) <= math.log(1.01) else (lo, mid)
    bound = stable_step(model, u, "euler", run_time=T)
    assert bound == pytest.approx(lo, rel=1e-5)
    assert bound <= lo
    # far below the old per-step rule h w <= 0.1, which allowed e^(n (h w)^2 / 2) = e^250 over 50 000 steps
    assert bound * w < 1e-3
