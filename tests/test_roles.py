"""Model roles: criteria, attachments and frequency responses read the roles, not names."""

from __future__ import annotations

import pytest

import sbhm
from sbhm.elements import LinearSpring, SpringDamper


def _two_mass(roles: sbhm.Roles = sbhm.Roles()) -> sbhm.Model:
    """Body and skull under other names than the built-ins use."""
    law = SpringDamper(LinearSpring(8e4), 1500.0)
    return sbhm.Model(
        "renamed",
        (sbhm.Node("trunk", 40.0), sbhm.Node("skull", 5.0)),
        (sbhm.Element("cushion", sbhm.BASE, "trunk", law), sbhm.Element("neck", "trunk", "skull", law)),
        (sbhm.Section("low_back", ("cushion",)), sbhm.Section("upper_neck", ("neck",))),
        roles=roles,
    )


ROLES = sbhm.Roles(seat=sbhm.BASE, head="skull", pelvis="trunk", lumbar="low_back", neck="upper_neck")


def test_builtin_models_name_every_role() -> None:
    for name in sbhm.MODEL_NAMES:
        roles = sbhm.load_model(name).roles
        assert (roles.head, roles.pelvis, roles.lumbar, roles.neck) == ("head", "pelvis", "lumbar", "cervical")
    assert sbhm.load_model("sbhm").roles.seat == "seat"
    assert sbhm.load_model("boileau-rakheja-1998").roles.seat == sbhm.BASE
    assert sbhm.load_model("boileau-rakheja-1998", seat=True).roles.seat == "seat"


def test_model_without_roles_is_assessed_with_notes_not_silence() -> None:
    res = sbhm.simulate(_two_mass(), sbhm.upthrow(5.0), duration=0.2)
    a = sbhm.assess(res)
    assert set(a.criteria) == {"dri"}
    text = " ".join(a.notes)
    for missing in ("hic15", "lumbar_compression", "neck_tension", "roles.head", "roles.lumbar", "roles.neck",
                    "roles.seat"):
        assert missing in text


def test_roles_route_the_criteria_to_the_named_channels() -> None:
    model = _two_mass(ROLES)
    res = sbhm.simulate(model, sbhm.upthrow(5.0), duration=0.2)
    a = sbhm.assess(res, filter=False)
    assert {"dri", "hic15", "hic36", "lumbar_compression", "neck_tension", "neck_compression"} <= set(a.criteria)
    assert a.criteria["lumbar_compression"].value == pytest.approx(max(0.0, res.section("low_back").max()))
    assert a.criteria["neck_compression"].value == pytest.approx(max(0.0, res.section("upper_neck").max()))
    assert not any("roles." in n for n in a.notes)


def test_attachments_and_transmissibility_follow_the_roles() -> None:
    model = _two_mass(ROLES)
    from sbhm.library.attachments import Belt, Roof, with_belt, with_roof

    roofed = with_roof(model, Roof(0.03))
    assert roofed.element("head_roof").lower == "skull"
    belted = with_belt(model, Belt())
    assert (belted.element("lap_belt").lower, belted.element("lap_belt").upper) == (sbhm.BASE, "trunk")
    assert sbhm.transmissibility(model, [1.0]).node == "skull"
    with pytest.raises(sbhm.InputError, match=r"roles\.head"):
        with_roof(_two_mass(), Roof(0.03))
    with pytest.raises(sbhm.InputError, match=r"roles\.pelvis"):
        with_belt(_two_mass(), Belt())
    with pytest.raises(sbhm.InputError, match=r"roles\.head"):
        sbhm.transmissibility(_two_mass(), [1.0])


def test_roles_are_validated_and_round_trip_through_json(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sbhm.InputError, match=r"roles\.head names the unknown node 'head'"):
        _two_mass(sbhm.Roles(head="head"))
    with pytest.raises(sbhm.InputError, match=r"roles\.lumbar names the unknown section 'lumbar'"):
        _two_mass(sbhm.Roles(lumbar="lumbar"))
    data = _two_mass(ROLES).to_dict()
    assert data["roles"] == {"seat": "base", "head": "skull", "pelvis": "trunk", "lumbar": "low_back", "neck": "upper_neck"}
    path = tmp_path / "m.json"
    _two_mass(ROLES).save(path)
    assert sbhm.load_model(path).roles == ROLES
    data["roles"] = {"skull": "head"}
    with pytest.raises(sbhm.InputError, match=r"roles\.skull: unknown role"):
        sbhm.Model.from_dict(data)
