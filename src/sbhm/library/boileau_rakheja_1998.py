"""Boileau–Rakheja (1998) 4-DOF linear seated-driver model.

References
----------
Boileau P.-É., Rakheja S. (1998). Whole-body vertical biodynamic response
characteristics of the seated vehicle driver: measurement and model development.
International Journal of Industrial Ergonomics 22, 449–472.
"""

from __future__ import annotations

from sbhm.elements import Element, LinearSpring, SpringDamper
from sbhm.model import BASE, Model, Node, Roles, Section

NAME = "boileau-rakheja-1998"
CITATION = (
    "Boileau P.-E., Rakheja S. (1998). Whole-body vertical biodynamic response characteristics "
    "of the seated vehicle driver: measurement and model development. Int. J. Industrial "
    "Ergonomics 22, 449-472."
)

#: (element, lower, upper, k [N/m], c [N s/m], upper mass [kg]) as published, bottom-up.
SEGMENTS = (
    ("buttock", BASE, "pelvis", 90_000.0, 2_064.0, 12.78),
    ("lumbar", "pelvis", "lower_torso", 162_800.0, 4_585.0, 8.62),
    ("thoracic", "lower_torso", "upper_torso", 183_000.0, 4_750.0, 28.49),
    ("cervical", "upper_torso", "head", 310_000.0, 400.0, 5.31),
)


def build() -> Model:
    """The published model, the buttock element on the base (seat surface)."""
    return Model(
        name=NAME,
        nodes=tuple(Node(upper, m) for _, _, upper, _, _, m in SEGMENTS),
        elements=tuple(Element(n, lo, up, SpringDamper(LinearSpring(k), c)) for n, lo, up, k, c, _ in SEGMENTS),
        sections=tuple(Section(n, (n,)) for n, *_ in SEGMENTS),
        description="Boileau-Rakheja 4-DOF linear seated driver (pelvis, lower torso, upper torso, head)",
        citation=CITATION,
        roles=Roles(seat=BASE, head="head", pelvis="pelvis", lumbar="lumbar", neck="cervical"),
    )
