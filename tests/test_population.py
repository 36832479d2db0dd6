"""Occupant scaling: dimensional consistency, presets, limits that follow the occupant."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import sbhm
from sbhm.elements import TabulatedStiffness
from sbhm.solvers.static import static_equilibrium
from sbhm.studies.population import (
    LIMIT_REFERENCE_MASS,
    REFERENCE_MASS,
    describe,
    length_scale,
    occupant,
    occupant_limits,
)

LB = 0.45359237  # kg per pound (exact, by definition)


def _section_forces(model: sbhm.Model) -> dict[str, float]:
    """Static section forces [N] from the static equilibrium (elements at rest)."""
    eq = static_equilibrium(model)
    names = model.node_names
    force = {e.name: e.law.force(eq.u[names.index(e.lower)] - eq.u[names.index(e.upper)], 0.0, 0.0) for e in model.elements}
    return {s.name: sum(force[e] for e in s.elements) for s in model.sections}


def test_presets_are_the_hybrid_iii_family_masses() -> None:
    # Hybrid III 5th female 108 lb, 50th male 172.3 lb, 95th male 223 lb; the presets
    # state these to 0.1 kg
    for name, pounds in (("5F", 108.0), ("50M", 172.3), ("95M", 223.0)):
        assert sbhm.OCCUPANT_PRESETS[name].total_mass == pytest.approx(pounds * LB, abs=0.05)
    assert [p.total_mass for p in sbhm.OCCUPANT_PRESETS.values()] == [49.0, 78.2, 101.2]


@pytest.mark.parametrize("preset", ["5F", "50M", "95M"])
def test_preset_masses_scale_every_body_mass(preset: str) -> None:
    model = sbhm.load_model("boileau-rakheja-1998")
    scaled = sbhm.scale_occupant(model, preset=preset)
    lam_m = sbhm.OCCUPANT_PRESETS[preset].total_mass / REFERENCE_MASS
    for a, b in zip(model.nodes, scaled.nodes):
        assert b.mass == pytest.approx(a.mass * lam_m, rel=1e-15)
    assert scaled.total_mass == pytest.approx(55.2 * lam_m, rel=1e-12)  # Boileau-Rakheja seated mass 55.2 kg


@pytest.mark.parametrize("name", ["boileau-rakheja-1998", "wan-schimmels-1995"])
@pytest.mark.parametrize("mass", [49.0, 101.2, 150.0])
def test_linear_models_natural_frequencies_scale_with_one_over_lambda_l(name: str, mass: float) -> None:
    model = sbhm.load_model(name)
    scaled = sbhm.scale_occupant(model, mass)
    lam_l = length_scale(mass)
    f0 = sbhm.modes(model).natural_frequencies_hz
    f1 = sbhm.modes(scaled).natural_frequencies_hz
    # exact scaling: K -> lambda_L K, M -> lambda_L^3 M, so w^2 -> w^2 / lambda_L^2;
    # only the eigen-solver's round-off is left
    np.testing.assert_allclose(f1 * lam_l, f0, rtol=1e-10)
    z0 = [m.damping_ratio for m in sbhm.modes(model).damped]
    z1 = [m.damping_ratio for m in sbhm.modes(scaled).damped]
    np.testing.assert_allclose(z1, z0, rtol=1e-9)  # c -> lambda_L^2 c keeps every damping ratio


@pytest.mark.parametrize("name", ["boileau-rakheja-1998", "wan-schimmels-1995"])
def test_linear_models_static_forces_scale_with_lambda_m(name: str) -> None:
    model = sbhm.load_model(name, seat=True)
    scaled = sbhm.scale_occupant(model, 49.0)
    lam_m = 49.0 / REFERENCE_MASS
    before, after = _section_forces(model), _section_forces(scaled)
    seat_weight = 12.0 * sbhm.GRAVITY  # the seat is hardware: not scaled
    for s in before:
        if s == "seat_base":
            assert after[s] - seat_weight == pytest.approx((before[s] - seat_weight) * lam_m, rel=1e-12)
        else:
            assert after[s] == pytest.approx(before[s] * lam_m, rel=1e-12)  # the weight above, x lambda_m


def test_tables_scale_deflections_and_stiffness_by_lambda_l_and_hardware_is_kept() -> None:
    model = sbhm.load_model("sbhm")
    scaled = sbhm.scale_occupant(model, preset="95M")
    lam_l = length_scale(101.2)
    for a, b in zip(model.elements, scaled.elements):
        if a.name == "seat_base":
            assert b == a
            continue
        sa, sb = a.law.spring, b.law.spring  # type: ignore[union-attr]
        assert isinstance(sa, TabulatedStiffness) and isinstance(sb, TabulatedStiffness)
        np.testing.assert_allclose(sb.deflection, np.array(sa.deflection) * lam_l, rtol=1e-15)
        np.testing.assert_allclose(sb.stiffness, np.array(sa.stiffness) * lam_l, rtol=1e-15)
        assert b.law.damping == pytest.approx(a.law.damping * lam_l**2, rel=1e-15)
    assert scaled.node("seat").mass == model.node("seat").mass


def test_force_table_ordinates_scale_with_lambda_l_squared() -> None:
    table = sbhm.TabulatedForce((0.0, 0.01, 0.02), (0.0, 1000.0, 3000.0))
    model = sbhm.Model("m", (sbhm.Node("mass", 10.0),),
                       (sbhm.Element("spring", "base", "mass", sbhm.SpringDamper(table, 100.0)),))
    lam_l = length_scale(60.0)
    scaled = sbhm.scale_occupant(model, 60.0).element("spring").law.spring
    np.testing.assert_allclose(scaled.deflection, np.array(table.deflection) * lam_l, rtol=1e-15)
    np.testing.assert_allclose(scaled.force_values, np.array(table.force_values) * lam_l**2, rtol=1e-15)


def test_roof_and_belt_keep_their_clearance_at_the_seated_position() -> None:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True, headroom=0.05, belt=sbhm.Belt(slack=0.01))
    scaled = sbhm.scale_occupant(model, preset="5F")
    eq = static_equilibrium(scaled)
    names = scaled.node_names
    roof: Any = scaled.element("head_roof").law
    assert roof.gap - eq.u[names.index("head")] == pytest.approx(0.05, abs=1e-12)
    belt: Any = scaled.element("lap_belt").law
    delta_eq = eq.u[names.index("seat")] - eq.u[names.index("pelvis")]
    assert belt.slack + delta_eq == pytest.approx(0.01, abs=1e-12)
    # the same as placing them on the scaled body
    direct = sbhm.load_model("boileau-rakheja-1998", seat=True)
    direct = sbhm.scale_occupant(direct, preset="5F")
    from sbhm.library import with_belt, with_roof

    direct = with_belt(with_roof(direct, sbhm.Roof(0.05)), sbhm.Belt(slack=0.01))
    assert direct.element("head_roof").law.gap == pytest.approx(roof.gap, abs=1e-12)  # type: ignore[union-attr]
    assert direct.element("lap_belt").law.slack == pytest.approx(belt.slack, abs=1e-12)  # type: ignore[union-attr]


def test_limits_follow_the_occupant() -> None:
    fifty = occupant_limits(sbhm.OCCUPANT_PRESETS["50M"])
    assert (fifty["lumbar_compression"].value, fifty["neck_tension"].value, fifty["neck_compression"].value) == (6672.0, 4170.0, 4000.0)
    assert not any(v.scaled for v in fifty.values())
    assert occupant_limits(None) == fifty
    small = occupant_limits(sbhm.OCCUPANT_PRESETS["5F"])
    # FMVSS 208 S15.3.6 publishes the 5th-female upper-neck limits
    assert (small["neck_tension"].value, small["neck_compression"].value) == (2620.0, 2520.0)
    assert not small["neck_tension"].scaled
    # lumbar: scaled by (m/78.2)^(2/3): 6 672 N x 0.7323 = 4.89 kN for the 5F,
    # 6 672 N x 1.1875 = 7.92 kN for the 95M
    assert small["lumbar_compression"].scaled and round(small["lumbar_compression"].value / 1000, 2) == 4.89
    large = occupant_limits(sbhm.OCCUPANT_PRESETS["95M"])
    assert round(large["lumbar_compression"].value / 1000, 2) == 7.92
    assert large["neck_tension"].value == pytest.approx(4170.0 * (101.2 / LIMIT_REFERENCE_MASS) ** (2 / 3), rel=1e-12)
    assert all(v.scaled for v in large.values())


def test_describe_lists_the_changed_numbers_by_path() -> None:
    rows = describe(sbhm.load_model("boileau-rakheja-1998"), sbhm.OCCUPANT_PRESETS["5F"])
    paths = {p: (a, b) for p, a, b in rows}
    assert paths["nodes.head.mass"] == (5.31, pytest.approx(5.31 * 49.0 / 75.4))
    assert "elements.lumbar.law.spring.k" in paths and "elements.lumbar.law.damping" in paths


def test_bad_occupants_are_refused() -> None:
    model = sbhm.load_model("sbhm")
    with pytest.raises(sbhm.InputError, match="5F, 50M, 95M"):
        sbhm.scale_occupant(model, preset="7X")
    with pytest.raises(sbhm.InputError, match="exactly one"):
        sbhm.scale_occupant(model, 60.0, preset="5F")
    with pytest.raises(sbhm.InputError, match="exactly one"):
        sbhm.scale_occupant(model)
    with pytest.raises(sbhm.InputError, match="> 0"):
        sbhm.scale_occupant(model, -3.0)
    with pytest.raises(sbhm.InputError, match="must be a number"):
        occupant(None)  # type: ignore[arg-type]


def test_a_body_load_stroke_absorber_scales_like_the_other_laws() -> None:
    """A tabulated absorber in the body (not hardware): stiffnesses x lambda_L, strokes x
    lambda_L, crush forces and damping x lambda_L**2, so the energy it can absorb,
    the integral of F ds, scales by lambda_L**3 = lambda_m exactly, like the kinetic energy
    of the scaled masses at the same speed."""
    law = sbhm.TabulatedAbsorber(2.0e6, (0.0, 0.03, 0.05, 0.12), (4000.0, 4000.0, 7000.0, 7000.0), 1.0e7, 300.0)
    model = sbhm.Model("m", (sbhm.Node("mass", 40.0),), (sbhm.Element("pad", "base", "mass", law),))
    lam_m = 60.0 / REFERENCE_MASS
    lam_l = lam_m ** (1.0 / 3.0)
    scaled: Any = sbhm.scale_occupant(model, 60.0).element("pad").law
    assert isinstance(scaled, sbhm.TabulatedAbsorber)
    np.testing.assert_allclose(scaled.stroke, np.array(law.stroke) * lam_l, rtol=1e-15)
    np.testing.assert_allclose(scaled.crush_force, np.array(law.crush_force) * lam_l**2, rtol=1e-15)
    assert scaled.stiffness == pytest.approx(law.stiffness * lam_l, rel=1e-15)
    assert scaled.bottoming_stiffness == pytest.approx(law.bottoming_stiffness * lam_l, rel=1e-15)
    assert scaled.damping == pytest.approx(law.damping * lam_l**2, rel=1e-15)

    def capacity(a: Any) -> float:
        f, s = np.asarray(a.crush_force), np.asarray(a.stroke)
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s)))  # exact for a piecewise-linear F(s)

    assert capacity(scaled) == pytest.approx(capacity(law) * lam_m, rel=1e-12)
