"""Model validation, graphs, dict/JSON round trips and ``load_model`` (docs/physics.md §1–3, docs/models.md)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sbhm
from sbhm import (
    BASE,
    Contact,
    CrushAbsorber,
    Element,
    InputError,
    LinearSpring,
    Model,
    Node,
    Section,
    SpringDamper,
    Strap,
    TabulatedForce,
)


def _sd(k: float = 1.0e4, c: float = 10.0) -> SpringDamper:
    return SpringDamper(LinearSpring(k), c)


def _chain(**changes) -> dict:
    """Arguments of a valid 2-node chain base -> a -> b, with changes."""
    args = dict(
        name="chain",
        nodes=(Node("a", 10.0), Node("b", 5.0)),
        elements=(Element("ea", BASE, "a", _sd()), Element("eb", "a", "b", _sd())),
        sections=(Section("sa", ("ea",)), Section("sb", ("eb",))),
    )
    args.update(changes)
    return args


def test_valid_chain():
    m = Model(**_chain())
    assert m.node_names == ("base", "a", "b")
    assert m.dof == 2
    assert m.total_mass == pytest.approx(15.0)
    assert m.element("eb").lower == "a"
    with pytest.raises(InputError, match="nope"):
        m.element("nope")
    with pytest.raises(InputError, match="nope"):
        m.node("nope")


@pytest.mark.parametrize("mass", [0.0, -1.0, math.nan, math.inf, "12", None])
def test_bad_mass(mass):
    with pytest.raises(InputError, match="'b'.*mass"):
        Model(**_chain(nodes=(Node("a", 10.0), Node("b", mass))))


def test_unknown_node_in_element():
    els = (Element("ea", BASE, "a", _sd()), Element("eb", "a", "c", _sd()))
    with pytest.raises(InputError, match="'eb'.*unknown node 'c'"):
        Model(**_chain(elements=els, sections=()))


def test_element_joining_a_node_to_itself():
    els = (Element("ea", BASE, "a", _sd()), Element("eb", "a", "b", _sd()), Element("loop", "b", "b", _sd()))
    with pytest.raises(InputError, match="'loop'"):
        Model(**_chain(elements=els))


def test_unknown_element_in_section():
    with pytest.raises(InputError, match="'lumbar'.*unknown element 'spine'"):
        Model(**_chain(sections=(Section("lumbar", ("ea", "spine")),)))
    with pytest.raises(InputError, match="no elements"):
        Model(**_chain(sections=(Section("empty", ()),)))


def test_node_without_path_to_base():
    # c and d are joined to each other only
    nodes = (Node("a", 10.0), Node("b", 5.0), Node("c", 1.0), Node("d", 1.0))
    els = (Element("ea", BASE, "a", _sd()), Element("eb", "a", "b", _sd()), Element("cd", "c", "d", _sd()))
    with pytest.raises(InputError, match="'c'.*no path"):
        Model(**_chain(nodes=nodes, elements=els, sections=()))
    # a node with no element at all
    with pytest.raises(InputError, match="'b'.*no path"):
        Model(**_chain(elements=(Element("ea", BASE, "a", _sd()),), sections=()))
    # joined only through an element that acts after settling: unsupported at rest
    els = (Element("ea", BASE, "a", _sd()), Element("eb", "a", "b", _sd(), after_settle=True))
    with pytest.raises(InputError, match="'b'.*no path"):
        Model(**_chain(elements=els, sections=()))


def test_duplicate_names():
    with pytest.raises(InputError, match="duplicate node name 'a'"):
        Model(**_chain(nodes=(Node("a", 10.0), Node("a", 5.0))))
    els = (Element("ea", BASE, "a", _sd()), Element("ea", "a", "b", _sd()))
    with pytest.raises(InputError, match="duplicate element name 'ea'"):
        Model(**_chain(elements=els, sections=()))
    with pytest.raises(InputError, match="duplicate section name 's'"):
        Model(**_chain(sections=(Section("s", ("ea",)), Section("s", ("eb",)))))


def test_base_is_reserved():
    nodes = (Node("base", 10.0), Node("b", 5.0))
    els = (Element("eb", BASE, "b", _sd()),)
    with pytest.raises(InputError, match="'base'.*reserved"):
        Model(**_chain(nodes=nodes, elements=els, sections=()))


def test_no_free_nodes():
    with pytest.raises(InputError, match="no free nodes"):
        Model("empty", (), ())


def test_graph_with_bypass_is_accepted():
    # Wan-Schimmels-like: base -> p -> l -> u, plus the bypass p -> u, and two elements
    # in parallel between the same nodes
    nodes = (Node("p", 36.0), Node("l", 5.5), Node("u", 15.0))
    els = (
        Element("buttock", BASE, "p", _sd()),
        Element("lower", "p", "l", _sd()),
        Element("upper", "l", "u", _sd()),
        Element("spine", "p", "u", _sd()),
        Element("stop", BASE, "p", Contact(LinearSpring(1e6), 0.0, gap=0.05)),
    )
    m = Model("bypass", nodes, els, (Section("lumbar", ("lower", "spine")),))
    assert m.dof == 3 and len(m.elements) == 5
    ws = sbhm.load_model("wan-schimmels-1995")
    assert {(e.lower, e.upper) for e in ws.elements} >= {("pelvis", "upper_torso"), ("pelvis", "lower_torso")}
    assert dict((s.name, s.elements) for s in ws.sections)["lumbar"] == ("lower_torso", "spine")
    # at rest the lumbar cut (lower_torso + the spine bypass, both leaving the pelvis
    # upward) carries the whole weight above the pelvis, whatever the split between them
    eq = sbhm.static_equilibrium(ws)
    u = dict(zip(ws.node_names, eq.u))
    lumbar = sum(ws.element(n).force(u[ws.element(n).lower] - u[ws.element(n).upper], 0.0) for n in ("lower_torso", "spine"))
    # weight above the lumbar cut: (5.5 + 15 + 4.17) kg * g = 241.93 N
    assert lumbar == pytest.approx((5.5 + 15.0 + 4.17) * 9.80665, rel=1e-9)


# --------------------------------------------------------------------------- round trips

BUILT_INS = ["boileau-rakheja-1998", "wan-schimmels-1995", "sbhm"]


@pytest.mark.parametrize("name", BUILT_INS)
def test_dict_round_trip(name):
    m = sbhm.load_model(name)
    d = m.to_dict()
    back = Model.from_dict(d)
    assert back.to_dict() == d
    assert back == m
    assert d["name"] == name and d["dof"] == m.dof


@pytest.mark.parametrize("name", BUILT_INS)
def test_json_round_trip(tmp_path, name):
    m = sbhm.load_model(name)
    path = tmp_path / f"{name}.json"
    m.save(path)
    back = Model.load(path)
    assert back.to_dict() == m.to_dict()
    assert back == m
    json.loads(path.read_text())  # plain JSON


def test_round_trip_with_attachments_and_all_laws(tmp_path):
    m = sbhm.load_model("boileau-rakheja-1998", seat=True, headroom=0.05, belt=sbhm.Belt(slack=0.01))
    m = m.with_element(Element("absorber", BASE, "seat", CrushAbsorber(1e5, 2e3, 0.1, 1e7, 5.0)))
    m = m.with_element(Element("stop", BASE, "seat", Contact(TabulatedForce((0.0, 0.01), (0.0, 100.0)), 1.0, 0.02)))
    path = tmp_path / "m.json"
    m.save(path)
    back = sbhm.load_model(path)
    assert back == m
    assert back.element("lap_belt").after_settle and back.element("head_roof").after_settle
    assert isinstance(back.element("lap_belt").law, Strap)
    assert back.element("head_roof").lower == "head" and back.element("head_roof").upper == BASE


def test_from_dict_and_load_errors(tmp_path):
    d = sbhm.load_model("boileau-rakheja-1998").to_dict()
    bad = dict(d)
    del bad["nodes"]
    with pytest.raises(InputError, match="nodes"):
        Model.from_dict(bad)
    bad = json.loads(json.dumps(d))
    bad["elements"][0]["type"] = "rubber"
    with pytest.raises(InputError, match="rubber"):
        Model.from_dict(bad)
    bad = json.loads(json.dumps(d))
    del bad["elements"][1]["upper"]
    with pytest.raises(InputError, match="upper"):
        Model.from_dict(bad)
    bad = json.loads(json.dumps(d))
    bad["nodes"][0]["mass"] = -3.0
    with pytest.raises(InputError, match="mass"):
        Model.from_dict(bad)
    with pytest.raises(InputError, match="does not exist"):
        Model.load(tmp_path / "none.json")
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        Model.load(broken)
    with pytest.raises(InputError, match="does not exist"):
        sbhm.load_model(tmp_path / "none.json")


# --------------------------------------------------------------------------- load_model


def test_load_model_unknown_names_the_choices():
    with pytest.raises(InputError) as info:
        sbhm.load_model("nope")
    message = str(info.value)
    assert "'nope'" in message
    for name in BUILT_INS:
        assert name in message


def test_load_model_saved_path(tmp_path):
    m = sbhm.load_model("wan-schimmels-1995", seat=True)
    path = tmp_path / "ws_seat.json"
    m.save(path)
    assert sbhm.load_model(path) == m
    assert sbhm.load_model(str(path)) == m
    # a file without the .json suffix is read too
    other = tmp_path / "model.txt"
    other.write_text(path.read_text())
    assert sbhm.load_model(other) == m


def test_load_model_sbhm_refuses_no_seat():
    with pytest.raises(InputError, match="seat"):
        sbhm.load_model("sbhm", seat=False)
    m = sbhm.load_model("sbhm", seat=sbhm.Seat(mass=20.0))
    assert m.node("seat").mass == 20.0


def test_load_model_seat_option():
    plain = sbhm.load_model("boileau-rakheja-1998")
    seated = sbhm.load_model("boileau-rakheja-1998", seat=True)
    assert plain.element("buttock").lower == BASE
    assert seated.element("buttock").lower == "seat"
    assert seated.node("seat").mass == 12.0  # project default seat mass [kg]
    sb = seated.element("seat_base").law
    assert (sb.spring.k, sb.damping) == (1.0e6, 2000.0)  # project defaults
    assert seated.dof == plain.dof + 1
    # published Boileau-Rakheja masses [kg]: 12.78 + 8.62 + 28.49 + 5.31 = 55.2
    assert plain.total_mass == pytest.approx(55.2, rel=1e-12)
    np.testing.assert_allclose(
        [plain.element(n).law.spring.k for n in ("buttock", "lumbar", "thoracic", "cervical")],
        [90_000.0, 162_800.0, 183_000.0, 310_000.0],
    )


def test_load_model_second_seat_is_input_error(tmp_path):
    path = tmp_path / "seated.json"
    sbhm.load_model("boileau-rakheja-1998", seat=True).save(path)
    with pytest.raises(InputError, match="seat"):
        sbhm.load_model(path, seat=True)


def test_after_settle_and_seat_flags_must_be_booleans(tmp_path):
    data = sbhm.load_model("boileau-rakheja-1998").to_dict()
    data["elements"][0]["after_settle"] = "no"
    with pytest.raises(InputError, match="after_settle must be true or false"):
        Model.from_dict(data)
    with pytest.raises(InputError, match="seat must be"):
        sbhm.load_model("boileau-rakheja-1998", seat=1)
    with pytest.raises(InputError, match="belt must be"):
        sbhm.load_model("boileau-rakheja-1998", belt="yes")
