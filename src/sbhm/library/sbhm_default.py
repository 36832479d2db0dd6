"""SBHM: the paper's 5-DOF simplified biomechanical human model, with the project's
default nonlinear characteristics.

Structure, masses and damping are the paper's (Boileau–Rakheja masses and damping on a
seat DOF; stiffnesses k1..k5 as lookup tables ``k(delta)`` multiplied by the
deflection). The paper's own tables are only in its figures, which are not available,
so **the tables here are the project's own**, built by the rules below (docs/models.md):

1. *Linear range.* For each element, ``delta_s`` is its static deflection under the
   weight above it with the linear stiffness ``k_lin`` (Boileau–Rakheja ``k`` for the
   body, the project's seat-base default for ``k1``). Over ``-delta_L <= delta <=
   delta_L`` with ``delta_L = LINEAR_RANGE_FACTOR * delta_s`` (static load times 3,
   i.e. up to 3 g quasi-static, which covers whole-body vibration up to 5 m/s^2 with
   resonance) the stiffness equals ``k_lin`` exactly, so the characteristic is linear
   there (R = 1 > 0.9998) with the Boileau–Rakheja slope.
2. *Progressive compressive stiffening.* Beyond ``delta_L`` the stiffness rises through
   ``STIFFENING`` (multiples of ``delta_L`` → multiples of ``k_lin``), and keeps rising
   linearly past the last point (linear extrapolation).
3. *Unilateral buttock.* The cushion/thighs/sacrum element ``buttock`` is a contact: it
   cannot pull the body down, so the operator lifts off the seat. The spinal elements
   keep ``k_lin`` in tension; the seat base is a bolted mount (bilateral).

References
----------
The source paper ("Development of a biomechanical human model for safety analysis of the
operators of self-propelled mining machines"), §3, equations (1); masses and damping from
Boileau & Rakheja (1998), see :mod:`sbhm.library.boileau_rakheja_1998`.
"""

from __future__ import annotations

from sbhm.elements import Contact, Element, SpringDamper, TabulatedStiffness
from sbhm.library import boileau_rakheja_1998 as br
from sbhm.library.seat import Seat
from sbhm.model import BASE, GRAVITY, Model, Node, Roles, Section

NAME = "sbhm"
CITATION = (
    "Development of a biomechanical human model for safety analysis of the operators of "
    "self-propelled mining machines (SBHM, 5 DOF; structure, masses and damping). "
    "Default stiffness tables: sbhm project's own (not published)."
)

#: project's own: the linear range is this many static deflections
LINEAR_RANGE_FACTOR = 3.0
#: project's own: (deflection / delta_L, stiffness / k_lin) beyond the linear range
STIFFENING = ((1.0, 1.0), (2.0, 2.0), (4.0, 5.0), (8.0, 12.0))


def stiffening_table(k_lin: float, static_deflection: float, *, tension: bool) -> TabulatedStiffness:
    """Stiffness–deflection table by the rules above (deflection m, stiffness N/m)."""
    d_lin = LINEAR_RANGE_FACTOR * static_deflection
    xs = ([-d_lin] if tension else []) + [0.0] + [r * d_lin for r, _ in STIFFENING]
    ks = ([k_lin] if tension else []) + [k_lin] + [f * k_lin for _, f in STIFFENING]
    return TabulatedStiffness(tuple(xs), tuple(ks))


def build(seat: Seat | None = None) -> Model:
    """The SBHM with the project's default tables on ``seat`` (default :class:`Seat`)."""
    seat = seat or Seat()
    body = br.SEGMENTS
    nodes = (Node("seat", seat.mass),) + tuple(Node(up, m) for _, _, up, _, _, m in body)
    weights_above = [sum(m for *_, m in body[i:]) * GRAVITY for i in range(len(body))]
    elements = [
        Element(
            "seat_base",
            BASE,
            "seat",
            SpringDamper(
                stiffening_table(seat.stiffness, (seat.mass * GRAVITY + weights_above[0]) / seat.stiffness, tension=True),
                seat.damping,
            ),
        )
    ]
    for (name, lower, upper, k, c, _), weight in zip(body, weights_above):
        table = stiffening_table(k, weight / k, tension=name != "buttock")
        lower = "seat" if lower == BASE else lower
        law = Contact(table, c, 0.0) if name == "buttock" else SpringDamper(table, c)
        elements.append(Element(name, lower, upper, law))
    return Model(
        name=NAME,
        nodes=nodes,
        elements=tuple(elements),
        sections=tuple(Section(e.name, (e.name,)) for e in elements),
        description="SBHM 5-DOF (seat + 4 segments), nonlinear tabulated k1..k5 (project default tables)",
        citation=CITATION,
        roles=Roles(seat="seat", head="head", pelvis="pelvis", lumbar="lumbar", neck="cervical"),
    )
