"""``sbhm models``: the built-in models as tables (masses, elements, sections, citation)
or as JSON (:meth:`sbhm.Model.to_dict`), docs/models.md."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import typer

from sbhm.cli.output import console, print_json
from sbhm.elements import describe_law

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.elements import Element
    from sbhm.model import Model

def models_command(
    as_json: bool = typer.Option(
        False, "--json", help="Print a JSON list of the models' full definitions (Model.to_dict()) instead of tables."
    ),
) -> None:
    """List the built-in models: DOF, masses [kg], elements (laws and parameters in SI units: N/m, N s/m, m, N), sections and citations."""
    import sbhm

    models = [sbhm.load_model(name) for name in sbhm.MODEL_NAMES]
    if as_json:
        print_json([m.to_dict() for m in models])
        return
    print_models(models)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _describe_value(label: str, unit: str, value: Any) -> str:
    if isinstance(value, list):
        return f"{label} [{unit}] = [" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{label} = {_fmt(value)} {unit}".rstrip()
    return f"{label} = {value}"


def describe_element(element: "Element") -> tuple[str, str]:
    """(law, parameters with units) of an element, from its law's declaration."""
    law, rows = describe_law(element.law)
    parts = [_describe_value(label, unit, value) for label, unit, value in rows]
    if element.after_settle:
        parts.append("acts from t = 0 (after settling)")
    return law, "; ".join(parts)


def print_models(models: "list[Model]") -> None:
    """One block per model: description, DOF and mass, nodes, elements, sections, citation."""
    from rich.table import Table

    out = console()
    for model in models:
        d = model.to_dict()
        out.rule(f"{d['name']}", style="bold")
        out.print(d["description"])
        out.print(f"DOF: {d['dof']} · total mass {model.total_mass:.4g} kg")
        nodes = Table(title=None, show_edge=False)
        nodes.add_column("node")
        nodes.add_column("mass [kg]", justify="right")
        for n in d["nodes"]:
            nodes.add_row(n["name"], _fmt(n["mass"]))
        out.print(nodes)
        elements = Table(show_edge=False)
        elements.add_column("element")
        elements.add_column("lower → upper")
        elements.add_column("law")
        elements.add_column("parameters")
        for e in model.elements:
            law, params = describe_element(e)
            elements.add_row(e.name, f"{e.lower} → {e.upper}", law, params)
        out.print(elements)
        sections = ", ".join(f"{name} = {' + '.join(els)}" for name, els in d["sections"].items())
        out.print(f"sections (force = sum of element forces [N]): {sections}")
        out.print(f"citation: {d['citation']}")
        out.print()


__all__ = ["describe_element", "models_command", "print_models"]
