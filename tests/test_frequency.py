"""Linearisation, modes and frequency responses (sbhm.frequency, issue 5).

Tolerances are stated where they are used. The linear algebra is exact to rounding, so
identities are checked at 1e-9 or tighter; the comparison with time-domain runs is
limited by the RK4 step and by the transient left at the start of the fitting window,
both far below the asserted 1e-6 (the issue asks for 1 %).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sbhm
from linear_exact import full_matrices
from sbhm import frequency as fr
from sbhm.elements import Contact, Element, LinearSpring, SpringDamper, Strap, TabulatedForce, TabulatedStiffness
from sbhm.model import BASE, Model, Node

BR = "boileau-rakheja-1998"
WS = "wan-schimmels-1995"

#: (label, model factory, at) for the configurations the responses must cover
CONFIGS = [
    ("br", lambda: sbhm.load_model(BR), None),
    ("br-seat", lambda: sbhm.load_model(BR, seat=True), None),
    ("br-seat-at-seat", lambda: sbhm.load_model(BR, seat=True), "seat"),
    ("ws", lambda: sbhm.load_model(WS), None),
    ("ws-seat", lambda: sbhm.load_model(WS, seat=True), None),
    ("sbhm", lambda: sbhm.load_model("sbhm"), None),
    ("sbhm-at-seat", lambda: sbhm.load_model("sbhm"), "seat"),
]


def _supported_mass(model: Model, at: str | None) -> float:
    """Mass on the driven base, counted from the model's nodes (not from LinearModel)."""
    return sum(n.mass for n in model.nodes if not (at == "seat" and n.name == "seat"))


# --------------------------------------------------------------------------- limits


@pytest.mark.parametrize("label,factory,at", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_low_frequency_limits_and_dpmi(label, factory, at):
    model = factory()
    f = np.array([0.01, 0.5, 2.0, 5.0, 20.0])
    apms = fr.apparent_mass(model, f, at=at)
    stht = fr.transmissibility(model, f, at=at)
    dpmi = fr.impedance(model, f, at=at)
    # At 0.01 Hz the body moves rigidly with the base up to O((w c / k)) in phase and
    # O(w^2 m / k) in magnitude: ~1e-5 relative for these models (3.7 % at 1 Hz for BR
    # scales as f^2); 1e-4 leaves room yet a missing or extra mass (the 12 kg seat in a
    # 55-67 kg total) is off by > 15 %.
    total = _supported_mass(model, at)
    assert abs(apms.value[0] - total) <= 1e-4 * total
    assert abs(stht.value[0] - 1.0) <= 1e-4
    assert abs(apms.phase_deg[0]) < 0.1 and abs(stht.phase_deg[0]) < 0.1
    # DPMI = i w APMS exactly (both from the same base force; rounding only)
    w = 2 * math.pi * f
    np.testing.assert_allclose(dpmi.value, 1j * w * apms.value, rtol=1e-12)
    assert dpmi.unit == "N s/m" and apms.unit == "kg" and stht.unit == "-"
    assert apms.quantity == "apms" and dpmi.quantity == "dpmi" and stht.quantity == "stht" and stht.node == "head"


@pytest.mark.parametrize("label,factory,at", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_apms_equals_momentum_of_the_body(label, factory, at):
    """F_b (from the elements on the base) = sum_i m_i a_i (from the node motions)."""
    model = factory()
    lin = fr.linearise(model, at=at)
    f = np.linspace(0.5, 30.0, 60)
    X = lin.receptance(f)
    momentum = X @ lin.masses  # sum_i m_i A_i / A_b
    np.testing.assert_allclose(fr.apparent_mass(lin, f).value, momentum, rtol=1e-9)
    for node in lin.nodes:  # every node's transmissibility is a column of X
        np.testing.assert_allclose(fr.transmissibility(lin, f, node).value, X[:, lin.index(node)], rtol=1e-14)


def test_peak_and_phase_conventions():
    model = sbhm.load_model(BR)
    f = np.linspace(0.5, 20.0, 391)
    r = fr.transmissibility(model, f)
    k = int(np.argmax(r.magnitude))
    assert r.peak_frequency_hz == f[k] and r.peak_magnitude == r.magnitude[k]
    assert 3.0 < r.peak_frequency_hz < 6.0  # BR's STHT peaks near 4-5 Hz
    assert np.all(r.phase_deg > -180.0) and np.all(r.phase_deg <= 180.0)
    np.testing.assert_allclose(r.magnitude * np.exp(1j * np.radians(r.phase_deg)), r.value, rtol=1e-12)
    # the head lags the base (negative phase) throughout this range for BR
    assert np.all(r.phase_deg < 0)
    d = r.to_dict()
    json.dumps(d)
    assert d["peak"] == {"frequency_hz": r.peak_frequency_hz, "magnitude": r.peak_magnitude}
    with pytest.raises(ValueError):
        r.value[0] = 0.0  # read-only arrays


# --------------------------------------------------------------------------- at = seat / floor


def test_at_seat_is_the_body_on_a_rigid_driven_seat():
    f = np.linspace(0.5, 20.0, 40)
    seated = sbhm.load_model(BR, seat=True)
    published = sbhm.load_model(BR)
    # 1. the seat held to the base gives the published (seatless) model exactly
    for q in fr.QUANTITIES:
        np.testing.assert_allclose(
            fr.frequency_response(seated, f, q, at="seat").value, fr.frequency_response(published, f, q).value, rtol=1e-10
        )
    lin = fr.linearise(seated, at="seat")
    assert lin.driven == (BASE, "seat") and "seat" not in lin.nodes and lin.at == "seat"
    # 2. ... and the ratios measured on the seat of the floor-driven model (the body
    # is joined to the ground only through the seat, so its response to the seat's
    # motion does not depend on what drives the seat)
    floor = fr.linearise(seated, at="floor")
    X = floor.receptance(f)
    s, p = floor.index("seat"), floor.index("pelvis")
    w = 2 * math.pi * f
    buttock = seated.element("buttock").law
    f_buttock = (buttock.spring.k + 1j * w * buttock.damping) * (X[:, s] - X[:, p])  # per unit base motion
    np.testing.assert_allclose(fr.transmissibility(lin, f).value, X[:, floor.index("head")] / X[:, s], rtol=1e-9)
    np.testing.assert_allclose(fr.apparent_mass(lin, f).value, f_buttock / (-(w**2) * X[:, s]), rtol=1e-9)
    # 3. floor driving differs (seat mount and mass in the path)
    assert not np.allclose(fr.apparent_mass(seated, f).value, fr.apparent_mass(lin, f).value, rtol=1e-2)


def test_default_at_follows_the_model():
    assert fr.linearise(sbhm.load_model(BR)).at == "seat"
    assert fr.linearise(sbhm.load_model(BR, seat=True)).at == "floor"
    assert fr.linearise(sbhm.load_model("sbhm")).at == "floor"
    assert fr.linearise(sbhm.load_model(BR), at="seat").driven == (BASE,)


# --------------------------------------------------------------------------- time domain


def _fit(t: np.ndarray, y: np.ndarray, w: float) -> complex:
    """Complex amplitude ``Y`` of ``y = Re(Y e^{iwt}) + const`` by least squares."""
    X = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(X, y, rcond=None)
    return complex(a, -b)


TIME_CASES = [
    ("br", lambda: sbhm.load_model(BR), "buttock", 1.0),
    ("br-seat", lambda: sbhm.load_model(BR, seat=True), "seat_base", 1.0),
    # 0.5 m/s^2 keeps every SBHM deflection inside the linear range of its tables and
    # the buttock contact closed (dynamic buttock deflection < 0.1 mm against 6 mm static)
    ("sbhm-0.5", lambda: sbhm.load_model("sbhm"), "seat_base", 0.5),
]


@pytest.mark.parametrize("label,factory,base_element,amplitude", TIME_CASES, ids=[c[0] for c in TIME_CASES])
def test_frequency_response_matches_a_time_domain_sine_run(label, factory, base_element, amplitude):
    """Steady state of a simulated sine run against STHT and APMS.

    The slowest transient of these models decays as exp(-11.7 t) (modes(): smallest
    -Re(lambda) = 11.7 1/s), so after 2 s it is below 1e-10 of its start; the fit uses
    the last second. RK4 at 1e-4 s has a relative phase error ~ (w dt)^4 / 120 < 1e-9 at
    11 Hz. Observed differences are <= 2e-9; asserted 1e-6 on the complex ratio, which
    bounds the magnitude error by 1e-6 relative and the phase error by 6e-5 deg (the issue
    asks for 1 %): a wrong damping coupling, sign or phase convention is off by > 1e-2.
    """
    model = factory()
    slowest = min(-d.eigenvalue.real for d in fr.modes(model).damped)
    assert slowest > 5.0  # the duration below relies on it
    for f in (2.0, 4.5, 11.0):
        w = 2 * math.pi * f
        res = sbhm.simulate(
            model, sbhm.sine(amplitude, f), duration=3.0, solver="rk4", dt=1e-4, output_dt=5e-4, settle="static"
        )
        window = res.time >= 2.0
        t = res.time[window]
        base = _fit(t, res.node("base", "a")[window], w)
        assert abs(base - amplitude) < 1e-9  # the excitation is A cos(w t)
        head = _fit(t, res.node("head", "a")[window], w) / amplitude
        force = _fit(t, res.element(base_element)[window], w) / amplitude  # F_b / A_b
        for measured, predicted in (
            (head, fr.transmissibility(model, [f]).value[0]),
            (force, fr.apparent_mass(model, [f]).value[0]),
        ):
            assert abs(measured - predicted) <= 1e-6 * abs(predicted), (f, measured, predicted)


# --------------------------------------------------------------------------- modes


def _chain(m1: float, m2: float, k1: float, k2: float, c1: float = 0.0, c2: float = 0.0) -> Model:
    return Model(
        "chain",
        (Node("a", m1), Node("b", m2)),
        (
            Element("k1", BASE, "a", SpringDamper(LinearSpring(k1), c1)),
            Element("k2", "a", "b", SpringDamper(LinearSpring(k2), c2)),
        ),
    )


def test_two_dof_chain_natural_frequencies_closed_form():
    m1, m2, k1, k2 = 12.78, 8.62, 90_000.0, 162_800.0
    md = fr.modes(_chain(m1, m2, k1, k2))
    # det(K - w^2 M) = m1 m2 w^4 - ((k1 + k2) m2 + k2 m1) w^2 + k1 k2 = 0
    a, b, c = m1 * m2, -((k1 + k2) * m2 + k2 * m1), k1 * k2
    disc = math.sqrt(b * b - 4 * a * c)
    w2 = np.array([(-b - disc) / (2 * a), (-b + disc) / (2 * a)])
    np.testing.assert_allclose(md.natural_frequencies_hz, np.sqrt(w2) / (2 * math.pi), rtol=1e-12)
    # mode shapes: b/a = (k1 + k2 - m1 w^2) / k2, mass-normalised, largest component > 0
    phi = md.shapes
    np.testing.assert_allclose(phi[1] / phi[0], (k1 + k2 - m1 * w2) / k2, rtol=1e-10)
    np.testing.assert_allclose(phi.T @ np.diag([m1, m2]) @ phi, np.eye(2), atol=1e-12)
    assert all(phi[int(np.argmax(np.abs(phi[:, k]))), k] > 0 for k in range(2))
    assert set(md.mode_shapes) == {"a", "b"}
    # undamped: the damped eigenvalues are +- i w_n, damping ratio 0
    np.testing.assert_allclose([d.frequency_hz for d in md.damped], md.natural_frequencies_hz, rtol=1e-10)
    assert all(abs(d.damping_ratio) < 1e-12 for d in md.damped)


def test_damped_eigenvalues_of_one_dof_closed_form():
    m, k = 10.0, 40_000.0
    wn = math.sqrt(k / m)
    # under-damped: lambda = -zeta wn +- i wn sqrt(1 - zeta^2)
    c = 200.0
    zeta = c / (2 * math.sqrt(k * m))
    model = Model("sdof", (Node("a", m),), (Element("e", BASE, "a", SpringDamper(LinearSpring(k), c)),))
    (d,) = fr.modes(model).damped
    assert d.oscillatory
    assert d.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert d.natural_frequency_hz == pytest.approx(wn / (2 * math.pi), rel=1e-12)
    assert d.frequency_hz == pytest.approx(wn * math.sqrt(1 - zeta**2) / (2 * math.pi), rel=1e-12)
    assert d.eigenvalue.imag > 0
    # over-damped: two real eigenvalues (-c +- sqrt(c^2 - 4 k m)) / 2m, frequency 0
    c = 3 * 2 * math.sqrt(k * m)
    model = Model("sdof", (Node("a", m),), (Element("e", BASE, "a", SpringDamper(LinearSpring(k), c)),))
    damped = fr.modes(model).damped
    roots = sorted(abs((-c + s * math.sqrt(c * c - 4 * k * m)) / (2 * m)) for s in (1, -1))
    assert [d.frequency_hz for d in damped] == [0.0, 0.0]
    np.testing.assert_allclose([d.natural_frequency_hz * 2 * math.pi for d in damped], roots, rtol=1e-10)
    assert all(d.damping_ratio == pytest.approx(1.0) and not d.oscillatory for d in damped)


def test_modes_of_the_built_in_models():
    for model in (sbhm.load_model(BR), sbhm.load_model(WS, seat=True), sbhm.load_model("sbhm")):
        lin = fr.linearise(model)
        md = fr.modes(lin)
        w2 = (2 * math.pi * md.natural_frequencies_hz) ** 2
        np.testing.assert_allclose(lin.K @ md.shapes, lin.M @ md.shapes * w2, rtol=1e-9, atol=1e-6)
        assert np.all(np.diff(md.natural_frequencies_hz) > 0)
        # every eigenvalue of the state matrix is accounted for: pairs twice, reals once
        count = sum(2 if d.oscillatory else 1 for d in md.damped)
        assert count == 2 * lin.dof
        lam = np.linalg.eigvals(lin.state_matrix())
        for d in md.damped:
            assert np.min(np.abs(lam - d.eigenvalue)) <= 1e-9 * abs(d.eigenvalue)
            assert 0 < d.damping_ratio <= 1 + 1e-12
        out = md.to_dict()
        json.dumps(out)
        assert out["model"] == model.name and len(out["natural_frequencies_hz"]) == lin.dof
        assert set(out["damped"][0]) >= {"frequency_hz", "damping_ratio"}
        assert set(out["mode_shapes"]) == set(lin.nodes)
    # the BR fundamental on the seat surface: 5.11 Hz (the classic 4-6 Hz seated resonance)
    assert fr.modes(sbhm.load_model(BR)).natural_frequencies_hz[0] == pytest.approx(5.11, abs=0.01)


# --------------------------------------------------------------------------- linearisation


def test_linear_models_give_their_own_matrices():
    """For linear models the coupling columns are the base column of the full matrices
    (built independently in tests/linear_exact.py)."""
    for model in (sbhm.load_model(BR), sbhm.load_model(WS), sbhm.load_model(WS, seat=True)):
        K, C = full_matrices(model)
        lin = fr.linearise(model)
        np.testing.assert_array_equal(lin.K, K[1:, 1:])
        np.testing.assert_array_equal(lin.C, C[1:, 1:])
        np.testing.assert_allclose(lin.Kb, -K[1:, 0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(lin.Cb, -C[1:, 0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(lin.u, sbhm.static_equilibrium(model).u[1:], rtol=1e-12)
        np.testing.assert_array_equal(lin.M, np.diag([n.mass for n in model.nodes]))


def _residual(model: Model, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Element forces on the free nodes [N] (gravity left out), base first in u and v,
    from the plain-Python element laws (independent of the tangent code)."""
    idx = {n: i for i, n in enumerate(model.node_names)}
    r = np.zeros(len(model.node_names))
    for el in model.elements:
        lo, up = idx[el.lower], idx[el.upper]
        force = el.force(u[lo] - u[up], v[lo] - v[up])
        r[up] += force
        r[lo] -= force
    return r[1:]


def _tabulated_model() -> Model:
    force_table = TabulatedForce((-0.01, 0.0, 0.004, 0.02), (-800.0, 0.0, 600.0, 4_000.0))
    stiffness_table = TabulatedStiffness((-0.01, 0.0, 0.005, 0.03), (30_000.0, 40_000.0, 70_000.0, 150_000.0))
    contact_table = TabulatedStiffness((0.0, 0.002, 0.01), (20_000.0, 35_000.0, 90_000.0))
    return Model(
        "tabulated",
        (Node("a", 20.0), Node("b", 30.0)),
        (
            Element("force_table", BASE, "a", SpringDamper(force_table, 300.0)),
            Element("stiffness_table", "a", "b", SpringDamper(stiffness_table, 150.0)),
            Element("contact", BASE, "b", Contact(contact_table, 80.0, gap=0.006)),  # closed at equilibrium
            Element("far_contact", BASE, "b", Contact(LinearSpring(1e6), 500.0, gap=0.5)),  # open: drops out
            Element("strap", "a", "b", Strap(LinearSpring(1e6), 500.0, slack=0.5)),  # slack: drops out
        ),
    )


def test_tabulated_laws_linearise_like_finite_differences_of_the_residual():
    model = _tabulated_model()
    lin = fr.linearise(model)
    u = np.concatenate([[0.0], lin.u])
    names = model.node_names
    delta = {e.name: u[names.index(e.lower)] - u[names.index(e.upper)] for e in model.elements}
    # the equilibrium lies off every knot (by far more than the difference step), on
    # non-linear segments, and the contact is closed there
    h = 1e-6
    for name, law in (("force_table", model.element("force_table").law.spring),
                      ("stiffness_table", model.element("stiffness_table").law.spring)):
        assert np.min(np.abs(np.asarray(law.deflection) - delta[name])) > 100 * h
    assert delta["contact"] - 0.006 > 100 * h
    assert np.min(np.abs(np.array((0.0, 0.002, 0.01)) - (delta["contact"] - 0.006))) > 100 * h
    # central differences of the plain-Python residual. Within +-h the laws are exactly
    # linear (TabulatedForce) or quadratic (k(x) x), so the difference is exact up to
    # rounding ~ eps * 1e3 N / 1e-6 m = 2e-7 N/m against tangents of ~1e5 N/m.
    n = len(names)
    J = np.zeros((n - 1, n))
    Jv = np.zeros((n - 1, n))
    zero = np.zeros(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        J[:, j] = (_residual(model, u + e, zero) - _residual(model, u - e, zero)) / (2 * h)
        Jv[:, j] = (_residual(model, u, e) - _residual(model, u, -e)) / (2 * h)
    np.testing.assert_allclose(lin.K, -J[:, 1:], rtol=1e-7, atol=1e-3)
    np.testing.assert_allclose(lin.Kb, J[:, 0], rtol=1e-7, atol=1e-3)
    np.testing.assert_allclose(lin.C, -Jv[:, 1:], rtol=1e-7, atol=1e-3)
    np.testing.assert_allclose(lin.Cb, Jv[:, 0], rtol=1e-7, atol=1e-3)
    # and the tangent is not the secant k(x) (a typical mistake): it differs here
    x = delta["stiffness_table"]
    secant = model.element("stiffness_table").law.spring.force(x) / x
    assert abs(-lin.K[0, 1] - secant) > 0.05 * secant
    # the open contact and the slack strap contribute nothing: the same as without them
    trimmed = model.replace(elements=model.elements[:3])
    # (the equilibrium solve may differ in the last bit, hence 1e-12)
    np.testing.assert_allclose(fr.linearise(trimmed).K, lin.K, rtol=1e-12)
    np.testing.assert_allclose(fr.linearise(trimmed).C, lin.C, rtol=1e-12)


def test_attachments_placed_after_settling_drop_out_and_closed_contacts_linearise():
    plain = fr.linearise(sbhm.load_model("sbhm"))
    dressed = fr.linearise(sbhm.load_model("sbhm", headroom=0.05, belt=True))
    touching = fr.linearise(sbhm.load_model("sbhm", headroom=0.0, belt=True))  # roof just touching
    for lin in (dressed, touching):
        for a, b in ((lin.K, plain.K), (lin.C, plain.C), (lin.Kb, plain.Kb), (lin.Cb, plain.Cb)):
            np.testing.assert_array_equal(a, b)
    # the SBHM buttock is a contact, closed under the body's weight: it linearises with
    # its linear-range stiffness and its damping
    p, s = plain.index("pelvis"), plain.index("seat")
    assert plain.K[p, s] == pytest.approx(-90_000.0, rel=1e-9)
    assert plain.C[p, s] == pytest.approx(-2_064.0, rel=1e-12)


def test_sbhm_linearises_to_boileau_rakheja_on_the_same_seat():
    """Issue item 5: the default tables are linear with the BR stiffness at the static
    point, so the linearised SBHM is BR on the default seat (to rounding of the table
    tangent, ~1e-9), and so are its responses over 0.5-20 Hz."""
    s = fr.linearise(sbhm.load_model("sbhm"))
    b = fr.linearise(sbhm.load_model(BR, seat=True))
    assert s.nodes == b.nodes
    np.testing.assert_allclose(s.K, b.K, rtol=1e-8, atol=1e-3)
    np.testing.assert_allclose(s.C, b.C, rtol=1e-12)
    f = np.linspace(0.5, 20.0, 79)
    for q in fr.QUANTITIES:
        for at in ("floor", "seat"):
            np.testing.assert_allclose(
                fr.frequency_response(sbhm.load_model("sbhm"), f, q, at=at).value,
                fr.frequency_response(sbhm.load_model(BR, seat=True), f, q, at=at).value,
                rtol=1e-7,
            )


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "grid,match",
    [
        ([], "empty"),
        ([1.0, 0.0], "> 0"),
        ([-1.0], "> 0"),
        ([1.0, float("nan")], "finite"),
        ([1.0, float("inf")], "finite"),
        ([[1.0, 2.0]], "one-dimensional"),
        (["a"], "numbers"),
    ],
)
def test_bad_frequency_grids_are_refused(grid, match):
    model = sbhm.load_model(BR)
    for func in (fr.transmissibility, fr.apparent_mass, fr.impedance):
        with pytest.raises(sbhm.InputError, match=match):
            func(model, grid)


def test_bad_arguments_are_refused():
    model = sbhm.load_model(BR)
    with pytest.raises(sbhm.InputError, match="no node 'neck'"):
        fr.transmissibility(model, [1.0], "neck")
    with pytest.raises(sbhm.InputError, match="moves with the driven base"):
        fr.transmissibility(sbhm.load_model("sbhm"), [1.0], "seat", at="seat")
    with pytest.raises(sbhm.InputError, match="has no seat DOF"):
        fr.apparent_mass(model, [1.0], at="floor")
    with pytest.raises(sbhm.InputError, match="at must be"):
        fr.linearise(model, at="roof")  # type: ignore[arg-type]
    with pytest.raises(sbhm.InputError, match="quantity must be"):
        fr.frequency_response(model, [1.0], "stiffness")  # type: ignore[arg-type]
    with pytest.raises(sbhm.InputError, match="sbhm Model"):
        fr.linearise("boileau-rakheja-1998")  # type: ignore[arg-type]
    with pytest.raises(sbhm.InputError, match="linearise again"):
        fr.modes(fr.linearise(sbhm.load_model("sbhm")), at="seat")
    # a single frequency may be a scalar
    assert fr.apparent_mass(model, 2.0).frequency_hz.tolist() == [2.0]


def test_sbhm_leaves_the_linear_range_at_large_amplitude():
    """The small-amplitude agreement above is not automatic: at 10 m/s^2 near the 4.7 Hz
    resonance the pelvis acceleration exceeds g, the buttock contact opens (lift-off) and
    the steady head response departs from the linearisation (observed -6.6 % in magnitude,
    -46 deg in phase), while Boileau-Rakheja (linear) still matches it to 1e-6."""
    f, amplitude = 4.5, 10.0
    w = 2 * math.pi * f
    for name, kw, linear in (("sbhm", {}, False), (BR, {"seat": True}, True)):
        model = sbhm.load_model(name, **kw)
        res = sbhm.simulate(model, sbhm.sine(amplitude, f), duration=3.0, solver="rk4", dt=1e-4, output_dt=5e-4)
        window = res.time >= 2.0
        head = _fit(res.time[window], res.node("head", "a")[window], w) / amplitude
        predicted = fr.transmissibility(model, [f]).value[0]
        error = abs(head - predicted) / abs(predicted)
        if linear:
            assert error <= 1e-6
        else:
            assert error > 0.2
            assert res.deflection[window, res.element_names.index("buttock")].min() < 0  # lift-off
