"""Wan–Schimmels (1995) 4-DOF linear seated-human model with a spinal bypass (k31, c31).

References
----------
Wan Y., Schimmels J.M. (1995). A simple model that captures the essential dynamics of a
seated human exposed to whole body vibration. Advances in Bioengineering, ASME BED-31,
333–334.
"""

from __future__ import annotations

from sbhm.elements import Element, LinearSpring, SpringDamper
from sbhm.model import BASE, Model, Node, Roles, Section

NAME = "wan-schimmels-1995"
CITATION = (
    "Wan Y., Schimmels J.M. (1995). A simple model that captures the essential dynamics of a "
    "seated human exposed to whole body vibration. Advances in Bioengineering, ASME BED-31, 333-334."
)

#: masses [kg] as published, bottom-up
MASSES = (("pelvis", 36.0), ("lower_torso", 5.5), ("upper_torso", 15.0), ("head", 4.17))

#: (element, lower, upper, k [N/m], c [N s/m]) as published; ``spine`` is k31/c31
ELEMENTS = (
    ("buttock", BASE, "pelvis", 49_340.0, 2_475.0),
    ("lower_torso", "pelvis", "lower_torso", 20_000.0, 330.0),
    ("upper_torso", "lower_torso", "upper_torso", 10_000.0, 200.0),
    ("spine", "pelvis", "upper_torso", 192_000.0, 909.1),
    ("cervical", "upper_torso", "head", 134_400.0, 250.0),
)


def build() -> Model:
    """The published model, the buttock element on the base (seat surface)."""
    return Model(
        name=NAME,
        nodes=tuple(Node(n, m) for n, m in MASSES),
        elements=tuple(Element(n, lo, up, SpringDamper(LinearSpring(k), c)) for n, lo, up, k, c in ELEMENTS),
        sections=(
            Section("buttock", ("buttock",)),
            Section("lumbar", ("lower_torso", "spine")),
            Section("thoracic", ("upper_torso", "spine")),
            Section("cervical", ("cervical",)),
        ),
        description="Wan-Schimmels 4-DOF linear seated human with the k31 spinal bypass",
        citation=CITATION,
        roles=Roles(seat=BASE, head="head", pelvis="pelvis", lumbar="lumbar", neck="cervical"),
    )
