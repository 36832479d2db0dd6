"""``sbhm models``: the built-in models as tables (masses, elements, sections, citation)
or as JSON (:meth:`sbhm.Model.to_dict`), docs/models.md; with ``--occupant`` the numbers
of each model scaled to an occupant (docs/studies.md, Occupants)."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, Optional

import typer

from sbhm.cli.output import console, print_json
from sbhm.elements import describe_law

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.elements import Element
    from sbhm.model import Model
    from sbhm.studies.population import Occupant

OCCUPANT_HELP = (
    "Show each model scaled to this occupant: a preset 5F, 50M or 95M (Hybrid III family) or a total body mass [kg], "
    "e.g. 62; every number the scaling changes, as published and scaled, and the occupant's injury limits."
)
#: the unit of a parameter path by its last field (docs/studies.md, Parameter paths)
UNITS = {
    "mass": "kg", "damping": "N s/m", "k": "N/m", "stiffness": "N/m", "bottoming_stiffness": "N/m",
    "deflection": "m", "gap": "m", "slack": "m", "stroke": "m", "force_values": "N", "crush_force": "N",
}


def models_command(
    as_json: bool = typer.Option(
        False, "--json", help="Print a JSON list of the models' full definitions (Model.to_dict()) instead of tables."
    ),
    occupant: Optional[str] = typer.Option(None, "--occupant", metavar="5F|50M|95M|KG", help=OCCUPANT_HELP),
) -> None:
    """List the built-in models: DOF, masses [kg], elements (laws and parameters in SI units: N/m, N s/m, m, N), sections and citations."""
    import sbhm

    models = [sbhm.load_model(name) for name in sbhm.MODEL_NAMES]
    if occupant is not None:
        who = parse_occupant(occupant)
        scaled = [scaled_parameters(m, who) for m in models]
        if as_json:
            print_json(scaled)
        else:
            print_scaled(scaled)
        return
    if as_json:
        print_json([m.to_dict() for m in models])
        return
    print_models(models)


def parse_occupant(text: str) -> "Occupant":
    """The occupant of ``--occupant``: a preset name or a total body mass [kg] (``62``,
    ``62 kg``); anything else is an :class:`~sbhm.errors.InputError`."""
    from sbhm._checks import finite
    from sbhm.errors import InputError
    from sbhm.studies.population import OCCUPANT_PRESETS, occupant

    value = text.strip()
    if value in OCCUPANT_PRESETS:
        return occupant(value)
    number = re.sub(r"\s*kg$", "", value)
    try:
        mass = float(number)
    except ValueError:
        raise InputError(
            f"--occupant must be {', '.join(OCCUPANT_PRESETS)} or a total body mass in kg (a number > 0), got {text!r}"
        ) from None
    return occupant(finite("--occupant total body mass [kg]", mass, minimum=0.0, strict=True))


def scaled_parameters(model: "Model", who: "Occupant") -> dict[str, Any]:
    """What ``sbhm models --occupant`` shows of one model (its JSON form): the scale
    factors, every number the scaling changes by its path with its unit, the occupant's
    injury limits [N], and the scaled model (:meth:`sbhm.Model.to_dict`)."""
    from sbhm.studies.population import HARDWARE, REFERENCE_MASS, describe, occupant_limits, scale_occupant

    lam_m = who.total_mass / REFERENCE_MASS
    rows = [
        {"path": path, "unit": UNITS.get(re.sub(r"\[\d+\]$", "", path.rsplit(".", 1)[1]), ""), "value": value, "scaled": scaled}
        for path, value, scaled in describe(model, who)
    ]
    names = set(model.node_names) | {e.name for e in model.elements}
    return {
        "model": model.name,
        "occupant": who.label,
        "total_mass_kg": who.total_mass,
        "reference_mass_kg": REFERENCE_MASS,
        "lambda_m": lam_m,
        "lambda_L": lam_m ** (1.0 / 3.0),
        "not_scaled": [n for n in HARDWARE if n in names],
        "parameters": rows,
        "limits": {n: {"value_N": lim.value, "scaled": lim.scaled, "source": lim.source} for n, lim in occupant_limits(who).items()},
        "scaled_model": scale_occupant(model, who.total_mass).to_dict(),
    }


def print_scaled(items: list[dict[str, Any]]) -> None:
    """One block per model of :func:`scaled_parameters`: factors, the changed numbers, limits."""
    from rich.table import Table

    out = console()
    for d in items:
        out.rule(f"{d['model']} scaled to {d['occupant']} ({d['total_mass_kg']:g} kg total body mass)", style="bold")
        out.print(
            f"lambda_m = {d['total_mass_kg']:g} kg / {d['reference_mass_kg']:g} kg = {d['lambda_m']:.4f}, "
            f"lambda_L = lambda_m^(1/3) = {d['lambda_L']:.4f}: masses x lambda_m; stiffness, table stiffness and "
            "deflections, gaps, slacks, strokes x lambda_L; table forces, damping, crush force x lambda_L^2",
            soft_wrap=True,
        )
        table = Table(show_edge=False)
        for col, justify in (("parameter", "left"), ("unit", "left"), ("as published", "right"), ("scaled", "right"), ("factor", "right")):
            table.add_column(col, justify=justify)  # type: ignore[arg-type]
        for r in d["parameters"]:
            table.add_row(r["path"], r["unit"], _fmt(r["value"]), _fmt(r["scaled"]), f"{r['scaled'] / r['value']:.4f}" if r["value"] else "-")
        out.print(table)
        if d["not_scaled"]:
            out.print(f"not scaled (hardware): {', '.join(d['not_scaled'])}")
        origin = {True: "scaled: the project's own extrapolation", False: "published"}
        limits = "; ".join(f"{n} {lim['value_N']:.4g} N ({origin[lim['scaled']]})" for n, lim in d["limits"].items())
        out.print(f"limits: {limits}", soft_wrap=True)
        out.print()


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


__all__ = ["describe_element", "models_command", "parse_occupant", "print_models", "print_scaled", "scaled_parameters"]
