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

from sbhm.elements import ELEMENT_LAWS, Element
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
    def from_dict(cls, data: Any) -> "Model":
        """Inverse of :meth:`to_dict`, strict: every physical field is required unless its
        law documents a default, unknown keys are refused, and each message names the
        field's path (``elements[2].law.spring.stiffness[3]``). The format is published
        as a JSON Schema in ``docs/model.schema.json``."""
        if not isinstance(data, dict):
            raise InputError(f"a model file must hold one JSON object (name, nodes, elements, ...), got a {type(data).__name__}")
        unknown = sorted(set(data) - _MODEL_KEYS)
        if unknown:
            raise InputError(f"{unknown[0]}: unknown model field; a model has {', '.join(sorted(_MODEL_KEYS))}")
        for key in ("name", "nodes", "elements"):
            if key not in data:
                raise InputError(f"{key} is missing: a model needs a name, nodes and elements")
        if not isinstance(data["name"], str) or not data["name"]:
            raise InputError(f"name must be a non-empty string, got {data['name']!r}")
        for key in ("nodes", "elements"):
            if not isinstance(data[key], list):
                raise InputError(f"{key} must be a list, got {type(data[key]).__name__}")
        nodes = []
        for i, n in enumerate(data["nodes"]):
            if not isinstance(n, dict) or set(n) != {"name", "mass"}:
                raise InputError(f"nodes[{i}] must be an object with exactly 'name' and 'mass' [kg], got {n!r}")
            if not isinstance(n["name"], str) or not n["name"]:
                raise InputError(f"nodes[{i}].name must be a non-empty string, got {n['name']!r}")
            nodes.append(Node(n["name"], n["mass"]))
        elements = []
        for i, e in enumerate(data["elements"]):
            path = f"elements[{i}]"
            if isinstance(e, dict):
                allowed = _element_keys(e)
                extra = sorted(set(e) - allowed)
                if extra:
                    raise InputError(f"{path}.{extra[0]}: unknown field of a {e.get('type')} element; "
                                     f"it has {', '.join(sorted(allowed))}")
            elements.append(Element.from_dict(e, path))
        sections_data = data.get("sections", {})
        if not isinstance(sections_data, dict):
            raise InputError("sections must be an object of section name -> list of element names")
        sections = []
        for name, members in sections_data.items():
            if not isinstance(members, list) or not all(isinstance(m, str) for m in members):
                raise InputError(f"sections.{name} must be a list of element names, got {members!r}")
            if len(set(members)) != len(members):
                raise InputError(f"sections.{name} lists an element twice: {members!r}")
            sections.append(Section(name, tuple(members)))
        for key in ("description", "citation"):
            if not isinstance(data.get(key, ""), str):
                raise InputError(f"{key} must be a string, got {data[key]!r}")
        if "dof" in data and data["dof"] != len(nodes):
            raise InputError(f"dof is {data['dof']!r} but the file lists {len(nodes)} nodes")
        return cls(
            name=data["name"],
            nodes=tuple(nodes),
            elements=tuple(elements),
            sections=tuple(sections),
            description=data.get("description", ""),
            citation=data.get("citation", ""),
            roles=Roles.from_dict(data.get("roles", {})),
        )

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


#: top-level keys of a model file (``provenance``: what calibration records; not read)
_MODEL_KEYS = frozenset({"name", "description", "citation", "dof", "nodes", "elements", "sections", "roles", "provenance"})


def _element_keys(data: dict[str, Any]) -> set[str]:
    """The keys an element object of its ``type`` may hold (from the law's declaration)."""
    keys = {"name", "lower", "upper", "type", "after_settle"}
    law = ELEMENT_LAWS.get(data.get("type"))  # type: ignore[arg-type]
    if law is not None:
        keys |= {p.name for p in law.PARAMETERS}  # type: ignore[attr-defined]
        if law.HAS_SPRING:  # type: ignore[attr-defined]
            keys.add("spring")
        keys |= {name for name, _, _ in getattr(law, "TABLES", ())}
    return keys


def _unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            extra = " (the name 'base' is reserved for the driven cab floor)" if n == BASE else ""
            raise InputError(f"duplicate {what} name {n!r}{extra}")
        seen.add(n)
