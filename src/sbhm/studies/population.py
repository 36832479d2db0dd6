"""Occupant population: a model scaled to another body mass, and the limits that follow it.

Dimensional scaling with equal density and equal tissue modulus (Mertz and Irwin's
scaling of the Hybrid III family [1], [2]): with ``lambda_m = m / m_ref`` and
``lambda_L = lambda_m ** (1/3)``

====================================  =============
quantity                              factor
====================================  =============
segment masses                        lambda_m
linear stiffness, table stiffness     lambda_L
table deflections, gaps, slacks       lambda_L
table forces (force-deflection)       lambda_L ** 2
damping                               lambda_L ** 2
absorber crush force                  lambda_L ** 2
====================================  =============

so that forces scale with ``lambda_L**2``, times with ``lambda_L`` and natural
frequencies with ``1 / lambda_L``; damping ratios are unchanged. The reference occupant
``m_ref`` of the built-in models is the Boileau-Rakheja subject, 75.4 kg total body mass
(docs/models.md). Seat, roof and belt are hardware and are not scaled (``keep``).

The presets are the Hybrid III family by total body mass [2]: ``5F`` 49.0 kg (108 lb),
``50M`` 78.2 kg (172.3 lb), ``95M`` 101.2 kg (223 lb).

Injury limits follow the occupant (:func:`occupant_limits`): the published 5th-percentile
female upper-neck limits of FMVSS 208 [3] where they exist; otherwise the 50th-male
limit scaled by ``(m / 78.2 kg) ** (2/3)`` (forces scale with ``lambda_L**2`` from the
50th-male dummy for which the limits are published) and marked ``scaled``.

References
----------
[1] Mertz H.J., Irwin A.L., Melvin J.W., Stalnaker R.L., Beebe M.S. (1989). Size,
    weight and biomechanical impact response requirements for adult size small female
    and large male dummies. SAE 890756.
[2] Humanetics Hybrid III 5th female, 50th male and 95th male dummy specifications
    (total masses 108 lb, 172.3 lb, 223 lb).
[3] FMVSS 208, 49 CFR 571.208 S6.6 (50th male) and S15.3.6 (5th female): upper-neck
    tension 4 170 N / 2 620 N, compression 4 000 N / 2 520 N.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from sbhm._checks import finite
from sbhm.elements import (
    Contact,
    CrushAbsorber,
    SpringDamper,
    Strap,
    TabulatedAbsorber,
)
from sbhm.errors import InputError
from sbhm.model import Model, Node

#: total body mass [kg] of the occupant the built-in models stand for (Boileau-Rakheja)
REFERENCE_MASS = 75.4
#: total body mass [kg] of the 50th-percentile male Hybrid III, the dummy of the published limits
LIMIT_REFERENCE_MASS = 78.2
#: nodes and elements that are hardware (sbhm.Seat, sbhm.Roof, sbhm.Belt), never scaled
HARDWARE = ("seat", "seat_base", "head_roof", "lap_belt")


@dataclass(frozen=True)
class Occupant:
    """An occupant by total body mass [kg]; ``sex`` picks published limits where they exist."""

    label: str
    total_mass: float
    sex: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "total_mass", finite(f"occupant {self.label!r} total mass [kg]", self.total_mass,
                                                      minimum=0.0, strict=True))


#: the Hybrid III family by total body mass [2]
OCCUPANT_PRESETS: dict[str, Occupant] = {
    "5F": Occupant("5F", 49.0, "female"),
    "50M": Occupant("50M", 78.2, "male"),
    "95M": Occupant("95M", 101.2, "male"),
}


def occupant(value: str | float) -> Occupant:
    """A preset by name (``"5F"``, ``"50M"``, ``"95M"``) or an occupant of ``value`` kg."""
    if isinstance(value, str):
        if value not in OCCUPANT_PRESETS:
            raise InputError(f"occupant preset must be one of {', '.join(OCCUPANT_PRESETS)}, got {value!r}")
        return OCCUPANT_PRESETS[value]
    mass = finite("occupant total mass [kg]", value, minimum=0.0, strict=True)
    return Occupant(f"{mass:g} kg", mass)


def length_scale(total_mass: float, reference_mass: float = REFERENCE_MASS) -> float:
    """``lambda_L = (total_mass / reference_mass) ** (1/3)`` [-]."""
    m = finite("total_mass [kg]", total_mass, minimum=0.0, strict=True)
    ref = finite("reference_mass [kg]", reference_mass, minimum=0.0, strict=True)
    return float((m / ref) ** (1.0 / 3.0))


def scale_occupant(
    model: Model,
    total_mass: float | None = None,
    *,
    preset: str | None = None,
    reference_mass: float = REFERENCE_MASS,
    keep: Iterable[str] = HARDWARE,
) -> Model:
    """``model`` scaled to an occupant of ``total_mass`` [kg] (or a ``preset``).

    Parameters
    ----------
    model : Model
        Any model; its body stands for an occupant of ``reference_mass`` [kg] total body
        mass (75.4 kg for the built-in models).
    total_mass : float, optional
        Total body mass [kg] of the new occupant (not the seated mass: the model's masses
        are multiplied by ``total_mass / reference_mass``).
    preset : {"5F", "50M", "95M"}, optional
        Instead of ``total_mass``.
    keep : iterable of str
        Names of nodes and elements left as they are (default: the seat, roof and belt).

    Returns
    -------
    Model
        Masses x lambda_m, stiffnesses and table stiffnesses x lambda_L, table deflections,
        gaps and slacks x lambda_L, table forces, damping and crush forces x lambda_L**2
        (module table). Elements that act only after settling (the roof contact and the
        lap belt of ``sbhm.load_model``) keep their clearance at the seated equilibrium:
        their gap or slack moves with the new static deflection.
    """
    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model, got {type(model).__name__}")
    if (total_mass is None) == (preset is None):
        raise InputError("scale_occupant: give exactly one of total_mass [kg] or preset")
    who = occupant(preset) if preset is not None else occupant(float(total_mass))  # type: ignore[arg-type]
    lam_m = who.total_mass / finite("reference_mass [kg]", reference_mass, minimum=0.0, strict=True)
    lam_l = lam_m ** (1.0 / 3.0)
    kept = set(keep)
    nodes = tuple(n if n.name in kept else Node(n.name, n.mass * lam_m) for n in model.nodes)
    elements = tuple(
        e if (e.name in kept or e.after_settle) else dataclasses.replace(e, law=_scaled_law(e.law, lam_l))
        for e in model.elements
    )
    scaled = model.replace(
        nodes=nodes,
        elements=elements,
        description=model.description + f", scaled to a {who.label} occupant ({who.total_mass:g} kg)",
    )
    return _replace_attachments(model, scaled)


def _scaled_law(law, lam_l: float):  # type: ignore[no-untyped-def]
    c = law.damping * lam_l**2
    if isinstance(law, SpringDamper):
        return SpringDamper(law.spring.scaled(lam_l), c)
    if isinstance(law, Contact):
        return Contact(law.spring.scaled(lam_l), c, law.gap * lam_l)
    if isinstance(law, Strap):
        return Strap(law.spring.scaled(lam_l), c, law.slack * lam_l)
    if isinstance(law, CrushAbsorber):
        return CrushAbsorber(law.stiffness * lam_l, law.crush_force * lam_l**2, law.stroke * lam_l,
                             law.bottoming_stiffness * lam_l, c)
    if isinstance(law, TabulatedAbsorber):
        return TabulatedAbsorber(law.stiffness * lam_l, tuple(s * lam_l for s in law.stroke),
                                 tuple(f * lam_l**2 for f in law.crush_force), law.bottoming_stiffness * lam_l, c)
    raise InputError(f"scale_occupant: unknown element law {type(law).__name__}")  # pragma: no cover


def _replace_attachments(before: Model, after: Model) -> Model:
    """Move the gap (slack) of every after-settle contact (strap) by the change of its
    deflection at the static equilibrium, so that its clearance at the seated position
    is what it was (``sbhm.library.with_roof`` / ``with_belt`` place them so)."""
    attached = [e for e in after.elements if e.after_settle and isinstance(e.law, (Contact, Strap))]
    if not attached:
        return after
    from sbhm.solvers.static import static_equilibrium

    names = after.node_names
    u0, u1 = static_equilibrium(before).u, static_equilibrium(after).u
    replaced = {}
    for e in attached:
        lo, up = names.index(e.lower), names.index(e.upper)
        shift = (u1[lo] - u1[up]) - (u0[lo] - u0[up])
        law = e.law
        if isinstance(law, Contact):
            replaced[e.name] = dataclasses.replace(e, law=dataclasses.replace(law, gap=law.gap + shift))
        elif isinstance(law, Strap):
            replaced[e.name] = dataclasses.replace(e, law=dataclasses.replace(law, slack=law.slack - shift))
    return after.replace(elements=tuple(replaced.get(e.name, e) for e in after.elements))


@dataclass(frozen=True)
class Limit:
    """An injury limit [N] for one occupant, its source, and whether it was scaled."""

    name: str
    value: float
    source: str
    scaled: bool


#: FMVSS 208 S15.3.6, 5th-percentile female Hybrid III upper neck [3]
NECK_TENSION_5F_N = 2620.0
NECK_COMPRESSION_5F_N = 2520.0
NECK_5F_SOURCE = "FMVSS 208 (49 CFR 571.208 S15.3.6), 5th-percentile female upper neck, axial force only"


def occupant_limits(who: Occupant | None) -> dict[str, Limit]:
    """The force limits (``lumbar_compression``, ``neck_tension``, ``neck_compression``)
    for an occupant (``None``: the model as published, the 50th-male limits)."""
    from sbhm.criteria.limits import (
        LUMBAR_COMPRESSION_LIMIT_N,
        LUMBAR_SOURCE,
        NECK_COMPRESSION_LIMIT_N,
        NECK_SOURCE,
        NECK_TENSION_LIMIT_N,
    )

    published = {
        "lumbar_compression": (LUMBAR_COMPRESSION_LIMIT_N, LUMBAR_SOURCE),
        "neck_tension": (NECK_TENSION_LIMIT_N, NECK_SOURCE),
        "neck_compression": (NECK_COMPRESSION_LIMIT_N, NECK_SOURCE),
    }
    if who is None or who.total_mass == LIMIT_REFERENCE_MASS:
        return {n: Limit(n, v, s, False) for n, (v, s) in published.items()}
    if who.label == "5F":
        own = {"neck_tension": NECK_TENSION_5F_N, "neck_compression": NECK_COMPRESSION_5F_N}
    else:
        own = {}
    factor = float(np.cbrt(who.total_mass / LIMIT_REFERENCE_MASS) ** 2)
    out = {}
    for name, (value, source) in published.items():
        if name in own:
            out[name] = Limit(name, own[name], NECK_5F_SOURCE, False)
        else:
            out[name] = Limit(name, value * factor, f"scaled by (m/78.2 kg)^(2/3) = {factor:.4f} from {source}", True)
    return out


def describe(model: Model, who: Occupant, reference_mass: float = REFERENCE_MASS) -> list[tuple[str, float, float]]:
    """``(path, value, scaled value)`` of every number that scaling changes (for
    ``sbhm models --occupant``), paths as in :mod:`sbhm.studies.paths`."""
    from sbhm.studies.paths import numbers

    before = numbers(model)
    after = numbers(scale_occupant(model, who.total_mass, reference_mass=reference_mass))
    return [(path, value, after[path]) for path, value in before.items() if after[path] != value]


__all__ = [
    "HARDWARE",
    "LIMIT_REFERENCE_MASS",
    "Limit",
    "OCCUPANT_PRESETS",
    "Occupant",
    "REFERENCE_MASS",
    "describe",
    "length_scale",
    "occupant",
    "occupant_limits",
    "scale_occupant",
]
