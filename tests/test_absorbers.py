"""Energy absorbers (docs/physics.md §2): the fixed-load crush absorber and the tabulated
load-stroke absorber — validation, the return map, the compiled kernel against the
plain-Python law, the energy absorbed against its closed form (quasi-static and in a
dynamic run), model files and the reference solver."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import brentq

import sbhm
from sbhm import CrushAbsorber, Element, InputError, Model, Node, Section, TabulatedAbsorber
from sbhm.model import GRAVITY
from sbhm.solvers import kernel
from sbhm.solvers.packing import pack_model
from sbhm.solvers.reference import run_euler_reference
from sbhm.solvers.static import static_equilibrium

#: two-stage profile: 2 kN for the first 50 mm, a 10 mm ramp to 4 kN, 4 kN to 100 mm
TWO_STAGE = TabulatedAbsorber(1.0e5, (0.0, 0.05, 0.06, 0.1), (2000.0, 2000.0, 4000.0, 4000.0), 1.0e7, damping=25.0)
#: a progressive (variable-load) profile: 1.5 kN rising to 3 kN over 80 mm in two slopes
PROGRESSIVE = TabulatedAbsorber(2.0e5, (0.0, 0.03, 0.08), (1500.0, 2000.0, 3000.0), 5.0e6)
FIXED = CrushAbsorber(1.0e5, 2000.0, 0.1, 1.0e7, damping=25.0)


# --------------------------------------------------------------------------- the law


@pytest.mark.parametrize(
    "stroke, force, message",
    [
        ((0.01, 0.05), (1000.0, 1000.0), "stroke[0] must be 0 m"),
        ((0.0, 0.05, 0.05), (1000.0, 1000.0, 1000.0), "stroke[2] must be above stroke[1]"),
        ((0.0, 0.05), (1000.0, 900.0), "crush_force[1] must not fall below crush_force[0]"),
        ((0.0, 0.05), (0.0, 900.0), "crush_force[0] must be > 0 N"),
        ((0.0,), (1000.0,), "at least 2 points"),
        ((0.0, 0.05), (1000.0,), "stroke has 2 points but crush_force has 1"),
        ((0.0, float("nan")), (1000.0, 1000.0), "stroke[1] must be finite"),
    ],
)
def test_tabulated_absorber_refuses_bad_tables(stroke, force, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        TabulatedAbsorber(1.0e5, stroke, force, 1.0e7)


def test_tabulated_absorber_refuses_bad_scalars():
    with pytest.raises(InputError, match="stiffness"):
        TabulatedAbsorber(0.0, (0.0, 0.1), (1000.0, 1000.0), 1.0e7)
    with pytest.raises(InputError, match="bottoming_stiffness"):
        TabulatedAbsorber(1.0e5, (0.0, 0.1), (1000.0, 1000.0), -1.0)
    with pytest.raises(InputError, match="damping"):
        TabulatedAbsorber(1.0e5, (0.0, 0.1), (1000.0, 1000.0), 1.0e7, damping=-1.0)


def test_two_stage_return_map_by_hand():
    law = TWO_STAGE
    # elastic below the first stage: 1e5 * 0.015 = 1 500 N < 2 000 N
    assert law.force(0.015, 0.0) == pytest.approx(1500.0, rel=1e-14)
    # first stage: crushing at 2 000 N, set 0.03 - 0.02 = 0.01 m
    assert law.trial_set(0.03, 0.0) == pytest.approx(0.01, rel=1e-12)
    assert law.force(0.03, 0.0) == pytest.approx(2000.0, rel=1e-12)
    # on the ramp (slope 2e5 N/m from 0.05 m): k (d - p) = 2000 + 2e5 (p - 0.05) at d = 0.08
    # gives p = (8000 - 2000 + 10000) / 3e5 = 0.053333 m and F = 2 666.7 N
    assert law.trial_set(0.08, 0.0) == pytest.approx(16000.0 / 3.0e5, rel=1e-12)
    assert law.force(0.08, 0.0) == pytest.approx(2000.0 + 2.0e5 * (16000.0 / 3.0e5 - 0.05), rel=1e-12)
    # second stage: 4 000 N, set d - 0.04
    assert law.force(0.12, 0.0) == pytest.approx(4000.0, rel=1e-12)
    assert law.update_state(0.12, 0.0) == pytest.approx(0.08, rel=1e-12)
    # unloading from set 0.08 m is elastic along k, and it pulls in tension
    assert law.force(0.09, 0.0, 0.08) == pytest.approx(1000.0, rel=1e-9)
    assert law.force(0.07, 0.0, 0.08) == pytest.approx(-1000.0, rel=1e-9)
    # bottoming past 0.1 + 4000 / 1e5 = 0.14 m: 4000 + 1e7 (d - 0.14), reversible
    assert law.force(0.15, 0.0) == pytest.approx(4000.0 + 1.0e7 * 0.01, rel=1e-9)
    assert law.update_state(0.15, 0.0) == 0.1
    assert law.force(0.15, 0.0, 0.1) == pytest.approx(4000.0 + 1.0e7 * 0.01, rel=1e-9)
    # damping in parallel
    assert law.force(0.03, 2.0) == pytest.approx(2000.0 + 25.0 * 2.0, rel=1e-12)


def test_two_point_table_is_the_fixed_load_absorber():
    table = TabulatedAbsorber(FIXED.stiffness, (0.0, FIXED.stroke), (FIXED.crush_force,) * 2, FIXED.bottoming_stiffness,
                              FIXED.damping)
    rng = np.random.default_rng(3)
    for d, r, p in zip(rng.uniform(-0.05, 0.3, 300), rng.uniform(-3, 3, 300), rng.uniform(0, 0.1, 300)):
        assert table.force(d, r, p) == pytest.approx(FIXED.force(d, r, p), rel=1e-12, abs=1e-9)
        assert table.update_state(d, p) == pytest.approx(FIXED.update_state(d, p), rel=1e-12, abs=1e-15)
    assert table.energy(0.07) == pytest.approx(FIXED.energy(0.07), rel=1e-14)


# --------------------------------------------------------------------------- compiled == Python


def _chain(*laws) -> Model:
    nodes = tuple(Node(f"m{i}", 2.0 + i) for i in range(len(laws)))
    names = ("base",) + tuple(n.name for n in nodes)
    elements = tuple(Element(f"e{i}", names[i], names[i + 1], law) for i, law in enumerate(laws))
    return Model("absorbers", nodes, elements)


def test_kernel_force_and_set_match_python():
    model = _chain(FIXED, TWO_STAGE, PROGRESSIVE)
    packed = pack_model(model)
    rng = np.random.default_rng(20250101)
    deltas = np.concatenate([rng.uniform(-0.05, 0.2, 500), [0.0, 0.02, 0.05, 0.06, 0.07, 0.1, 0.14, 0.16]])
    rates = np.concatenate([rng.uniform(-4.0, 4.0, 500), np.zeros(8)])
    branches = set()
    for e, el in enumerate(model.elements):
        law = el.law
        for d, r in zip(deltas, rates):
            p = float(rng.choice([0.0, 0.05, law.max_stroke, rng.uniform(0.0, law.max_stroke)]))
            want = law.force(float(d), float(r), p)
            got = kernel.element_force(float(d), float(r), p, 0.1, packed.ei[e], packed.ep[e], packed.tx, packed.ty)
            assert got == pytest.approx(want, rel=1e-12, abs=1e-9), (el.name, d, r, p)
            trial = law.trial_set(float(d), p)
            branches.add((el.name, "elastic" if trial == p else "bottom" if trial > law.max_stroke else "crush"))
            # the stored set after a step, kernel against Python
            u = np.zeros(len(model.node_names))
            u[packed.ei[e, 0]] = d
            u[packed.ei[e, 1]] = 0.0
            pset = np.zeros(len(model.elements))
            pset[e] = p
            kernel.update_sets(0.0, u, packed.ei, packed.ep, pset, packed.tx, packed.ty)
            assert pset[e] == pytest.approx(law.update_state(float(d), p), rel=1e-12, abs=1e-15)
    # every law went through every branch
    assert branches == {(f"e{i}", b) for i in range(3) for b in ("elastic", "crush", "bottom")}


# --------------------------------------------------------------------------- energy


def _quasi_static_work(force, update, history):
    """Trapezoidal integral of F d(delta) along ``history``, updating the set each step."""
    state = 0.0
    f_prev = force(history[0], state)
    work = 0.0
    for a, b in zip(history[:-1], history[1:]):
        f = force(b, state)
        state = update(b, state)
        work += 0.5 * (f_prev + f) * (b - a)
        f_prev = f
    return work, state


def _compiled(law):
    model = _chain(law)
    packed = pack_model(model)

    def force(d, p):
        return kernel.element_force(float(d), 0.0, p, 0.1, packed.ei[0], packed.ep[0], packed.tx, packed.ty)

    def update(d, p):
        u = np.array([d, 0.0])
        pset = np.array([p])
        kernel.update_sets(0.0, u, packed.ei, packed.ep, pset, packed.tx, packed.ty)
        return float(pset[0])

    return force, update


@pytest.mark.parametrize(
    "law, p_final, closed_form",
    [
        # fixed load: E = F_c p = 2000 N x 0.07 m
        (CrushAbsorber(1.0e5, 2000.0, 0.1, 1.0e7), 0.07, 2000.0 * 0.07),
        # two-stage: 2000 x 0.05 + (2000 + 4000)/2 x 0.01 + 4000 x 0.01 = 100 + 30 + 40 J
        (TabulatedAbsorber(1.0e5, (0.0, 0.05, 0.06, 0.1), (2000.0, 2000.0, 4000.0, 4000.0), 1.0e7), 0.07, 170.0),
        # progressive: (1500 + 2000)/2 x 0.03 + (2000 + 2500)/2 x 0.025 = 52.5 + 56.25 J
        (TabulatedAbsorber(2.0e5, (0.0, 0.03, 0.08), (1500.0, 2000.0, 3000.0), 5.0e6), 0.055, 108.75),
    ],
    ids=["fixed", "two-stage", "progressive"],
)
def test_energy_absorbed_is_the_integral_of_the_crush_force(law, p_final, closed_form):
    # load until the set is p_final, unload to zero force, reload and unload again: all
    # elastic energy comes back, so the net work is integral_0^p F_c(s) ds
    d_top = p_final + law.crush_force_at(p_final) / law.stiffness
    n = 20_000
    history = np.concatenate([
        np.linspace(0.0, 0.6 * d_top, n), np.linspace(0.6 * d_top, 0.0, n)[1:],
        np.linspace(0.0, d_top, n)[1:], np.linspace(d_top, p_final, n)[1:],
    ])
    assert law.energy(p_final) == pytest.approx(closed_form, rel=1e-12)
    for force, update in ((lambda d, p: law.force(d, 0.0, p), law.update_state), _compiled(law)):
        work, p = _quasi_static_work(force, update, history)
        assert p == pytest.approx(p_final, rel=1e-9)
        assert force(p_final, p) == pytest.approx(0.0, abs=1e-6)
        # trapezoids are exact on the linear pieces; the kinks cost O(step^2)
        assert work == pytest.approx(closed_form, rel=1e-6)


@pytest.mark.parametrize("law", [FIXED, TWO_STAGE, PROGRESSIVE], ids=["fixed", "two-stage", "progressive"])
def test_dynamic_energy_balance_at_the_largest_compression(law):
    # a mass m at rest on the absorber (set 0, elastic deflection m g / k); the base steps
    # to V upward in 1 us and keeps V (an inertial frame after the step). At the largest
    # compression the relative motion stops, so
    #   m V^2 / 2 + m g (d_max - d_0) = E(p) + (F_c(p)^2 - (m g)^2) / (2 k),
    #   d_max = p + F_c(p) / k,  d_0 = m g / k,
    # which gives p and d_max in closed form (brentq on the monotone balance)
    m, V = 40.0, 2.5
    law = type(law)(**{**law.__dict__, "damping": 0.0})
    model = Model("mass-on-absorber", (Node("mass", m),), (Element("absorber", "base", "mass", law),),
                  (Section("absorber", ("absorber",)),))
    w, k = m * GRAVITY, law.stiffness

    def balance(p):
        f = law.crush_force_at(p)
        return law.energy(p) + (f * f - w * w) / (2 * k) - 0.5 * m * V**2 - w * (p + f / k - w / k)

    p = brentq(balance, 0.0, law.max_stroke)
    d_max = p + law.crush_force_at(p) / k
    res = sbhm.simulate(model, sbhm.velocity_table([0.0, 1e-6, 1.0], [0.0, V, V]), duration=0.2, output_dt=None)
    got = res.deflection_ranges()["absorber"].max_compression_m
    # the 1 us rise leaves the mass (F_c - m g) 1e-6 / m ~ 1e-4 m/s behind: 1e-4 relative
    assert got == pytest.approx(d_max, rel=2e-4)
    assert res.peaks("elements")["absorber"].max_compression_N == pytest.approx(law.crush_force_at(p), rel=2e-4)


# --------------------------------------------------------------------------- files and the reference solver


def test_model_file_round_trip_and_errors(tmp_path):
    model = _chain(TWO_STAGE, FIXED)
    path = tmp_path / "m.json"
    model.save(path)
    data = json.loads(path.read_text())
    assert data["elements"][0]["type"] == "tabulated_absorber"
    assert data["elements"][0]["stroke"] == [0.0, 0.05, 0.06, 0.1]
    back = Model.load(path)
    assert back.elements[0].law == TWO_STAGE
    data["elements"][0]["crush_force"][2] = 1000.0
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"elements\[0\]\.law\.crush_force\[2\] must not fall below"):
        Model.load(path)
    del data["elements"][0]["stroke"]
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"elements\[0\]\.law\.stroke is missing"):
        Model.load(path)


def test_compiled_euler_matches_the_python_reference():
    # both integrate the same equations in the same order: peaks agree to rounding
    progressive = TabulatedAbsorber(2.0e5, (0.0, 0.03, 0.08), (150.0, 200.0, 300.0), 5.0e6, damping=40.0)
    model = _chain(TWO_STAGE, progressive).replace(sections=(Section("lower", ("e0",)), Section("upper", ("e1",))))
    exc = sbhm.upthrow(peak_velocity=4.0)
    eq = static_equilibrium(model)
    ref = run_euler_reference(model, exc, dt=4e-6, n_settle=0, n_window=10_000, u_init=eq.u, v_init=np.zeros_like(eq.u),
                              p_init=eq.pset)
    res = sbhm.simulate(model, exc, duration=0.04, solver="euler", dt=4e-6, output_dt=None)
    assert ref["pset"][1] > 0.03  # the upper absorber crushed into its second segment
    for name in ("lower", "upper"):
        got = res.peaks()[name]
        assert got.max_compression_N == pytest.approx(ref["sections"][name]["max_compression_N"], rel=1e-9)
        assert got.max_tension_N == pytest.approx(ref["sections"][name]["max_tension_N"], rel=1e-9, abs=1e-9)


def test_the_model_schema_takes_the_tabulated_absorber():
    from pathlib import Path

    from jsonschema import Draft202012Validator

    schema = json.loads((Path(__file__).resolve().parents[1] / "docs" / "model.schema.json").read_text())
    validator = Draft202012Validator(schema)
    data = _chain(TWO_STAGE, FIXED).to_dict()
    assert not list(validator.iter_errors(data))
    bad = json.loads(json.dumps(data))
    bad["elements"][0]["stroke"][0] = 0.01  # the table must start at the unused absorber
    assert list(validator.iter_errors(bad))
    bad = json.loads(json.dumps(data))
    bad["elements"][0]["crush_force"][0] = 0.0
    assert list(validator.iter_errors(bad))
    bad = json.loads(json.dumps(data))
    bad["elements"][0]["stroke_m"] = 0.1  # unknown key
    assert list(validator.iter_errors(bad))


@pytest.mark.parametrize("law", [FIXED, TWO_STAGE], ids=["fixed", "two-stage"])
def test_adaptive_steps_while_crushing_are_not_cut_by_round_off(law):
    # while an absorber crushes its set follows the deflection, so every step starts on the
    # crush switch; its round-off must not read as a crossing (it used to cut each step of
    # the crush to the event tolerance: 700 000 steps of 5e-8 s for this run)
    model = Model("mass-on-absorber", (Node("mass", 40.0),), (Element("absorber", "base", "mass", law),),
                  (Section("absorber", ("absorber",)),))
    res = sbhm.simulate(model, sbhm.velocity_table([0.0, 1e-3, 1.0], [0.0, 2.5, 2.5]), duration=0.2, output_dt=None)
    assert res.deflection_ranges()["absorber"].max_compression_m > law.crush_force_at(0.0) / law.stiffness + 0.02  # it crushed
    assert res.solver.steps < 2000
