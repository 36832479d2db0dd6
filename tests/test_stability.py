"""No silent wrong answers from the solvers: the default solver, the stability guard over
the whole run, and the warnings a run carries (docs/physics.md §5–6)."""

from __future__ import annotations

import inspect
import math
import warnings

import numpy as np
import pytest

import sbhm
from sbhm.calibration import compare, fit
from sbhm.elements import Contact, CrushAbsorber, LinearSpring, SpringDamper, TabulatedForce
from sbhm.ride import ride
from sbhm.simulate import EULER_NOTE, Method
from sbhm.solvers.stability import GROWTH, run_bound, run_bounds

LOG_GROWTH = math.log1p(GROWTH)


def _euler_root(k: float, c: float, m: float, run_time: float) -> float:
    """Largest Euler step [s] of one mass ``m`` on a spring ``k`` and damper ``c`` over a
    run of ``run_time`` [s]: with lambda = -c/2m +- i w_d, |lambda|^2 = k/m, the growth
    (T/h + 1)/2 ln|1 + h lambda|^2 <= ln 1.01 with ln(1 + x) <= x is the quadratic
    (k/m) h^2 + (T k/m - c/m) h - (c T/m + 2 ln 1.01) <= 0: its positive root."""
    a, b, cc = k / m, run_time * k / m - c / m, -(c * run_time / m + 2 * LOG_GROWTH)
    return (-b + math.sqrt(b * b - 4 * a * cc)) / (2 * a)


def _one_mass(law: object, mass: float = 1.0) -> sbhm.Model:
    return sbhm.Model("one", (sbhm.Node("mass", mass),), (sbhm.Element("law", sbhm.BASE, "mass", law),))  # type: ignore[arg-type]


def _absorber_seat(damping: float) -> sbhm.Model:
    """The SBHM on a crushing seat absorber instead of its mount (project's own example:
    1.0e6 N/m elastic, 15 kN crush force, 0.1 m stroke, 1.0e7 N/m bottoming)."""
    law = CrushAbsorber(1.0e6, 15_000.0, 0.1, 1.0e7, damping)
    return sbhm.load_model("sbhm").with_element(sbhm.Element("seat_base", sbhm.BASE, "seat", law))


# --------------------------------------------------------------------------- defaults


def test_the_default_solver_is_adaptive_everywhere() -> None:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True)
    exc = sbhm.upthrow(5.0)
    res = sbhm.simulate(model, exc, duration=0.05, output_dt=None)
    assert res.solver.method == "adaptive" and res.solver.dt is None
    table = sbhm.simulate_batch(model, exc, duration=0.05)
    assert table.loc[0, "lumbar.max_compression_N"] == res.peaks()["lumbar"].max_compression_N
    t = np.linspace(0.0, 1.5, 1501)  # ISO 2631-1 needs at least 1 s for the running r.m.s.
    record = sbhm.acceleration_record(t, np.sin(2 * np.pi * 4.0 * t))
    assert ride(model, record).solver.method == "adaptive"
    for function in (fit, compare):
        assert inspect.signature(function).parameters["solver"].default == "adaptive"


def test_a_step_given_to_the_adaptive_solver_is_refused_not_dropped() -> None:
    # since adaptive is the default, simulate(model, exc, dt=1e-5) would silently ignore dt
    model = sbhm.load_model("boileau-rakheja-1998")
    with pytest.raises(sbhm.InputError, match=r"dt \[s\] applies to the fixed-step solvers"):
        sbhm.simulate(model, sbhm.upthrow(), dt=1e-5)
    with pytest.raises(sbhm.InputError, match=r"dt \[s\] applies to the fixed-step solvers"):
        sbhm.simulate_batch(model, sbhm.upthrow(), dt=1e-5)


def test_an_euler_result_names_the_method() -> None:
    model = sbhm.load_model("boileau-rakheja-1998")
    euler = sbhm.simulate(model, sbhm.upthrow(5.0), duration=0.05, solver="euler", output_dt=None)
    assert euler.warnings == (EULER_NOTE,) and EULER_NOTE == "euler, the paper's method; adaptive is more accurate"
    assert euler.peaks_dict()["warnings"] == [EULER_NOTE]
    for solver in ("adaptive", "rk4"):
        assert sbhm.simulate(model, sbhm.upthrow(5.0), duration=0.05, solver=solver, output_dt=None).warnings == ()


def test_default_solver_is_within_0p1_percent_of_converged_on_the_roof_impact() -> None:
    # The issue's acceptance run: the SBHM under a roof 50 mm above the head, 10 m/s.
    # Converged reference: RK4 at 1e-6 s (RK4 at 2e-6 s agrees with it within 5.4e-5 on
    # every peak, measured). The paper's Euler at 1e-5 s is 2.4 % off the cervical
    # compression here (measured; README "Solvers"), the default must be within 0.1 %.
    model = sbhm.load_model("sbhm", headroom=0.05)
    exc = sbhm.upthrow(10.0)
    ref = sbhm.simulate(model, exc, solver="rk4", dt=1e-6, output_dt=None).peaks()
    got = sbhm.simulate(model, exc, output_dt=None).peaks()
    for name, peak in ref.items():
        assert got[name].max_compression_N == pytest.approx(peak.max_compression_N, rel=1e-3, abs=1e-6), name
        assert got[name].max_tension_N == pytest.approx(peak.max_tension_N, rel=1e-3, abs=1e-6), name
    euler = sbhm.simulate(model, exc, solver="euler", output_dt=None).peaks()["cervical"].max_compression_N
    assert euler / ref["cervical"].max_compression_N - 1 > 0.02


# --------------------------------------------------------------------------- the guard


@pytest.mark.parametrize("dt", [5e-4, 3e-4])
def test_the_issue_steps_on_the_sbhm_are_refused_with_a_safe_step(dt: float) -> None:
    # Before: accepted; 5e-4 s diverged at 0.136 s and 3e-4 s was 72 % off the cervical
    # peak. The stiffest slopes of the SBHM tables (26 k_lin at the last knot) bound the
    # step near 6.6e-5 s; at the step named, the run goes through and warns of nothing.
    model = sbhm.load_model("sbhm")
    with pytest.raises(sbhm.InputError, match="largest stable step is") as info:
        sbhm.simulate(model, sbhm.upthrow(10.0), solver="euler", dt=dt)
    message = str(info.value)
    assert message.startswith(f"dt = {dt:g} s is above the stability bound of euler for model 'sbhm'")
    safe = float(message.split("largest stable step is ")[1].split(" s")[0])
    assert 3e-5 < safe < 1e-4
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = sbhm.simulate(model, sbhm.upthrow(10.0), solver="euler", dt=safe, output_dt=None)
    assert res.warnings == (EULER_NOTE,)


@pytest.mark.parametrize("dt", [1e-4, 1e-5])
def test_euler_on_an_undamped_absorber_seat_is_refused(dt: float) -> None:
    # Before: Euler at 1e-4 s gave 25 MN and at 1e-5 s 186 kN on the seat base, against
    # 113 kN converged (adaptive at rtol 1e-9; measured): after the body lifts off, the
    # seat rings on an absorber without damping, a mode that explicit Euler amplifies at
    # every step. RK4 damps it and is accepted at its default step.
    model = _absorber_seat(damping=0.0)
    with pytest.raises(sbhm.InputError, match="largest stable step is"):
        sbhm.simulate(model, sbhm.upthrow(10.0), solver="euler", dt=dt)
    eq = sbhm.static_equilibrium(model)
    w_seat = math.sqrt(1.0e7 / 12.0)  # the seat alone on the bottomed absorber
    assert run_bound(model, eq.u, "euler", 0.5) == pytest.approx(2 * LOG_GROWTH / (0.5 * w_seat**2), rel=1e-3)
    sbhm.simulate(model, sbhm.upthrow(10.0), duration=0.05, solver="rk4", output_dt=None)


def test_a_damped_absorber_seat_runs_with_euler_at_the_paper_step() -> None:
    # with damping (2 000 N s/m, the project's seat-mount default) the seat mode decays
    model = _absorber_seat(damping=2000.0)
    eq = sbhm.static_equilibrium(model)
    assert run_bound(model, eq.u, "euler", 0.5) > 1e-5
    sbhm.simulate(model, sbhm.upthrow(10.0), duration=0.05, solver="euler", output_dt=None)


def test_the_bound_takes_the_stiffest_segment_of_a_table() -> None:
    # One mass at rest in the soft segment (1e5 N/m) of a force table whose next segment
    # is 1e7 N/m: the static linearisation alone allows a 100x larger step.
    m, c = 1.0, 100.0
    table = TabulatedForce((0.0, 0.01, 0.02), (0.0, 1000.0, 101_000.0))
    model = _one_mass(SpringDamper(table, c), m)
    eq = sbhm.static_equilibrium(model)
    assert eq.u[1] > -0.01  # in the soft segment
    assert run_bound(model, eq.u, "euler", 0.5) == pytest.approx(_euler_root(1e7, c, m, 0.5), rel=1e-9)
    with pytest.raises(sbhm.InputError, match="largest stable step is"):
        sbhm.simulate(model, None, solver="euler", dt=2e-5, duration=0.5)


def test_the_bound_takes_the_bottoming_stiffness_of_an_absorber() -> None:
    m, c = 2.0, 300.0
    model = _one_mass(CrushAbsorber(1.0e5, 1.0e3, 0.05, 4.0e7, c), m)
    eq = sbhm.static_equilibrium(model)
    assert run_bound(model, eq.u, "euler", 0.2) == pytest.approx(_euler_root(4.0e7, c, m, 0.2), rel=1e-9)


def test_the_bound_covers_a_seat_ringing_after_lift_off() -> None:
    # A seat on an undamped mount, a body on a damped contact: at rest the contact damps
    # the seat mode, but once the body lifts off the seat rings undamped and Euler grows
    # it by (1 + h^2 w^2)^(n/2): the bound is that of the seat alone, h = 2 ln(1.01) /
    # (T w^2) to first order (the quadratic above with c = 0).
    k_mount, m_seat = 1.0e6, 12.0
    model = sbhm.Model(
        "seat and body",
        (sbhm.Node("seat", m_seat), sbhm.Node("body", 60.0)),
        (
            sbhm.Element("mount", sbhm.BASE, "seat", SpringDamper(LinearSpring(k_mount), 0.0)),
            sbhm.Element("cushion", "seat", "body", Contact(LinearSpring(5.0e4), 2000.0)),
        ),
    )
    eq = sbhm.static_equilibrium(model)
    bound = run_bound(model, eq.u, "euler", 0.5)
    assert bound == pytest.approx(_euler_root(k_mount, 0.0, m_seat, 0.5), rel=1e-6)
    from sbhm.solvers.stability import stable_step

    assert stable_step(model, eq.u, "euler", run_time=0.5) > 100 * bound  # the static point alone


def test_a_run_past_its_tables_knots_warns_when_the_step_is_too_large_there() -> None:
    # Under a roof 50 mm above the head the cervical element is compressed 2.7x past its
    # last knot, where its stiffness table keeps stiffening: the a-priori bound (6.6e-5 s)
    # accepts 5e-5 s, the deflections reached bound it near 2e-5 s, and that run is 24 %
    # off the converged cervical peak (measured): it must say so.
    model = sbhm.load_model("sbhm", headroom=0.05)
    with pytest.warns(UserWarning, match="above the stability bound of euler at the deflections this run reached"):
        res = sbhm.simulate(model, sbhm.upthrow(10.0), solver="euler", dt=5e-5, output_dt=None)
    assert len(res.warnings) == 2 and res.warnings[1] == EULER_NOTE
    assert "largest stable step there is" in res.warnings[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sbhm.simulate(model, sbhm.upthrow(10.0), solver="euler", dt=1e-5, output_dt=None)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_batch_uses_the_same_bound_as_single_runs(solver: Method) -> None:
    model = sbhm.load_model("sbhm", headroom=0.05)
    variants = sbhm.model_variants(model, {"seat_base.damping": [1000.0, 4000.0], "cervical.table_scale": [1.0, 3.0]})
    u_eq = np.stack([sbhm.static_equilibrium(variants.model_at(i)).u for i in range(2)])
    batch = run_bounds(variants.minv, variants.packed.ei, variants.ep, variants.packed.tx, variants.ty, u_eq, solver, 0.5)
    single = [run_bound(variants.model_at(i), u_eq[i], solver, 0.5) for i in range(2)]
    np.testing.assert_allclose(batch, single, rtol=1e-12)
    assert batch[1] < batch[0]  # a stiffer neck table: a smaller step
    dt = float(np.mean(batch))  # between the two bounds: run 1 is refused
    with pytest.raises(sbhm.InputError, match="for run 1 of the variants"):
        sbhm.simulate_batch(variants, sbhm.upthrow(10.0), solver=solver, dt=dt)
    with pytest.raises(sbhm.InputError, match=f"for model {model.name!r}"):
        sbhm.simulate_batch([variants.model_at(1)], sbhm.upthrow(10.0), solver=solver, dt=dt)
    with pytest.raises(sbhm.InputError, match=f"for model {model.name!r}"):
        sbhm.simulate(variants.model_at(1), sbhm.upthrow(10.0), solver=solver, dt=dt)


# --------------------------------------------------------------------------- excitations


def _quiet_run(exc: sbhm.Excitation, duration: float = 0.5) -> sbhm.Result:
    return sbhm.simulate(sbhm.load_model("boileau-rakheja-1998"), exc, duration=duration, output_dt=None)


@pytest.mark.parametrize(
    "exc,match",
    [
        (sbhm.upthrow(10.0, start=1.0), r"first moves the base at t = 1 s, not before the end of the 0.5 s window"),
        (sbhm.half_sine(100.0, 0.01, start=0.5), r"first moves the base at t = 0.5 s"),
        (sbhm.acceleration_record([0.0, 0.05, 0.1], [0.0, 5.0, 0.0]),
         r"ends at t = 0.1 s, before the end of the 0.5 s window.*last velocity, 0.25 m/s"),
        (sbhm.velocity_table([0.0, 0.1, 0.2], [0.0, 1.0, 1.0]), r"velocity table ends at t = 0.2 s.*last velocity, 1 m/s"),
        (sbhm.displacement_record([0.0, 0.1, 0.2], [0.0, 0.01, 0.0]), r"ends at t = 0.2 s.*stays at rest at its last position"),
    ],
)
def test_an_excitation_that_misses_the_window_warns(exc: sbhm.Excitation, match: str) -> None:
    with pytest.warns(UserWarning, match=match):
        res = _quiet_run(exc)
    assert len(res.warnings) == 1 and res.peaks_dict()["warnings"] == list(res.warnings)


@pytest.mark.parametrize(
    "exc",
    [sbhm.upthrow(10.0), sbhm.upthrow(10.0, start=0.2), sbhm.half_sine(100.0, 0.01, start=0.2), sbhm.sine(1.0, 5.0),
     sbhm.no_motion(), sbhm.acceleration_record([0.0, 0.25, 0.5], [0.0, 1.0, 0.0])],
)
def test_an_excitation_that_fits_the_window_is_silent(exc: sbhm.Excitation) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _quiet_run(exc).warnings == ()


def test_the_absorber_documents_its_zero_default_damping() -> None:
    assert CrushAbsorber(1e6, 1e3, 0.1, 1e7).damping == 0.0
    doc = " ".join((CrushAbsorber.__doc__ or "").split())
    assert "defaults to 0" in doc and "rings undamped" in doc
