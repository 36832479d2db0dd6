"""Model-parameter paths: the names a study file gives to the numbers of a model.

A path names one number by the attributes of the model's objects (docs/studies.md):

===========================================  ==============================================
path                                         the number
===========================================  ==============================================
``nodes.<name>.mass``                        a free mass [kg]
``elements.<name>.law.<field>``              a field of the element's law: ``damping``
                                             [N s/m], ``gap`` / ``slack`` [m] (contacts,
                                             straps), ``stiffness`` [N/m], ``crush_force``
                                             [N], ``stroke`` [m], ``bottoming_stiffness``
                                             [N/m] (crush absorbers)
``elements.<name>.law.spring.k``             the stiffness of a linear spring [N/m]
``elements.<name>.law.spring.<table>[i]``    point ``i`` (from 0) of a table: ``deflection``
                                             [m], ``stiffness`` [N/m] or ``force_values`` [N]
``seat.<mass|stiffness|damping>``            :class:`sbhm.Seat` fields (kg, N/m, N s/m)
``roof.<headroom|stiffness|damping>``        :class:`sbhm.Roof` fields (m, N/m, N s/m)
``belt.<stiffness|damping|slack>``           :class:`sbhm.Belt` fields (N/m, N s/m, m)
===========================================  ==============================================

The path keeps ``law`` even where the model's JSON writes the law's fields flat inside
the element. Setting a value goes through the law's own constructor, so a value the law
refuses (a negative damping, a table that is no longer increasing) raises
:class:`~sbhm.errors.InputError`.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any, Literal

from sbhm.elements import Absorber, Contact, SpringDamper, Strap
from sbhm.errors import InputError
from sbhm.model import Model, Node
from sbhm.variants import variable_parameters

Kind = Literal["node", "element", "seat", "roof", "belt"]

#: the fields of the hardware tables (sbhm.Seat, sbhm.Roof, sbhm.Belt)
HARDWARE_FIELDS: dict[str, tuple[str, ...]] = {
    "seat": ("mass", "stiffness", "damping"),
    "roof": ("headroom", "stiffness", "damping"),
    "belt": ("stiffness", "damping", "slack"),
}

_INDEX = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)\[(?P<i>\d+)\]$")


@dataclass(frozen=True)
class ParamPath:
    """A parsed path: ``kind``, its ``target`` (node or element name; the hardware table
    for seat/roof/belt), the attribute chain ``attrs`` below it and a table ``index``."""

    text: str
    kind: Kind
    target: str
    attrs: tuple[str, ...]
    index: int | None = None


def parse(text: str) -> ParamPath:
    """Parse ``text`` (syntax only; :func:`check` tests it against a model)."""
    head, _, rest = text.partition(".")
    if head in HARDWARE_FIELDS:
        if rest not in HARDWARE_FIELDS[head]:
            raise InputError(f"{text}: {head} has the fields {', '.join(HARDWARE_FIELDS[head])}")
        return ParamPath(text, head, head, (rest,))  # type: ignore[arg-type]
    if head == "nodes":
        name, _, attr = rest.rpartition(".")
        if not name or attr != "mass":
            raise InputError(f"{text}: a node path is nodes.<name>.mass")
        return ParamPath(text, "node", name, ("mass",))
    if head == "elements":
        name, sep, chain = rest.partition(".law")
        if not name or not sep or (chain and not chain.startswith(".")) or not chain:
            raise InputError(f"{text}: an element path is elements.<name>.law.<field> (e.g. elements.seat_base.law.damping)")
        attrs = chain[1:].split(".")
        index = None
        m = _INDEX.match(attrs[-1])
        if m:
            attrs[-1] = m.group("name")
            index = int(m.group("i"))
        if any(not a for a in attrs):
            raise InputError(f"{text}: empty field name in the path")
        return ParamPath(text, "element", name, ("law", *attrs), index)
    raise InputError(f"{text}: a path starts with nodes., elements., seat., roof. or belt.")


def _fields(obj: Any) -> list[str]:
    return [f.name for f in dataclasses.fields(obj)]


def check(path: ParamPath, model: Model) -> float:
    """Test that ``path`` names a number of ``model``; return its current value.

    Hardware paths are checked by the study (they change how the model is built)."""
    if path.kind == "node":
        names = [n.name for n in model.nodes]
        if path.target not in names:
            raise InputError(f"{path.text}: model {model.name!r} has no free node {path.target!r}; nodes: {', '.join(names)}")
        return model.node(path.target).mass
    if path.kind != "element":
        raise InputError(f"{path.text}: not a node or element path")  # pragma: no cover
    names = [e.name for e in model.elements]
    if path.target not in names:
        raise InputError(f"{path.text}: model {model.name!r} has no element {path.target!r}; elements: {', '.join(names)}")
    obj: Any = model.element(path.target)
    where = f"elements.{path.target}"
    for attr in path.attrs:
        if not dataclasses.is_dataclass(obj) or attr not in _fields(obj):
            known = ", ".join(_fields(obj)) if dataclasses.is_dataclass(obj) else "none (it is a number)"
            raise InputError(f"{path.text}: {where} ({type(obj).__name__}) has no field {attr!r}; fields: {known}")
        obj = getattr(obj, attr)
        where += f".{attr}"
    if isinstance(obj, tuple):
        if path.index is None:
            raise InputError(f"{path.text}: {where} is a table of {len(obj)} points; name one, e.g. {where}[0]")
        if not 0 <= path.index < len(obj):
            raise InputError(f"{path.text}: {where} has points 0 to {len(obj) - 1}")
        return float(obj[path.index])
    if path.index is not None:
        raise InputError(f"{path.text}: {where} is a single number, not a table")
    if dataclasses.is_dataclass(obj):
        raise InputError(f"{path.text}: {where} is a {type(obj).__name__}; name one of its fields: {', '.join(_fields(obj))}")
    if isinstance(obj, bool) or not isinstance(obj, (int, float)):
        raise InputError(f"{path.text}: {where} is not a number")
    return float(obj)


def _set(obj: Any, attrs: tuple[str, ...], index: int | None, value: float) -> Any:
    name = attrs[0]
    if len(attrs) > 1:
        return dataclasses.replace(obj, **{name: _set(getattr(obj, name), attrs[1:], index, value)})
    if index is None:
        return dataclasses.replace(obj, **{name: value})
    points = list(getattr(obj, name))
    points[index] = value
    return dataclasses.replace(obj, **{name: tuple(points)})


def apply(model: Model, path: ParamPath, value: float) -> Model:
    """``model`` with the number at ``path`` set to ``value`` (validated by the law)."""
    check(path, model)
    try:
        if path.kind == "node":
            return model.replace(nodes=tuple(Node(n.name, value) if n.name == path.target else n for n in model.nodes))
        element = model.element(path.target)
        return model.with_element(_set(element, path.attrs, path.index, value))
    except InputError as exc:
        raise InputError(f"{path.text} = {value:g}: {exc}") from None


def variant_name(path: ParamPath, model: Model) -> str | None:
    """The :func:`sbhm.model_variants` name that sets the same number, or ``None`` when
    the number has no kernel column there (table points; hardware)."""
    if path.kind == "node":
        return f"{path.target}.mass"
    if path.kind != "element" or path.index is not None:
        return None
    law = model.element(path.target).law
    tail = path.attrs[1:]
    if tail == ("damping",):
        return f"{path.target}.damping"
    if isinstance(law, Contact) and tail == ("gap",):
        return f"{path.target}.gap"
    if isinstance(law, Strap) and tail == ("slack",):
        return f"{path.target}.slack"
    if isinstance(law, Absorber) and len(tail) == 1:  # scalars (a table point has an index: above)
        return f"{path.target}.{'k' if tail[0] == 'stiffness' else tail[0]}"
    if isinstance(law, (SpringDamper, Contact, Strap)) and len(tail) == 2 and tail[0] == "spring":
        declared = variable_parameters(law).get(tail[1])  # a spring's own declared number
        if declared is not None and declared[1] is law.spring:
            return f"{path.target}.{tail[1]}"
    return None


def numbers(model: Model) -> dict[str, float]:
    """Every number of ``model`` by its path (node masses, law fields, table points)."""
    out: dict[str, float] = {f"nodes.{n.name}.mass": n.mass for n in model.nodes}

    def walk(prefix: str, obj: Any) -> None:
        for name in _fields(obj):
            value = getattr(obj, name)
            if dataclasses.is_dataclass(value):
                walk(f"{prefix}.{name}", value)
            elif isinstance(value, tuple):
                for i, v in enumerate(value):
                    out[f"{prefix}.{name}[{i}]"] = float(v)
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                out[f"{prefix}.{name}"] = float(value)

    for e in model.elements:
        walk(f"elements.{e.name}.law", e.law)
    return out


__all__ = ["HARDWARE_FIELDS", "ParamPath", "apply", "check", "numbers", "parse", "variant_name"]
