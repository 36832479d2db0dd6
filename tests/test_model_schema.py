"""The model file format published as a JSON Schema (docs/model.schema.json).

Every model sbhm writes (``Model.to_dict()``, ``Model.save``, a calibrated model with its
provenance) validates against the schema, and hand-made documents that break the format
(a missing field, a negative mass, an unknown law) are refused by it. The schema describes
the *strict* format, and ``Model.from_dict`` refuses every document the schema refuses
(issue 11: a missing damping, gap or slack, a negative stiffness knot, unknown or misspelt
keys, empty names, a repeated section member and a numeric element name were read before).
"""

from __future__ import annotations

import copy
import itertools
import json
from pathlib import Path
from typing import Any, Callable

import pytest
from jsonschema import Draft202012Validator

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
    TabulatedStiffness,
)

SCHEMA_PATH = Path(__file__).resolve().parents[1] / "docs" / "model.schema.json"

Doc = Any  # a JSON document: usually a dict, a list for the top-level-list case


@pytest.fixture(scope="module")
def validator() -> Draft202012Validator:
    schema = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    Draft202012Validator.check_schema(schema)  # the schema itself is valid draft 2020-12
    return Draft202012Validator(schema)


def messages(validator: Draft202012Validator, doc: Doc) -> list[str]:
    """Schema violations of ``doc``, each prefixed by its JSON path."""
    return [f"{e.json_path}: {e.message}" for e in validator.iter_errors(doc)]


# --------------------------------------------------------------------------- valid documents

#: every attachment option that exists for each built-in model: (seat, headroom [m], belt)
_LITERATURE = ("boileau-rakheja-1998", "wan-schimmels-1995")
BUILT_IN = [
    (name, seat, headroom, belt)
    for name in _LITERATURE
    for seat, headroom, belt in itertools.product((None, True), (None, 0.05), (False, True))
] + [
    (name, seat, headroom, belt)
    for name in ("sbhm", "sbhm-yoganandan-2021")
    for seat, headroom, belt in itertools.product((None, sbhm.Seat(15.0, 8.0e5, 1_500.0)), (None, 0.0), (False, True))
]


def test_the_built_in_variants_cover_every_model() -> None:
    assert {name for name, *_ in BUILT_IN} == set(sbhm.MODEL_NAMES)


@pytest.mark.parametrize(("name", "seat", "headroom", "belt"), BUILT_IN)
def test_built_in_models_validate(
    validator: Draft202012Validator, tmp_path: Path, name: str, seat: Any, headroom: float | None, belt: bool
) -> None:
    model = sbhm.load_model(name, seat=seat, headroom=headroom, belt=belt)
    assert messages(validator, model.to_dict()) == []
    # and the file exactly as Model.save writes it (what load_model reads back)
    path = tmp_path / "model.json"
    model.save(path)
    assert messages(validator, json.loads(path.read_text())) == []


def every_law_model() -> Model:
    """A user's model with every element law and spring law, and an attachment."""
    return Model(
        name="every-law",
        nodes=(Node("seat", 10.0), Node("pelvis", 20.0), Node("head", 5.0)),
        elements=(
            Element("mount", BASE, "seat", CrushAbsorber(1.0e6, 5.0e3, 0.05, 1.0e7, 100.0)),
            Element("cushion", "seat", "pelvis", Contact(TabulatedForce((0.0, 0.01, 0.05), (0.0, 500.0, 5.0e3)), 300.0, -0.001)),
            Element("neck", "pelvis", "head", SpringDamper(TabulatedStiffness((-0.01, 0.0, 0.01), (1.0e5, 1.0e5, 2.0e5)), 50.0)),
            Element("belt", "seat", "pelvis", Strap(LinearSpring(1.0e5), 500.0, -0.002), after_settle=True),
            Element("roof", "head", BASE, Contact(LinearSpring(2.0e6), 500.0, 0.03), after_settle=True),
        ),
        sections=(Section("lumbar", ("cushion", "belt")), Section("cervical", ("neck",))),
        description="all laws",
        citation="none",
    )


def test_every_law_validates_and_round_trips(validator: Draft202012Validator) -> None:
    data = every_law_model().to_dict()
    assert messages(validator, data) == []
    assert {e["type"] for e in data["elements"]} == {"spring_damper", "contact", "strap", "crush_absorber"}
    springs = {e["spring"]["law"] for e in data["elements"] if "spring" in e}
    assert springs == {"linear", "force_table", "stiffness_table"}
    assert Model.from_dict(data).to_dict() == data


def test_minimal_document_validates(validator: Draft202012Validator) -> None:
    """Only the required fields: no description, citation, dof, sections or after_settle."""
    doc = {
        "name": "one-mass",
        "nodes": [{"name": "m", "mass": 1.0}],
        "elements": [{"name": "e", "lower": "base", "upper": "m", "type": "spring_damper",
                      "spring": {"law": "linear", "k": 1.0e4}, "damping": 0.0}],
    }
    assert messages(validator, doc) == []
    assert Model.from_dict(doc).to_dict()["elements"] == doc["elements"]


@pytest.fixture(scope="module")
def fitted_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A calibrated model as ``Calibration.save`` writes it (a tiny fit: one case, one
    element, a 50 ms window, at most 5 evaluations; the schema only needs its form)."""
    from sbhm.calibration import fit, reference_from_result

    model = sbhm.load_model("sbhm")
    solver: dict[str, Any] = {"solver": "rk4", "dt": 1e-4}
    run = sbhm.simulate(model, sbhm.upthrow(5.0), duration=0.05, output_dt=1e-4, **solver)
    case = reference_from_result(run, sbhm.upthrow(5.0), ["lumbar"], name="v5")
    cal = fit(model, [case], elements=["lumbar"], max_evaluations=5, **solver)
    return cal.save(tmp_path_factory.mktemp("fit") / "fitted.json")


def test_calibrated_model_with_provenance_validates(validator: Draft202012Validator, fitted_file: Path) -> None:
    data = json.loads(fitted_file.read_text())
    assert "provenance" in data
    assert messages(validator, data) == []
    sbhm.load_model(str(fitted_file))  # and the loader reads it


def test_provenance_needs_its_record_fields(validator: Draft202012Validator, fitted_file: Path) -> None:
    data = json.loads(fitted_file.read_text())
    del data["provenance"]["sbhm_version"]
    assert any("sbhm_version" in m for m in messages(validator, data))


# --------------------------------------------------------------------------- invalid documents


def _br() -> dict[str, Any]:
    return sbhm.load_model("boileau-rakheja-1998").to_dict()


def _sbhm() -> dict[str, Any]:
    return sbhm.load_model("sbhm", headroom=0.05, belt=True).to_dict()


def _absorber() -> dict[str, Any]:
    return every_law_model().to_dict()


def _element(doc: dict[str, Any], name: str) -> dict[str, Any]:
    return next(e for e in doc["elements"] if e["name"] == name)


def _mutate(make: Callable[[], dict[str, Any]], change: Callable[[dict[str, Any]], Any]) -> Callable[[], Doc]:
    """A builder of ``make()`` changed in place by ``change`` (its return value is ignored)."""

    def build() -> Doc:
        doc = copy.deepcopy(make())
        change(doc)
        return doc

    return build


def _set(path: tuple[Any, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    def change(doc: dict[str, Any]) -> None:
        target: Any = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return change


def _drop(path: tuple[Any, ...]) -> Callable[[dict[str, Any]], None]:
    def change(doc: dict[str, Any]) -> None:
        target: Any = doc
        for key in path[:-1]:
            target = target[key]
        del target[path[-1]]

    return change


#: an expected violation: (JSON path of the offending value or object, the schema keyword
#: that refuses it, the field name its message must quote or None); keyword and path are
#: stable across jsonschema versions, unlike the wording of the messages
Expect = tuple[str, str, str | None]

#: refused by the schema and by Model.from_dict (InputError) today: id -> (document, expected)
REFUSED_BY_BOTH: dict[str, tuple[Callable[[], Doc], Expect]] = {
    "missing node mass": (_mutate(_br, _drop(("nodes", 0, "mass"))), ("$.nodes[0]", "required", "mass")),
    "missing elements": (_mutate(_br, _drop(("elements",))), ("$", "required", "elements")),
    "missing model name": (_mutate(_br, _drop(("name",))), ("$", "required", "name")),
    "missing element lower": (_mutate(_br, _drop(("elements", 1, "lower"))), ("$.elements[1]", "required", "lower")),
    "missing spring k": (_mutate(_br, _drop(("elements", 0, "spring", "k"))), ("$.elements[0].spring", "required", "k")),
    "missing table stiffness": (
        _mutate(_sbhm, _drop(("elements", 2, "spring", "stiffness"))), ("$.elements[2].spring", "required", "stiffness")
    ),
    "missing absorber stroke": (
        _mutate(_absorber, lambda d: _element(d, "mount").pop("stroke")), ("$.elements[0]", "required", "stroke")
    ),
    "negative mass": (_mutate(_br, _set(("nodes", 2, "mass"), -28.49)), ("$.nodes[2].mass", "exclusiveMinimum", None)),
    "zero mass": (_mutate(_br, _set(("nodes", 0, "mass"), 0)), ("$.nodes[0].mass", "exclusiveMinimum", None)),
    "mass as text": (_mutate(_br, _set(("nodes", 0, "mass"), "12.78")), ("$.nodes[0].mass", "type", None)),
    "mass as boolean": (_mutate(_br, _set(("nodes", 0, "mass"), True)), ("$.nodes[0].mass", "type", None)),
    "unknown element type": (_mutate(_br, _set(("elements", 0, "type"), "bungee")), ("$.elements[0].type", "enum", "bungee")),
    "unknown spring law": (
        _mutate(_br, _set(("elements", 0, "spring", "law"), "cubic")), ("$.elements[0].spring.law", "enum", "cubic")
    ),
    "negative linear k": (_mutate(_br, _set(("elements", 3, "spring", "k"), -1.0)), ("$.elements[3].spring.k", "minimum", None)),
    "negative damping": (_mutate(_br, _set(("elements", 1, "damping"), -5.0)), ("$.elements[1].damping", "minimum", None)),
    "one-point table": (
        _mutate(_sbhm, lambda d: d["elements"][2]["spring"].update(deflection=[0.0], stiffness=[1.0e5])),
        ("$.elements[2].spring.deflection", "minItems", None),
    ),
    "zero absorber stiffness": (
        _mutate(_absorber, lambda d: _element(d, "mount").update(stiffness=0.0)), ("$.elements[0].stiffness", "exclusiveMinimum", None)
    ),
    "zero crush force": (
        _mutate(_absorber, lambda d: _element(d, "mount").update(crush_force=0.0)),
        ("$.elements[0].crush_force", "exclusiveMinimum", None),
    ),
    "negative stroke": (
        _mutate(_absorber, lambda d: _element(d, "mount").update(stroke=-0.01)), ("$.elements[0].stroke", "minimum", None)
    ),
    "node named base": (_mutate(_br, _set(("nodes", 0, "name"), "base")), ("$.nodes[0].name", "not", "base")),
    "after_settle as text": (
        _mutate(_sbhm, lambda d: _element(d, "head_roof").update(after_settle="yes")), ("$.elements[5].after_settle", "type", None)
    ),
    "empty section": (_mutate(_br, _set(("sections", "lumbar"), [])), ("$.sections.lumbar", "minItems", None)),
    "no nodes": (_mutate(_br, _set(("nodes",), [])), ("$.nodes", "minItems", None)),
    "top-level list": (lambda: [_br()], ("$", "type", None)),
}

#: refused by the strict schema, and by Model.from_dict since issue 11 (before, a missing
#: damping, gap or slack silently became 0; a negative stiffness knot, unknown keys (a
#: misspelt field was ignored), empty names, a repeated section member and a numeric
#: element name were accepted as they were)
STRICTER_THAN_LOADER: dict[str, tuple[Callable[[], Doc], Expect]] = {
    "missing damping": (_mutate(_br, _drop(("elements", 0, "damping"))), ("$.elements[0]", "required", "damping")),
    "missing absorber damping": (
        _mutate(_absorber, lambda d: _element(d, "mount").pop("damping")), ("$.elements[0]", "required", "damping")
    ),
    "missing contact gap": (_mutate(_sbhm, lambda d: _element(d, "buttock").pop("gap")), ("$.elements[1]", "required", "gap")),
    "missing strap slack": (
        _mutate(_sbhm, lambda d: _element(d, "lap_belt").pop("slack")), ("$.elements[6]", "required", "slack")
    ),
    "negative stiffness knot": (
        _mutate(_sbhm, _set(("elements", 2, "spring", "stiffness", 3), -2.0e5)), ("$.elements[2].spring.stiffness[3]", "minimum", None)
    ),
    "misspelt field": (
        _mutate(_br, lambda d: d["elements"][0].update(dampng=d["elements"][0].pop("damping"))), ("$.elements[0]", "enum", "dampng")
    ),
    "unknown top-level key": (_mutate(_br, _set(("units",), "SI")), ("$", "additionalProperties", "units")),
    "unknown spring key": (_mutate(_br, _set(("elements", 0, "spring", "k2"), 1.0)), ("$.elements[0].spring", "enum", "k2")),
    "empty model name": (_mutate(_br, _set(("name",), "")), ("$.name", "minLength", None)),
    "empty node name": (
        _mutate(_br, lambda d: (d["nodes"][3].update(name=""), d["elements"][3].update(upper=""))), ("$.nodes[3].name", "minLength", None)
    ),
    "repeated section member": (
        _mutate(_br, _set(("sections", "lumbar"), ["lumbar", "lumbar"])), ("$.sections.lumbar", "uniqueItems", None)
    ),
    "numeric element name": (
        _mutate(_br, lambda d: (d["elements"][0].update(name=7), d.pop("sections"))), ("$.elements[0].name", "type", None)
    ),
}


def assert_refused(validator: Draft202012Validator, doc: Doc, expected: Expect) -> None:
    """``doc`` is invalid, and one violation is the expected one (path, keyword, field)."""
    path, keyword, field = expected
    found = list(validator.iter_errors(doc))
    assert found, "the schema accepted the document"
    assert any(
        e.json_path == path and e.validator == keyword and (field is None or repr(field) in e.message) for e in found
    ), [(e.json_path, e.validator, e.message) for e in found]


@pytest.mark.parametrize("case", list(REFUSED_BY_BOTH))
def test_schema_and_loader_refuse(validator: Draft202012Validator, case: str) -> None:
    build, expected = REFUSED_BY_BOTH[case]
    assert_refused(validator, build(), expected)
    with pytest.raises(InputError):
        Model.from_dict(build())


@pytest.mark.parametrize("case", list(STRICTER_THAN_LOADER))
def test_schema_and_strict_loader_refuse_what_the_strict_format_forbids(validator: Draft202012Validator, case: str) -> None:
    build, expected = STRICTER_THAN_LOADER[case]
    assert_refused(validator, build(), expected)
    with pytest.raises(InputError):
        Model.from_dict(build())


@pytest.mark.parametrize(
    "case, message",
    [
        ("missing damping", r"^elements\[0\]\.law\.damping is missing: give the damping c \[N s/m\]$"),
        ("negative stiffness knot", r"^elements\[2\]\.law\.spring\.stiffness\[3\] must be >= 0, got -200000$"),
        ("misspelt field", r"^elements\[0\]\.dampng: unknown field of a spring_damper element"),
        ("unknown spring key", r"^elements\[0\]\.law\.spring\.k2: unknown field of a linear spring"),
        ("top-level list", r"^a model file must hold one JSON object"),
        ("missing contact gap", r"^elements\[1\]\.law\.gap is missing"),
    ],
)
def test_loader_messages_name_the_field_path(case: str, message: str) -> None:
    cases = {**REFUSED_BY_BOTH, **STRICTER_THAN_LOADER}
    with pytest.raises(InputError, match=message):
        Model.from_dict(cases[case][0]())


def test_mutations_change_only_what_they_name(validator: Draft202012Validator) -> None:
    """The documents the cases start from are valid, so each refusal is the named change."""
    for make in (_br, _sbhm, _absorber):
        assert messages(validator, make()) == []
