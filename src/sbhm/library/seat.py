"""The operator's seat DOF under a literature model (docs/models.md, "Seat DOF").

The paper adds "the operator's seat, along with the stiffness and damping of its base"
but gives no values: the defaults here are **the project's assumptions**.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from sbhm._checks import finite
from sbhm.elements import Element, LinearSpring, SpringDamper
from sbhm.errors import InputError
from sbhm.model import BASE, Model, Node, Section


@dataclass(frozen=True)
class Seat:
    """Seat mass [kg] on a linear seat base (mount) of stiffness [N/m] and damping [N s/m].

    Defaults are the project's own assumptions (12 kg, 1.0e6 N/m, 2 000 N s/m).
    """

    mass: float = 12.0
    stiffness: float = 1.0e6
    damping: float = 2_000.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", finite("seat mass [kg]", self.mass, minimum=0.0, strict=True))
        object.__setattr__(self, "stiffness", finite("seat stiffness [N/m]", self.stiffness, minimum=0.0, strict=True))
        object.__setattr__(self, "damping", finite("seat damping [N s/m]", self.damping, minimum=0.0))


def with_seat(model: Model, seat: Seat) -> Model:
    """Put ``model`` on a seat: a node ``seat`` on the element ``seat_base`` (base → seat);
    every element that sat on the base now sits on the seat, and ``roles.seat`` is the
    new node."""
    if "seat" in model.node_names:
        raise InputError(f"seat: model {model.name!r} already has a seat DOF; drop seat=/--seat")
    moved = tuple(
        Element(e.name, "seat" if e.lower == BASE else e.lower, e.upper, e.law, e.after_settle) for e in model.elements
    )
    base = Element("seat_base", BASE, "seat", SpringDamper(LinearSpring(seat.stiffness), seat.damping))
    return model.replace(
        nodes=(Node("seat", seat.mass),) + model.nodes,
        elements=(base,) + moved,
        sections=(Section("seat_base", ("seat_base",)),) + model.sections,
        description=model.description + f", on a {seat.mass:g} kg seat",
        roles=dataclasses.replace(model.roles, seat="seat"),
    )
