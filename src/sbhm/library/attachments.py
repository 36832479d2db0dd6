"""Attachments placed relative to the seated equilibrium: the cab roof over the head,
and a lap belt from the seat to the pelvis. Default stiffnesses are **the project's
assumptions** (the paper gives none)."""

from __future__ import annotations

from dataclasses import dataclass

from sbhm._checks import finite
from sbhm.elements import Contact, Element, LinearSpring, Strap
from sbhm.errors import InputError
from sbhm.model import BASE, Model, Section
from sbhm.solvers.static import Equilibrium, static_equilibrium


@dataclass(frozen=True)
class Roof:
    """Head-to-roof contact: ``headroom`` [m] between the top of the head and the roof at
    the seated equilibrium; contact stiffness [N/m] and damping [N s/m] (project defaults:
    2.0e6 N/m, 500 N s/m, a padded roof on the skull)."""

    headroom: float
    stiffness: float = 2.0e6
    damping: float = 500.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "headroom", finite("headroom [m]", self.headroom, minimum=0.0))
        object.__setattr__(self, "stiffness", finite("roof stiffness [N/m]", self.stiffness, minimum=0.0, strict=True))
        object.__setattr__(self, "damping", finite("roof damping [N s/m]", self.damping, minimum=0.0))


@dataclass(frozen=True)
class Belt:
    """Lap belt (tension-only strap) from the seat (or base) to the pelvis: stiffness [N/m],
    damping [N s/m], and slack [m] the pelvis may rise above its seated position before the
    belt pulls (project defaults: 1.0e5 N/m, 500 N s/m, 0 m: snug)."""

    stiffness: float = 1.0e5
    damping: float = 500.0
    slack: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", finite("belt stiffness [N/m]", self.stiffness, minimum=0.0, strict=True))
        object.__setattr__(self, "damping", finite("belt damping [N s/m]", self.damping, minimum=0.0))
        object.__setattr__(self, "slack", finite("belt slack [m]", self.slack, minimum=0.0))


def with_roof(model: Model, roof: Roof, equilibrium: Equilibrium | None = None) -> Model:
    """Add the contact ``head_roof`` (lower: the head node, ``roles.head``; upper ``base``:
    the roof moves with the cab) that closes when the head rises ``roof.headroom`` above
    its seated equilibrium, and the section ``head_roof``. It acts from ``t = 0`` (after
    settling). ``equilibrium`` is the model's static state when the caller has it."""
    head = model.roles.head
    if head is None:
        raise InputError(f"model {model.name!r} names no head node (roles.head) for a roof contact")
    eq = equilibrium or static_equilibrium(model)
    u_head = eq.u[model.node_names.index(head)]
    contact = Contact(LinearSpring(roof.stiffness), roof.damping, gap=u_head + roof.headroom)
    return model.replace(
        elements=model.elements + (Element("head_roof", head, BASE, contact, after_settle=True),),
        sections=model.sections + (Section("head_roof", ("head_roof",)),),
        description=model.description + f", roof {roof.headroom * 1000:g} mm above the head",
    )


def with_belt(model: Model, belt: Belt, equilibrium: Equilibrium | None = None) -> Model:
    """Add the strap ``lap_belt`` (lower: the seat surface ``roles.seat``, or the base;
    upper: the pelvis, ``roles.pelvis``), snug at the seated equilibrium plus
    ``belt.slack``; it acts from ``t = 0`` (after settling). ``equilibrium`` is the
    model's static state when the caller has it (elements placed after settling do not
    change it)."""
    pelvis = model.roles.pelvis
    if pelvis is None:
        raise InputError(f"model {model.name!r} names no pelvis node (roles.pelvis) for a lap belt")
    anchor = model.roles.seat or BASE
    eq = equilibrium or static_equilibrium(model)
    names = model.node_names
    delta_eq = eq.u[names.index(anchor)] - eq.u[names.index(pelvis)]
    strap = Strap(LinearSpring(belt.stiffness), belt.damping, slack=belt.slack - delta_eq)
    return model.replace(
        elements=model.elements + (Element("lap_belt", anchor, pelvis, strap, after_settle=True),),
        description=model.description + ", lap belt",
    )
