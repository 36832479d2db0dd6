"""Model: lumped masses joined by elements, with named sections (docs/physics.md §1–3).

The node ``base`` (the cab floor / seat mounting, and the cab roof that moves with it)
is implicit and driven kinematically; every other node is a free mass. Elements may join
any two nodes, so a model is a graph, not only a chain.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbhm.elements import Element
from sbhm.errors import InputError

BASE = "base"
GRAVITY = 9.80665  # standard gravity [m/s^2]


@dataclass(frozen=True)
class Node:
    """A free lumped mass ``mass`` [kg]."""

    name: str
    mass: float


@dataclass(frozen=True)
class Section:
    """A named cut through the body: its force [N] is the sum of the forces of ``elements``."""

    name: str
    elements: tuple[str, ...]


@dataclass(frozen=True)
class Roles:
    """What the parts of a model stand for, so that criteria, ride metrics, frequency
    responses and attachments never guess from names (docs/physics.md §3).

    Node roles: ``seat`` the seat surface (its acceleration feeds the DRI and the seat's
    ride metrics; ``"base"`` where the driven base is the seat surface, as in the
    published models without a seat DOF), ``head`` (HIC, transmissibility, the roof contact), ``pelvis``
    (the lap belt). Section roles: ``lumbar`` (lumbar compression) and ``neck`` (upper
    neck axial force). A role left ``None`` switches off what needs it, with a note.
    """

    seat: str | None = None
    head: str | None = None
    pelvis: str | None = None
    lumbar: str | None = None
    neck: str | None = None

    NODE_ROLES = ("seat", "head", "pelvis")
    SECTION_ROLES = ("lumbar", "neck")

    def to_dict(self) -> dict[str, str]:
        return {k: v for k in self.NODE_ROLES + self.SECTION_ROLES if (v := getattr(self, k)) is not None}

    @classmethod
    def from_dict(cls, data: Any) -> "Roles":
        if not isinstance(data, dict):
            raise InputError(f"roles must be an object of role names, got {type(data).__name__}")
        known = cls.NODE_ROLES + cls.SECTION_ROLES
        for key, value in data.items():
            if key not in known:
                raise InputError(f"roles.{key}: unknown role; roles are {', '.join(known)}")
            if not isinstance(value, str):
                raise InputError(f"roles.{key} must be a node or section name (a string), got {value!r}")
        return cls(**data)


@dataclass(frozen=True)
class Model:
    """A one-dimensional lumped-mass model.

    Parameters
    ----------
    name : str
        Identifier (a built-in name, or a user's own).
    nodes : tuple[Node, ...]
        Free masses, listed bottom-up by convention. ``base`` is implicit.
    elements : tuple[Element, ...]
        Laws between pairs of nodes (``base`` included).
    sections : tuple[Section, ...]
        Named cuts; every element name they list must exist.
    description, citation : str
        Shown by ``sbhm models``; the citation of the published parameter set.
    roles : Roles
        Which node is the seat surface, the head, the pelvis and which sections are the
        lumbar spine and the neck (the built-in models set them all).
    """

    name: str
    nodes: tuple[Node, ...]
    elements: tuple[Element, ...]
    sections: tuple[Section, ...] = ()
    description: str = ""
    citation: str = ""
    roles: Roles = Roles()

    def __post_init__(self) -> None:
        object.__setattr__(self, "nodes", tuple(self.nodes))
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "sections", tuple(Section(s.name, tuple(s.elements)) for s in self.sections))
        self._validate()

    # ------------------------------------------------------------------ validation
    def _validate(self) -> None:
        if not self.nodes:
            raise InputError(f"model {self.name!r} has no free nodes")
        names = [n.name for n in self.nodes]
        _unique(names + [BASE], "node")
        for node in self.nodes:
            mass = node.mass
            if isinstance(mass, bool) or not isinstance(mass, numbers.Real) or not (math.isfinite(mass) and mass > 0):
                raise InputError(f"node {node.name!r}: mass must be a finite number > 0 kg, got {node.mass!r}")
        known = set(names) | {BASE}
        _unique([e.name for e in self.elements], "element")
        for e in self.elements:
            for end in (e.lower, e.upper):
                if end not in known:
                    raise InputError(f"element {e.name!r} refers to the unknown node {end!r}")
            if e.lower == e.upper:
                raise InputError(f"element {e.name!r} joins node {e.lower!r} to itself")
        _unique([s.name for s in self.sections], "section")
        element_names = {e.name for e in self.elements}
        for s in self.sections:
            if not s.elements:
                raise InputError(f"section {s.name!r} lists no elements")
            for name in s.elements:
                if name not in element_names:
                    raise InputError(f"section {s.name!r} refers to the unknown element {name!r}")
        if not isinstance(self.roles, Roles):
            raise InputError(f"model {self.name!r}: roles must be a sbhm.Roles, got {type(self.roles).__name__}")
        for role in Roles.NODE_ROLES:
            node = getattr(self.roles, role)
            if node is not None and node not in names and not (role == "seat" and node == BASE):
                raise InputError(f"model {self.name!r}: roles.{role} names the unknown node {node!r}")
        section_names = {s.name for s in self.sections}
        for role in Roles.SECTION_ROLES:
            section = getattr(self.roles, role)
            if section is not None and section not in section_names:
                raise InputError(f"model {self.name!r}: roles.{role} names the unknown section {section!r}")
        # every node must be reachable from the base through elements that act at rest
        adjacency: dict[str, set[str]] = {n: set() for n in known}
        for e in self.elements:
            if not e.after_settle:
                adjacency[e.lower].add(e.upper)
                adjacency[e.upper].add(e.lower)
        seen = {BASE}
        queue = deque([BASE])
        while queue:
            for nxt in adjacency[queue.popleft()]:
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        lost = [n for n in names if n not in seen]
        if lost:
            raise InputError(f"node {lost[0]!r} has no path of elements to the base")

    # ------------------------------------------------------------------ access
    @property
    def node_names(self) -> tuple[str, ...]:
        """All node names, ``base`` first (the order of result columns)."""
        return (BASE,) + tuple(n.name for n in self.nodes)

    @property
    def dof(self) -> int:
        """Number of degrees of freedom (free nodes)."""
        return len(self.nodes)

    @property
    def total_mass(self) -> float:
        """Sum of the free masses [kg]."""
        return sum(n.mass for n in self.nodes)

    def element(self, name: str) -> Element:
        for e in self.elements:
            if e.name == name:
                return e
        raise InputError(f"model {self.name!r} has no element {name!r}")

    def node(self, name: str) -> Node:
        for n in self.nodes:
            if n.name == name:
                return n
        raise InputError(f"model {self.name!r} has no node {name!r}")

    def replace(self, **changes: Any) -> "Model":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def with_element(self, element: Element) -> "Model":
        """A copy where the element of the same name is replaced, or ``element`` is added."""
        kept = [e for e in self.elements if e.name != element.name]
        if len(kept) == len(self.elements):
            return self.replace(elements=self.elements + (element,))
        return self.replace(elements=tuple(element if e.name == element.name else e for e in self.elements))

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "description": self.description,
            "citation": self.citation,
            "dof": self.dof,
            "nodes": [{"name": n.name, "mass": n.mass} for n in self.nodes],
            "elements": [e.to_dict() for e in self.elements],
            "sections": {s.name: list(s.elements) for s in self.sections},
            "roles": self.roles.to_dict(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Model":
        try:
            return cls(
                name=str(data["name"]),
                nodes=tuple(Node(str(n["name"]), n["mass"]) for n in data["nodes"]),
                elements=tuple(Element.from_dict(e) for e in data["elements"]),
                sections=tuple(Section(k, tuple(v)) for k, v in data.get("sections", {}).items()),
                description=str(data.get("description", "")),
                citation=str(data.get("citation", "")),
                roles=Roles.from_dict(data.get("roles", {})),
            )
        except (KeyError, TypeError, AttributeError, ValueError) as exc:
            raise InputError(f"model definition is malformed: missing or wrong field {exc}") from None

    def save(self, path: str | Path) -> None:
        """Write the model as self-contained JSON (``sbhm.load_model`` reads it back)."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> "Model":
        p = Path(path)
        try:
            data = json.loads(p.read_text())
        except FileNotFoundError:
            raise InputError(f"model file {p} does not exist") from None
        except (IsADirectoryError, UnicodeDecodeError):
            raise InputError(f"model file {p} is not a JSON text file") from None
        except json.JSONDecodeError as exc:
            raise InputError(f"model file {p} is not valid JSON ({exc.msg} at line {exc.lineno})") from None
        return cls.from_dict(data)


def _unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            extra = " (the name 'base' is reserved for the driven cab floor)" if n == BASE else ""
            raise InputError(f"duplicate {what} name {n!r}{extra}")
        seen.add(n)
