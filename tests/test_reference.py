"""The compiled Euler kernel against the plain-Python reference loop.

Both integrate the same equations in the same order with the same laws (the kernel's
compiled copies against the plain-Python ``Element.force`` methods), so their peaks agree
to rounding. The only differences are the order of floating-point additions in the
accelerations and sections, ~1e-16 relative per step; over 10 000 damped steps this stays
far below the 1e-9 relative asked here (measured ~1e-13), while any change of a law, of a
sign, of the step order or of the peak bookkeeping shows up at 1e-3 or worse. Short
windows (<= 10 000 steps) keep the pure-Python loop (~50 us/step) fast.
"""

from __future__ import annotations

import numpy as np
import pytest

import sbhm
from sbhm.excitation import Sine
from sbhm.solvers import kernel as K
from sbhm.solvers.packing import pack_excitation, pack_model
from sbhm.solvers.reference import PEAK_ROWS, run_euler_reference
from sbhm.solvers.static import static_equilibrium

DT = 1e-5  # [s], the paper's step
RTOL = 1e-9


def _initial_state(model: sbhm.Model, settle: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The initial state simulate() uses: static equilibrium, or unstressed at rest."""
    eq = static_equilibrium(model)
    if settle is None:
        return eq.u.copy(), np.zeros_like(eq.u), eq.pset.copy()
    return np.zeros_like(eq.u), np.zeros_like(eq.u), np.zeros(len(model.elements))


def _reference(model: sbhm.Model, exc, duration: float, settle: float | None) -> dict:  # type: ignore[no-untyped-def]
    u0, v0, p0 = _initial_state(model, settle)
    return run_euler_reference(
        model, exc, dt=DT, n_settle=0 if settle is None else int(round(settle / DT)),
        n_window=int(round(duration / DT)), u_init=u0, v_init=v0, p_init=p0,
    )


def _kernel_final_state(model: sbhm.Model, exc, duration: float, settle: float | None):  # type: ignore[no-untyped-def]
    """Final (u, v, pset) straight from the compiled kernel (simulate() keeps only peaks)."""
    pm, pe = pack_model(model), pack_excitation(exc)
    u0, v0, p0 = _initial_state(model, settle)
    out = K.run_euler(
        DT, 0 if settle is None else int(round(settle / DT)), int(round(duration / DT)), 1, 0,
        pm.minv, pm.ei, pm.ep, pm.tx, pm.ty, pm.S, pe.code, pe.params, pe.t, pe.a, pe.s, pe.v, pe.u, u0, v0, p0,
    )
    assert out[0] == K.STATUS_OK
    return out[6], out[7], out[8]


def _assert_peaks_agree(res: sbhm.Result, ref: dict) -> None:
    kernel, python = res.peak_array, ref["peaks"]
    assert kernel.shape == python.shape
    # forces: relative to each channel's own size (a channel never in tension is 0 in both)
    for row in (0, 1, 3):
        scale = np.maximum(np.abs(kernel[row]), 1e-6 * np.max(np.abs(kernel[[0, 1, 3]])))
        np.testing.assert_array_less(np.abs(kernel[row] - python[row]), RTOL * scale + 1e-300, err_msg=PEAK_ROWS[row])
    # times: the same step (a peak time is a multiple of dt)
    for row in (2, 4):
        np.testing.assert_allclose(kernel[row], python[row], rtol=0, atol=1e-3 * DT, err_msg=PEAK_ROWS[row])
    # and the named tables line up with Result.peaks()
    for kind in ("sections", "elements"):
        named = res.peaks(kind)  # type: ignore[arg-type]
        assert list(named) == list(ref[kind])
        for name, peak in named.items():
            assert peak.max_compression_N == pytest.approx(ref[kind][name]["max_compression_N"], rel=RTOL, abs=1e-9)
            assert peak.t_max_compression_s == pytest.approx(ref[kind][name]["t_max_compression_s"], abs=1e-3 * DT)


def _run_both(model: sbhm.Model, exc, duration: float, settle: float | None):  # type: ignore[no-untyped-def]
    res = sbhm.simulate(
        model, exc, duration=duration, solver="euler", dt=DT,
        settle="static" if settle is None else settle, output_dt=None,
    )
    ref = _reference(model, exc, duration, settle)
    _assert_peaks_agree(res, ref)
    return res, ref


def test_sbhm_nonlinear_upthrow_matches_reference() -> None:
    # SBHM: stiffness tables beyond their linear range and the unilateral buttock contact
    model = sbhm.load_model("sbhm")
    res, ref = _run_both(model, sbhm.upthrow(peak_velocity=10.0), 0.1, None)
    peaks = res.peaks()
    # the case does exercise the nonlinearity: the lumbar compression goes past the
    # tables' linear range (3 static loads) and the buttock contact never pulls
    weight_above_lumbar = sum(n.mass for n in model.nodes[2:]) * sbhm.GRAVITY
    assert peaks["lumbar"].max_compression_N > 3 * weight_above_lumbar
    assert peaks["buttock"].max_tension_N == 0.0
    u, v, _ = _kernel_final_state(model, sbhm.upthrow(peak_velocity=10.0), 0.1, None)
    np.testing.assert_allclose(ref["u"], u, rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(ref["v"], v, rtol=RTOL, atol=1e-10)


def test_sbhm_contact_opens_in_the_window() -> None:
    # the operator lifts off the cushion during the upthrow: the buttock force is 0 there
    series = sbhm.simulate(sbhm.load_model("sbhm"), sbhm.upthrow(peak_velocity=10.0), duration=0.1, output_dt=1e-4)
    assert series.element("buttock").min() == 0.0


def test_br_on_seat_with_roof_and_belt_matches_reference() -> None:
    # head-to-roof contact (5 mm headroom) and lap belt, both attached after settling
    model = sbhm.load_model("boileau-rakheja-1998", seat=True, headroom=0.005, belt=True)
    res, _ = _run_both(model, sbhm.upthrow(peak_velocity=10.0), 0.1, None)
    elements = res.peaks("elements")
    assert elements["head_roof"].max_compression_N > 0.0  # the roof contact closed
    assert elements["lap_belt"].max_tension_N > 0.0  # the belt pulled


CRUSH_FORCE = 10_000.0  # [N]


def _absorber_model() -> sbhm.Model:
    """A 2-mass toy: base -> crush absorber -> seat -> spring-damper -> body."""
    return sbhm.Model(
        name="absorber-toy",
        nodes=(sbhm.Node("seat", 10.0), sbhm.Node("body", 60.0)),
        elements=(
            sbhm.Element("absorber", sbhm.BASE, "seat", sbhm.CrushAbsorber(2.0e6, CRUSH_FORCE, 0.05, 5.0e7)),
            sbhm.Element("body", "seat", "body", sbhm.SpringDamper(sbhm.LinearSpring(1.0e5), 2000.0)),
        ),
        sections=(sbhm.Section("stroke", ("absorber",)), sbhm.Section("spine", ("body",))),
    )


def test_crush_absorber_crushes_and_matches_reference() -> None:
    model = _absorber_model()
    exc = sbhm.upthrow(peak_velocity=5.0)
    eq = static_equilibrium(model)
    assert eq.pset[0] == 0.0  # the weight (686 N) stays below the crush force (10 kN)
    res, ref = _run_both(model, exc, 0.1, None)
    _, _, pset = _kernel_final_state(model, exc, 0.1, None)
    # the set grew in both, by the same amount, without bottoming (stroke 50 mm), and the
    # undamped absorber's force never exceeded the crush force
    assert 5e-3 < ref["pset"][0] < 0.05
    assert pset[0] == pytest.approx(ref["pset"][0], rel=RTOL)
    assert res.peaks("elements")["absorber"].max_compression_N == pytest.approx(CRUSH_FORCE, rel=1e-9)


def test_settling_steps_match_reference() -> None:
    # settle = 0.01 s (1000 steps of gravity alone from the unstressed state) before a
    # 0.05 s window; the roof contact attached after settling must stay off for t < 0
    model = sbhm.load_model("sbhm", headroom=0.005)
    res, ref = _run_both(model, sbhm.upthrow(peak_velocity=5.0), 0.05, 0.01)
    assert ref["steps"] == 1000 + 5000
    assert ref["t"] == pytest.approx(0.05)
    # the initial row is the force at t = 0 after settling, not the static one
    assert res.peaks()["lumbar"].initial_N != pytest.approx(
        sbhm.simulate(model, None, duration=1e-4, output_dt=None).peaks()["lumbar"].initial_N, rel=1e-3
    )


@pytest.mark.parametrize("settle", [None, 0.05])  # in the window; while settling
def test_divergence_is_reported_at_the_same_step_and_element_as_the_reference(settle: float | None) -> None:
    # A softening table (negative stiffness) makes the state grow until it is non-finite.
    # The compiled loop tests the state where it advances it (not in a separate pass);
    # it must still name the first non-finite step and element exactly as the plain loop.
    unstable = sbhm.TabulatedForce((-1.0, 1.0), (1e9, -1e9))
    model = sbhm.Model(
        "unstable",
        (sbhm.Node("mass", 1.0),),
        (sbhm.Element("softening", sbhm.BASE, "mass", sbhm.SpringDamper(unstable, 0.0)),),
    )
    exc = sbhm.upthrow(peak_velocity=5.0)
    with pytest.raises(sbhm.DivergenceError) as python:
        _reference(model, exc, 0.5, settle)
    with pytest.raises(sbhm.DivergenceError) as compiled:
        sbhm.simulate(
            model, exc, duration=0.5, solver="euler", dt=DT, settle="static" if settle is None else settle, output_dt=None
        )
    assert compiled.value.time == pytest.approx(python.value.time, abs=1e-3 * DT)
    assert compiled.value.where == f"element {python.value.where!r}"
    assert -0.05 < python.value.time < 0.5


def test_summed_and_single_element_sections_match_reference() -> None:
    # Wan-Schimmels sums two elements in its lumbar and thoracic sections; its other
    # sections are single elements, which the compiled loops track through their element
    model = sbhm.load_model("wan-schimmels-1995", seat=True)
    assert any(len(s.elements) > 1 for s in model.sections)
    _run_both(model, sbhm.upthrow(peak_velocity=10.0), 0.05, None)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_section_series_and_peaks_are_the_sums_of_element_forces(solver: str) -> None:
    # Every stored section sample is S @ F of the same step, bit for bit, and every
    # section peak is the extreme of its own series (sampled at every step), with its time
    model = sbhm.load_model("wan-schimmels-1995", seat=True)
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.05, solver=solver, dt=DT, output_dt=DT)
    S = pack_model(model).S
    expected = np.zeros_like(res.section_force)
    for s in range(S.shape[0]):
        for e in range(S.shape[1]):
            expected[:, s] += S[s, e] * res.element_force[:, e]
    np.testing.assert_array_equal(res.section_force, expected)
    for name, peak in res.peaks().items():
        series = res.section(name)
        assert peak.initial_N == series[0]
        assert peak.max_compression_N == max(series.max(), 0.0)
        assert peak.max_tension_N == max(-series.min(), 0.0)
        if peak.max_compression_N > 0.0:
            assert peak.t_max_compression_s == res.time[np.argmax(series)]
        if peak.max_tension_N > 0.0:
            assert peak.t_max_tension_s == res.time[np.argmin(series)]


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_a_non_finite_base_motion_is_reported_at_the_base(solver: str) -> None:
    # sbhm.sine() refuses this; built directly, the sine's displacement A / w^2 overflows
    # (NaN at t = 0). The mass sits on a contact, whose NaN deflection gives no force, so
    # only the base itself is non-finite: both loops must still stop at the first step.
    model = sbhm.Model(
        "on a contact",
        (sbhm.Node("mass", 1.0),),
        (sbhm.Element("support", sbhm.BASE, "mass", sbhm.Contact(sbhm.LinearSpring(1e4), 10.0)),),
    )
    with pytest.raises(sbhm.DivergenceError) as info:
        sbhm.simulate(model, Sine(1.0, 1e-160), duration=0.001, solver=solver, dt=DT, settle=0.0)
    assert info.value.time == 0.0
    assert info.value.where == "node 'base'"
