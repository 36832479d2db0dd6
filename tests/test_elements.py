"""Element laws (docs/physics.md §1–2): values, signs, unilateral behaviour, the crush
absorber's plasticity and energy, table validation and files, and the compiled kernel
against the plain-Python reference."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sbhm
from sbhm import (
    Contact,
    CrushAbsorber,
    Element,
    InputError,
    LinearSpring,
    Model,
    Node,
    SpringDamper,
    Strap,
    TabulatedForce,
    TabulatedStiffness,
)
from sbhm.solvers import kernel
from sbhm.solvers.packing import pack_model

# --------------------------------------------------------------------------- fixtures

#: force table: (0, 0), (0.01, 100), (0.03, 500): slopes 10 000 N/m then 20 000 N/m
FORCE_TABLE = TabulatedForce((0.0, 0.01, 0.03), (0.0, 100.0, 500.0))
#: stiffness table: (0, 1000), (0.01, 2000), (0.02, 4000): slopes 1e5 then 2e5 N/m^2
STIFF_TABLE = TabulatedStiffness((0.0, 0.01, 0.02), (1000.0, 2000.0, 4000.0))
#: absorber: elastic 1e5 N/m, crush at 2 000 N (onset at 0.02 m), 0.1 m stroke, 1e7 bottoming
ABSORBER = CrushAbsorber(stiffness=1.0e5, crush_force=2000.0, stroke=0.1, bottoming_stiffness=1.0e7)


# --------------------------------------------------------------------------- linear laws


def test_linear_spring_value_and_sign():
    law = SpringDamper(LinearSpring(1000.0))
    # k = 1000 N/m, delta = 0.01 m (shortening) -> +10 N compression
    assert law.force(0.01, 0.0) == pytest.approx(10.0, rel=1e-15)
    # extension delta = -0.01 m -> -10 N (tension, bilateral spring)
    assert law.force(-0.01, 0.0) == pytest.approx(-10.0, rel=1e-15)


def test_linear_spring_damper_sum():
    law = SpringDamper(LinearSpring(2.0e4), 300.0)
    # 2e4 * 0.005 = 100 N spring, 300 * (-0.2) = -60 N damper -> 40 N
    assert law.force(0.005, -0.2) == pytest.approx(40.0, rel=1e-14)


def test_pure_linear_damper():
    law = SpringDamper(LinearSpring(0.0), 2000.0)
    # c = 2000 N s/m, rate 0.5 m/s -> 1000 N, independent of the deflection
    assert law.force(0.3, 0.5) == pytest.approx(1000.0, rel=1e-15)
    assert law.force(-0.3, 0.5) == pytest.approx(1000.0, rel=1e-15)
    # a bilateral damper pulls when the element lengthens
    assert law.force(0.0, -0.25) == pytest.approx(-500.0, rel=1e-15)


def test_element_delegates_to_law():
    el = Element("e", "base", "m", SpringDamper(LinearSpring(500.0), 10.0))
    # 500 * 0.02 + 10 * 1 = 20 N
    assert el.force(0.02, 1.0) == pytest.approx(20.0, rel=1e-15)


# --------------------------------------------------------------------------- tables


@pytest.mark.parametrize(
    "delta, expected",
    [
        (0.0, 0.0),
        (0.005, 50.0),  # half way along the first segment: 0.5 * 100
        (0.01, 100.0),  # a knot
        (0.02, 300.0),  # 100 + 20 000 * 0.01
        (0.03, 500.0),  # last knot
        (0.05, 900.0),  # extrapolated with the last slope: 500 + 20 000 * 0.02
        (-0.01, -100.0),  # extrapolated with the first slope: 10 000 * (-0.01)
    ],
)
def test_tabulated_force_interpolation_and_extrapolation(delta, expected):
    law = SpringDamper(FORCE_TABLE)
    assert law.force(delta, 0.0) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_tabulated_force_with_damping():
    # table 50 N at 0.005 m plus damper 100 * 0.1 = 10 N
    assert SpringDamper(FORCE_TABLE, 100.0).force(0.005, 0.1) == pytest.approx(60.0, rel=1e-13)


@pytest.mark.parametrize(
    "delta, expected",
    [
        (0.005, 1500.0 * 0.005),  # k = 1500 (midway 1000..2000) -> 7.5 N
        (0.015, 3000.0 * 0.015),  # k = 3000 (midway 2000..4000) -> 45 N
        (0.03, 6000.0 * 0.03),  # k extrapolated: 4000 + 2e5 * 0.01 = 6000 -> 180 N
        (-0.005, 500.0 * -0.005),  # k extrapolated: 1000 - 1e5 * 0.005 = 500 -> -2.5 N
    ],
)
def test_tabulated_stiffness_is_k_of_delta_times_delta(delta, expected):
    law = SpringDamper(STIFF_TABLE)
    assert law.force(delta, 0.0) == pytest.approx(expected, rel=1e-12)


def test_tables_validation():
    with pytest.raises(InputError, match="at least 2 points"):
        TabulatedForce((0.0,), (1.0,))
    with pytest.raises(InputError, match="at least 2 points"):
        TabulatedStiffness((), ())
    with pytest.raises(InputError, match="strictly increasing"):
        TabulatedForce((0.0, 0.01, 0.01), (0.0, 1.0, 2.0))
    with pytest.raises(InputError, match="strictly increasing"):
        TabulatedStiffness((0.02, 0.01), (1.0, 2.0))
    with pytest.raises(InputError, match="finite"):
        TabulatedForce((0.0, math.nan), (0.0, 1.0))
    with pytest.raises(InputError, match="finite"):
        TabulatedStiffness((0.0, 0.01), (1.0, math.inf))
    with pytest.raises(InputError, match="points"):
        TabulatedForce((0.0, 0.01, 0.02), (0.0, 1.0))  # length mismatch 3 vs 2
    with pytest.raises(InputError, match="numbers"):
        TabulatedForce((0.0, "x"), (0.0, 1.0))


def test_negative_stiffness_knots_and_falling_unilateral_force_tables_refused():
    # issue 11: a negative stiffness knot gave -2 448 N at 30 mm compression
    with pytest.raises(InputError, match=r"stiffness\[1\] must be >= 0, got -100000"):
        TabulatedStiffness((0.0, 0.03), (1e5, -1e5))
    with pytest.raises(InputError, match=r"force\[2\] must not fall below force\[1\]"):
        Contact(TabulatedForce((0.0, 0.01, 0.02), (0.0, 100.0, 50.0)), 0.0)
    with pytest.raises(InputError, match=r"strap spring.force\[1\]"):
        Strap(TabulatedForce((0.0, 0.01), (10.0, 5.0)), 0.0)
    # a bilateral spring may soften (a physically unstable model is the user's choice)
    SpringDamper(TabulatedForce((-1.0, 1.0), (1e9, -1e9)), 0.0)


def test_negative_stiffness_and_damping_refused():
    with pytest.raises(InputError, match="stiffness"):
        LinearSpring(-1.0)
    with pytest.raises(InputError, match="finite"):
        LinearSpring(math.nan)
    with pytest.raises(InputError, match="damping"):
        SpringDamper(LinearSpring(1.0), -1.0)
    with pytest.raises(InputError, match="damping"):
        Contact(LinearSpring(1.0), -1.0)
    with pytest.raises(InputError, match="damping"):
        Strap(LinearSpring(1.0), -1.0)
    with pytest.raises(InputError, match="damping"):
        CrushAbsorber(1.0, 1.0, 0.1, 1.0, damping=-1.0)
    with pytest.raises(InputError, match="stiffness"):
        CrushAbsorber(0.0, 1.0, 0.1, 1.0)
    with pytest.raises(InputError, match="crush_force"):
        CrushAbsorber(1.0, -5.0, 0.1, 1.0)
    with pytest.raises(InputError, match="stroke"):
        CrushAbsorber(1.0, 1.0, -0.1, 1.0)
    with pytest.raises(InputError, match="gap"):
        Contact(LinearSpring(1.0), 0.0, gap=math.nan)


@pytest.mark.parametrize("suffix", [".csv", ".json"])
@pytest.mark.parametrize("table", [FORCE_TABLE, STIFF_TABLE], ids=["force", "stiffness"])
def test_table_round_trip(tmp_path, suffix, table):
    # awkward values that only survive an exact (repr) write
    cls = type(table)
    # (stiffness ordinates must be >= 0; a force table may go negative in tension)
    first = 1.0 / 3.0 if cls is TabulatedStiffness else -1.0 / 3.0
    t = cls((-0.1 / 3.0, 0.0, 1e-3 / 7.0, 0.2), (first, 0.0, math.pi, 1e5 / 7.0))
    path = tmp_path / f"table{suffix}"
    t.save(path)
    back = cls.load(path)
    assert back == t
    assert back != table  # the comparison can fail


def test_table_csv_with_header_and_comments_loads(tmp_path):
    path = tmp_path / "k.csv"
    path.write_text("# measured cushion\ndeflection_m, force_N\n0.0, 0.0\n0.01, 100\n\n0.03, 500\n")
    assert TabulatedForce.load(path) == FORCE_TABLE


def test_table_json_key_names(tmp_path):
    path = tmp_path / "k.json"
    STIFF_TABLE.save(path)
    data = json.loads(path.read_text())
    assert data == {"deflection": [0.0, 0.01, 0.02], "stiffness": [1000.0, 2000.0, 4000.0]}


def test_table_bad_files(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        TabulatedForce.load(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("deflection,force\n0,0\n0.01,abc\n")
    with pytest.raises(InputError, match="numbers"):
        TabulatedForce.load(bad)
    bad.write_text("0,0,1\n0.01,1,2\n")
    with pytest.raises(InputError, match="2 columns"):
        TabulatedForce.load(bad)
    bad.write_text("deflection,force\n")
    with pytest.raises(InputError, match="no data"):
        TabulatedForce.load(bad)
    bad.write_text("0,0\n0.01,1\n0.005,2\n")  # non-monotonic deflection
    with pytest.raises(InputError, match="strictly increasing"):
        TabulatedForce.load(bad)
    js = tmp_path / "bad.json"
    js.write_text(json.dumps({"deflection": [0, 1], "stiffness": [1, 2]}))
    with pytest.raises(InputError, match="force"):
        TabulatedForce.load(js)  # a stiffness file read as a force table


# --------------------------------------------------------------------------- contact


def test_contact_closed_force():
    law = Contact(LinearSpring(1.0e5), 1000.0, gap=0.01)
    # closed by 0.01 m beyond the gap: 1e5 * 0.01 = 1000 N
    assert law.force(0.02, 0.0) == pytest.approx(1000.0, rel=1e-13)
    # closing while closed: 1e5 * 0.001 + 1000 * 1 = 1100 N
    assert law.force(0.011, 1.0) == pytest.approx(1100.0, rel=1e-12)
    # opening slowly: 1000 - 1000 * 0.5 = 500 N (damper reduces, still compressive)
    assert law.force(0.02, -0.5) == pytest.approx(500.0, rel=1e-13)


def test_contact_open_transmits_nothing():
    law = Contact(LinearSpring(1.0e5), 1000.0, gap=0.01)
    # open (delta <= gap): exactly 0 even closing at 10 m/s (a damper would give 10 kN)
    assert law.force(0.005, 10.0) == 0.0
    assert law.force(0.01, 10.0) == 0.0  # at the gap itself
    assert law.force(-0.5, -10.0) == 0.0


def test_contact_never_pulls():
    law = Contact(LinearSpring(1.0e5), 1000.0, gap=0.01)
    # spring 1000 N, damper 1000 * (-2) = -2000 N: the sum -1000 N is clipped to 0
    assert law.force(0.02, -2.0) == 0.0


def test_contact_with_table_and_interference():
    # negative gap = interference: closed already at delta = 0 by 0.005 m
    law = Contact(FORCE_TABLE, 0.0, gap=-0.005)
    assert law.force(0.0, 0.0) == pytest.approx(50.0, rel=1e-12)  # table at 0.005 m
    assert law.force(-0.006, 0.0) == 0.0


# --------------------------------------------------------------------------- strap


def test_strap_tension_beyond_slack():
    law = Strap(LinearSpring(1.0e5), 1000.0, slack=0.01)
    # extension 0.02 m, 0.01 m past the slack: -1e5 * 0.01 = -1000 N (tension negative)
    assert law.force(-0.02, 0.0) == pytest.approx(-1000.0, rel=1e-13)
    # lengthening at 1 m/s adds tension: -1000 + 1000 * (-1) = -2000 N
    assert law.force(-0.02, -1.0) == pytest.approx(-2000.0, rel=1e-13)


def test_strap_never_pushes():
    law = Strap(LinearSpring(1.0e5), 1000.0, slack=0.01)
    assert law.force(0.05, 0.0) == 0.0  # compression: a strap buckles
    assert law.force(0.05, 3.0) == 0.0
    # taut but shortening fast: -1000 + 1000 * 2 = +1000 would push: clipped to 0
    assert law.force(-0.02, 2.0) == 0.0


def test_strap_slack_is_free():
    law = Strap(LinearSpring(1.0e5), 1000.0, slack=0.01)
    # extension 0.005 m < slack: zero, no damping even when lengthening at 100 m/s
    assert law.force(-0.005, -100.0) == 0.0
    assert law.force(-0.01, -100.0) == 0.0  # exactly at the slack


def test_strap_with_stiffness_table():
    law = Strap(STIFF_TABLE, 0.0, slack=0.0)
    # extension 0.015 m: k(0.015) = 3000 -> -(3000 * 0.015) = -45 N
    assert law.force(-0.015, 0.0) == pytest.approx(-45.0, rel=1e-12)


# --------------------------------------------------------------------------- crush absorber


def test_absorber_elastic_below_crush():
    # 1e5 * 0.015 = 1500 N < 2000 N crush force, set stays 0
    assert ABSORBER.force(0.015, 0.0, 0.0) == pytest.approx(1500.0, rel=1e-13)
    assert ABSORBER.update_state(0.015, 0.0) == 0.0
    # it stays attached in tension: -1e5 * 0.01 = -1000 N
    assert ABSORBER.force(-0.01, 0.0, 0.0) == pytest.approx(-1000.0, rel=1e-13)


def test_absorber_crushes_at_constant_force():
    for delta in (0.021, 0.05, 0.07, 0.119):
        # any deflection past the onset 0.02 m (and short of stroke + 0.02) carries F_c
        assert ABSORBER.force(delta, 0.0, 0.0) == pytest.approx(2000.0, rel=1e-12)


def test_absorber_permanent_set_and_elastic_unloading():
    p = ABSORBER.update_state(0.07, 0.0)
    # set = 0.07 - F_c / k = 0.07 - 0.02 = 0.05 m
    assert p == pytest.approx(0.05, rel=1e-13)
    assert ABSORBER.force(0.05, 0.0, p) == pytest.approx(0.0, abs=1e-9)  # unloaded to the set
    assert ABSORBER.force(0.06, 0.0, p) == pytest.approx(1000.0, rel=1e-10)  # 1e5 * 0.01
    assert ABSORBER.force(0.04, 0.0, p) == pytest.approx(-1000.0, rel=1e-10)  # tension about the set
    # reloading crushes again only at 0.05 + 0.02 = 0.07 m
    assert ABSORBER.force(0.069, 0.0, p) == pytest.approx(1900.0, rel=1e-10)
    assert ABSORBER.update_state(0.069, p) == p
    # the set never shrinks
    assert ABSORBER.update_state(0.0, p) == p


def test_absorber_bottoming():
    # trial set 0.125 - 0.02 = 0.105 m, 0.005 m past the 0.1 m stroke:
    # F = F_c + k_b * 0.005 = 2000 + 1e7 * 0.005 = 52 000 N
    assert ABSORBER.force(0.125, 0.0, 0.0) == pytest.approx(52000.0, rel=1e-10)
    assert ABSORBER.force(0.125, 0.0, 0.1) == pytest.approx(52000.0, rel=1e-10)
    # the stored set is capped at the stroke
    assert ABSORBER.update_state(0.125, 0.0) == pytest.approx(0.1, rel=1e-15)
    # unloading from the stroke: elastic about the set 0.1 m: 1e5 * 0.01 = 1000 N
    assert ABSORBER.force(0.11, 0.0, 0.1) == pytest.approx(1000.0, rel=1e-10)


def test_absorber_damping_in_parallel():
    law = CrushAbsorber(1.0e5, 2000.0, 0.1, 1.0e7, damping=50.0)
    # crushing 2000 N plus 50 * 2 = 100 N damper
    assert law.force(0.05, 2.0, 0.0) == pytest.approx(2100.0, rel=1e-12)


def _absorbed_energy(law: CrushAbsorber, history: np.ndarray) -> tuple[float, float]:
    """Trapezoidal integral of F d(delta) along ``history``, updating the set each step."""
    state = 0.0
    f_prev = law.force(history[0], 0.0, state)
    work = 0.0
    for a, b in zip(history[:-1], history[1:]):
        f = law.force(b, 0.0, state)
        state = law.update_state(b, state)
        work += 0.5 * (f_prev + f) * (b - a)
        f_prev = f
    return work, state


def test_absorber_energy_balance():
    # load to 0.07 m (set 0.05 m), unload to zero force (0.05 m), reload to 0.09 m
    # (set 0.07 m) and unload to zero force at the new set: all elastic energy comes
    # back, so the net work equals F_c * final set = 2000 * 0.07 = 140 J
    n = 20_000
    history = np.concatenate(
        [
            np.linspace(0.0, 0.07, n),
            np.linspace(0.07, 0.05, n)[1:],
            np.linspace(0.05, 0.09, n)[1:],
            np.linspace(0.09, 0.07, n)[1:],
        ]
    )
    work, p_final = _absorbed_energy(ABSORBER, history)
    assert p_final == pytest.approx(0.07, rel=1e-12)
    assert ABSORBER.force(history[-1], 0.0, p_final) == pytest.approx(0.0, abs=1e-6)
    assert work == pytest.approx(2000.0 * p_final, rel=1e-3)
    assert work == pytest.approx(140.0, rel=1e-3)


# --------------------------------------------------------------------------- kernel == Python


def _all_laws_model() -> Model:
    nodes = tuple(Node(f"m{i}", 1.0 + i) for i in range(9))
    laws = [
        SpringDamper(LinearSpring(1.0e4), 120.0),
        SpringDamper(LinearSpring(0.0), 800.0),  # pure damper
        SpringDamper(FORCE_TABLE, 30.0),
        SpringDamper(STIFF_TABLE, 0.0),
        Contact(LinearSpring(2.0e5), 500.0, gap=0.01),
        Contact(STIFF_TABLE, 40.0, gap=-0.002),
        Strap(LinearSpring(1.0e5), 500.0, slack=0.005),
        Strap(FORCE_TABLE, 10.0, slack=0.0),
        CrushAbsorber(1.0e5, 2000.0, 0.05, 1.0e7, damping=25.0),
    ]
    # a chain base -> m0 -> m1 -> ... so every node has a path to the base
    names = ("base",) + tuple(n.name for n in nodes)
    elements = tuple(Element(f"e{i}", names[i], names[i + 1], law) for i, law in enumerate(laws))
    return Model("all-laws", nodes, elements)


def test_kernel_element_force_matches_python():
    model = _all_laws_model()
    packed = pack_model(model)
    rng = np.random.default_rng(20240611)
    deltas = rng.uniform(-0.08, 0.12, 400)
    rates = rng.uniform(-5.0, 5.0, 400)
    # also hit table knots, gaps and slack exactly
    deltas = np.concatenate([deltas, [0.0, 0.01, 0.02, 0.03, -0.002, -0.005, 0.07]])
    rates = np.concatenate([rates, np.zeros(7)])
    checked = 0
    for e, el in enumerate(model.elements):
        ei_row, ep_row = packed.ei[e], packed.ep[e]
        is_absorber = isinstance(el.law, CrushAbsorber)
        for d, r in zip(deltas, rates):
            p = rng.uniform(0.0, 0.05) if is_absorber else 0.0
            want = el.force(float(d), float(r), p)
            got = kernel.element_force(float(d), float(r), p, 0.1, ei_row, ep_row, packed.tx, packed.ty)
            assert got == pytest.approx(want, rel=1e-12, abs=1e-12), (el.name, d, r, p)
            checked += 1
    assert checked == 9 * 407
    # the unilateral laws were exercised on both branches
    for e in (4, 5, 6, 7):
        forces = np.array([model.elements[e].force(float(d), float(r)) for d, r in zip(deltas, rates)])
        assert np.sum(forces == 0.0) > 20 and np.sum(np.abs(forces) > 10.0) > 20
    # and the absorber crushed (force at F_c plus damping) on some samples
    crushed = [abs(model.elements[8].law.force(float(d), 0.0, 0.0) - 2000.0) < 1e-9 for d in deltas]
    assert sum(crushed) > 20


def test_kernel_absorber_set_update_matches_python():
    model = _all_laws_model()
    packed = pack_model(model)
    e = 8
    law = model.elements[e].law
    # node displacements giving deflection 0.04 m on the absorber (u[lower] - u[upper])
    u = np.zeros(len(model.node_names))
    u[packed.ei[e, 0]] = 0.04
    pset = np.zeros(len(model.elements))
    kernel.update_sets(0.0, u, packed.ei, packed.ep, pset, packed.tx, packed.ty)
    # 0.04 - 2000 / 1e5 = 0.02 m
    assert pset[e] == pytest.approx(law.update_state(0.04, 0.0), rel=1e-14)
    assert pset[e] == pytest.approx(0.02, rel=1e-12)


def test_after_settle_elements_act_from_t0_only():
    nodes = (Node("a", 10.0), Node("b", 1.0))
    elements = (
        Element("support", "base", "a", SpringDamper(LinearSpring(1.0e4), 10.0)),
        Element("link", "a", "b", SpringDamper(LinearSpring(1.0e4), 10.0)),
        Element("late", "base", "b", SpringDamper(LinearSpring(1.0e3), 100.0), after_settle=True),
    )
    packed = pack_model(Model("late", nodes, elements))
    args = (packed.tx, packed.ty)
    # 1e3 * 0.01 + 100 * 0.1 = 20 N once it acts
    assert kernel.element_force(0.01, 0.1, 0.0, -0.5, packed.ei[2], packed.ep[2], *args) == 0.0
    assert kernel.element_force(0.01, 0.1, 0.0, -1e-9, packed.ei[2], packed.ep[2], *args) == 0.0
    assert kernel.element_force(0.01, 0.1, 0.0, 0.0, packed.ei[2], packed.ep[2], *args) == pytest.approx(20.0)
    # an ordinary element acts during settling (t < 0): 1e4 * 0.01 + 10 * 0.1 = 101 N
    assert kernel.element_force(0.01, 0.1, 0.0, -2.0, packed.ei[1], packed.ep[1], *args) == pytest.approx(101.0)


# --------------------------------------------------------------------------- belt end to end


def test_belt_slack_end_to_end():
    slack = 0.01
    model = sbhm.load_model("boileau-rakheja-1998", seat=True, belt=sbhm.Belt(slack=slack))
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=5.0), duration=0.25)
    belt = res.element("lap_belt")
    rel = res.node("pelvis") - res.node("seat")
    rise = rel - rel[0]  # rise of the pelvis over the seat since the seated state at t = 0
    assert res.time[0] == 0.0
    assert np.all(belt <= 0.0)  # a strap only pulls
    slackside = rise < slack - 1e-9
    assert slackside.sum() > 10
    assert np.all(belt[slackside] == 0.0)
    # the upthrow does lift the pelvis past the slack and the belt then pulls hard
    assert rise.max() > 2 * slack
    assert belt.min() < -1000.0
    # where the pelvis is well past the slack and still rising, the belt is in tension:
    # -F >= k * (rise - slack) with k = 1e5 N/m (damper adds tension while lengthening)
    vrel = res.node("pelvis", "v") - res.node("seat", "v")
    taut = (rise > slack + 1e-3) & (vrel > 0)
    assert taut.sum() > 10
    assert np.all(-belt[taut] >= 1.0e5 * (rise[taut] - slack) * (1 - 1e-6))


def test_kernel_cache_is_dropped_when_any_kernel_source_changes(tmp_path):
    # numba watches each function's own file; the kernel package drops its whole cache
    # when any of its sources changes, so an inlined helper is never stale
    from sbhm.solvers.kernel import _invalidate_stale_cache

    a, b = tmp_path / "laws.py", tmp_path / "fixed.py"
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    cache = tmp_path / "__pycache__"
    _invalidate_stale_cache(tmp_path, [a, b])  # first call: writes the stamp
    (cache / "fixed.run_euler-1.py311.nbi").write_text("index")
    (cache / "fixed.run_euler-1.py311.1.nbc").write_text("code")
    _invalidate_stale_cache(tmp_path, [a, b])  # nothing changed: the cache stays
    assert len(list(cache.glob("*.nb?"))) == 2
    a.write_text("x = 3\n")  # another module than the cached function's
    _invalidate_stale_cache(tmp_path, [a, b])
    assert list(cache.glob("*.nb?")) == []
