"""Built-in models: published parameters, static equilibrium, SBHM default tables."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

import sbhm
from sbhm.elements import Contact, TabulatedStiffness
from sbhm.library import sbhm_default

VARIANTS = [
    ("boileau-rakheja-1998", False),
    ("boileau-rakheja-1998", True),
    ("wan-schimmels-1995", False),
    ("wan-schimmels-1995", True),
    ("sbhm", None),
]


def weight_above(model: sbhm.Model, section: sbhm.Section) -> float:
    """Weight [N] of the nodes cut off from the base when the section's elements are
    removed (the part of the body above the cut), found by a graph search."""
    cut = set(section.elements)
    adjacency: dict[str, set[str]] = {n: set() for n in model.node_names}
    for e in model.elements:
        if e.name not in cut and not e.after_settle:
            adjacency[e.lower].add(e.upper)
            adjacency[e.upper].add(e.lower)
    seen = {sbhm.BASE}
    queue = deque([sbhm.BASE])
    while queue:
        for nxt in adjacency[queue.popleft()] - seen:
            seen.add(nxt)
            queue.append(nxt)
    return sum(n.mass for n in model.nodes if n.name not in seen) * sbhm.GRAVITY


@pytest.mark.parametrize("name,seat", VARIANTS)
def test_static_section_forces_equal_weight_above_the_cut(name: str, seat: bool | None) -> None:
    model = sbhm.load_model(name, seat=seat)
    # tight solver tolerances: the check is of the statics and the sections, and the
    # default rtol 1e-6 would allow drifts far above the 1e-9 asked here
    res = sbhm.simulate(model, sbhm.no_motion(), duration=0.05, output_dt=0.01, rtol=1e-10, atol=1e-13)
    for section in model.sections:
        expected = weight_above(model, section)
        assert expected > 0
        np.testing.assert_allclose(res.section(section.name), expected, rtol=1e-9)


def test_published_parameters() -> None:
    # Boileau & Rakheja (1998) as restated in docs/models.md and the paper's §2.
    br = sbhm.load_model("boileau-rakheja-1998")
    assert [n.mass for n in br.nodes] == [12.78, 8.62, 28.49, 5.31]
    assert [e.law.spring.k for e in br.elements] == [90_000.0, 162_800.0, 183_000.0, 310_000.0]
    assert [e.law.damping for e in br.elements] == [2_064.0, 4_585.0, 4_750.0, 400.0]
    # Wan & Schimmels (1995): total mass 60.67 kg as the paper states.
    ws = sbhm.load_model("wan-schimmels-1995")
    assert ws.total_mass == pytest.approx(60.67)
    spine = ws.element("spine")
    assert (spine.lower, spine.upper, spine.law.spring.k, spine.law.damping) == ("pelvis", "upper_torso", 192_000.0, 909.1)
    assert ws.sections[1].elements == ("lower_torso", "spine")


def test_seat_dof_defaults_and_rewiring() -> None:
    model = sbhm.load_model("wan-schimmels-1995", seat=True)
    assert model.node("seat").mass == 12.0
    assert model.element("seat_base").law.spring.k == 1.0e6
    assert model.element("seat_base").law.damping == 2_000.0
    assert model.element("buttock").lower == "seat"
    custom = sbhm.load_model("boileau-rakheja-1998", seat=sbhm.Seat(mass=20.0, stiffness=5e5, damping=100.0))
    assert custom.node("seat").mass == 20.0 and custom.element("seat_base").law.spring.k == 5e5


SBHM_BODY = [("seat_base", 1.0e6), ("buttock", 90_000.0), ("lumbar", 162_800.0), ("thoracic", 183_000.0), ("cervical", 310_000.0)]


@pytest.mark.parametrize("name,k_br", SBHM_BODY)
def test_sbhm_tables_are_linear_with_the_boileau_rakheja_slope_in_the_linear_range(name: str, k_br: float) -> None:
    # The paper's rule: inside the chosen deflection range the characteristic is linear,
    # R > 0.9998 for the least-squares line, and (project rule) its slope is the
    # Boileau–Rakheja stiffness. The range is 3 static deflections (computed here by hand
    # from the masses above the element).
    model = sbhm.load_model("sbhm")
    masses = {"seat_base": 67.2, "buttock": 55.2, "lumbar": 42.42, "thoracic": 33.8, "cervical": 5.31}
    d_lin = 3.0 * masses[name] * sbhm.GRAVITY / k_br
    el = model.element(name)
    # the spinal elements and the seat base keep the linear law in tension too
    x = np.linspace(0.0 if name == "buttock" else -d_lin, d_lin, 201)
    f = np.array([el.law.spring.force(d) for d in x])
    slope, _ = np.polyfit(x, f, 1)
    r = np.corrcoef(x, f)[0, 1]
    assert r > 0.9998
    assert slope == pytest.approx(k_br, rel=0.01)
    # the static point lies inside the linear range and progressive stiffening follows it
    assert masses[name] * sbhm.GRAVITY / k_br < d_lin
    assert el.law.spring.tangent(4 * d_lin) > 3 * k_br


def test_sbhm_tables_monotonic_and_buttock_unilateral() -> None:
    model = sbhm.load_model("sbhm")
    for el in model.elements:
        spring = el.law.spring
        assert isinstance(spring, TabulatedStiffness)
        x = np.linspace(-0.02, 0.2, 2001)
        f = np.array([spring.force(d) for d in x])
        assert np.all(np.diff(f) > 0), el.name
    buttock = model.element("buttock").law
    assert isinstance(buttock, Contact) and buttock.gap == 0.0
    assert buttock.force(-0.01, -5.0) == 0.0
    assert buttock.force(0.001, -50.0) == 0.0  # closed, but the damper may not pull


@pytest.mark.parametrize("velocity", [5.0, 10.0])
def test_sbhm_buttock_never_in_tension_and_operator_lifts_off(velocity: float) -> None:
    res = sbhm.simulate(sbhm.load_model("sbhm"), sbhm.upthrow(peak_velocity=velocity), duration=0.5)
    assert res.peaks("elements")["buttock"].max_tension_N == 0.0
    assert np.all(res.element("buttock") >= 0.0)
    # after the roof stop the body leaves the cushion (deflection < 0), and an open
    # contact carries exactly nothing; a closed one may also carry 0 while its damper
    # would pull (max(0, ...)), but never less
    d = res.deflection[:, res.element_names.index("buttock")]
    assert (d < 0).any(), "after the roof stop the body must leave the cushion"
    assert np.all(res.element("buttock")[d <= 0] == 0.0)


def test_sbhm_linearises_to_boileau_rakheja_on_the_same_seat() -> None:
    # The tangent stiffness at the static point equals the Boileau–Rakheja one (linear range).
    from sbhm.solvers.static import tangent_matrices

    s = sbhm.load_model("sbhm")
    b = sbhm.load_model("boileau-rakheja-1998", seat=True)
    ks, cs = tangent_matrices(s, sbhm.static_equilibrium(s).u)
    kb, cb = tangent_matrices(b, sbhm.static_equilibrium(b).u)
    np.testing.assert_allclose(ks, kb, rtol=1e-6)
    np.testing.assert_allclose(cs, cb)


def test_stiffening_rule_is_documented_in_the_table_builder() -> None:
    table = sbhm_default.stiffening_table(1000.0, 0.001, tension=True)
    assert table.deflection[:3] == (-0.003, 0.0, 0.003)
    assert table.stiffness[-1] == 12_000.0


def test_roof_contact_measured_from_the_seated_equilibrium() -> None:
    # The head must rise exactly `headroom` above its static position before the roof pushes.
    model = sbhm.load_model("boileau-rakheja-1998", seat=True, headroom=0.02)
    eq = sbhm.static_equilibrium(model)
    u_head = eq.u[model.node_names.index("head")]
    roof = model.element("head_roof")
    assert roof.after_settle and roof.upper == sbhm.BASE and roof.lower == "head"
    assert roof.force(u_head + 0.0199, 1.0) == 0.0
    assert roof.force(u_head + 0.0201, 0.0) == pytest.approx(2.0e6 * 1e-4)
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.3)
    assert res.peaks()["head_roof"].max_compression_N > 0.0
    rel = res.node("head") - res.node("base")
    hit = res.section("head_roof") > 0
    assert np.all(rel[hit] > u_head + 0.02 - 1e-9)
    # the same run with settle=3 s (roof attached after settling) gives the same peak; both
    # at tight tolerances, so that the comparison is of the two starts and not of the solver's
    # error (at the default rtol 1e-6 each is within 1e-5 of the exact peak, not 1e-6)
    tight = {"rtol": 1e-10, "atol": 1e-13, "output_dt": None}
    peak = sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.3, **tight).peaks()["head_roof"]
    res3 = sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.3, settle=3.0, **tight)
    assert res3.peaks()["head_roof"].max_compression_N == pytest.approx(peak.max_compression_N, rel=1e-6)
