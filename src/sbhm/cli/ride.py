"""``sbhm ride``: a measured cab-floor record through a model, with the ISO 2631-1 metrics
at the floor, the seat and the head and the section force statistics
(:func:`sbhm.ride`, README.md "Ride records")."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, Optional

import typer

from sbhm.cli.compile_notice import announce_compile
from sbhm.cli.options import RideOptions, SignalQuantity, Solver, Weighting
from sbhm.cli.output import console, print_json, print_notes, print_warnings
from sbhm.cli.records import assumed_units, record_spec


def ride_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Built-in model or a model .json file."),
    input_file: Path = typer.Option(
        ..., "--input", metavar="FILE",
        help="Cab-floor record CSV: first column time, then the signal; units from the header (time [ms], a [g]), "
        "else --unit, else SI [s, m/s^2] (the report says which it assumed).",
    ),
    quantity: SignalQuantity = typer.Option(
        SignalQuantity.acceleration, "--quantity", help="What the signal is: acceleration [m/s^2], velocity [m/s] or displacement [m]."
    ),
    column: Optional[str] = typer.Option(
        None, "--column", metavar="NAME", help="Signal column name (without its unit) when the CSV has several."
    ),
    unit: Optional[str] = typer.Option(
        None, "--unit", metavar="UNIT",
        help="The signal's unit when its header has none, e.g. g or m/s2; a header unit that contradicts it is an error.",
    ),
    seat: Optional[bool] = typer.Option(None, "--seat/--no-seat", help="Put a literature model on the default seat DOF."),
    solver: Solver = typer.Option(Solver.adaptive, "--solver", help="adaptive (default), euler or rk4."),
    dt: Optional[float] = typer.Option(None, "--dt", metavar="S", help="Fixed step [s] (default: the solver's)."),
    sample_rate: float = typer.Option(1000.0, "--sample-rate", metavar="HZ", help="Evaluation sampling rate [Hz], >= 250."),
    weighting: Weighting = typer.Option(Weighting.k, "--weighting", help="ISO 2631-1 weighting: k (vertical) or d (horizontal)."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON (RideReport.to_dict())."),
) -> None:
    """Run a measured cab-floor record through the model and report ISO 2631-1 metrics
    (a_w and MTVV [m/s^2], VDV [m/s^1.75], crest factor [-]) at the floor, the seat surface and
    the head, and the mean and r.m.s. section forces [N]."""
    run(RideOptions(
        model=model, input_file=input_file, quantity=quantity, column=column, unit=unit, seat=seat, solver=solver, dt=dt,
        sample_rate=sample_rate, weighting=weighting, as_json=as_json,
    ))


def run(o: RideOptions) -> None:
    import sbhm
    from sbhm.ride import ride

    spec = record_spec(o.input_file, o.quantity.value, o.column, o.unit, what="--input")
    model = sbhm.load_model(o.model, seat=o.seat)
    announce_compile(o.solver.value)
    with warnings.catch_warnings(record=True) as caught:  # printed once, as "warning:" lines
        warnings.simplefilter("always")
        report = ride(model, spec.excitation, solver=o.solver.value, dt=o.dt,  # type: ignore[arg-type]
                      sample_rate=o.sample_rate, weighting=o.weighting.value)  # type: ignore[arg-type]
    data = report.to_dict()
    found = list(dict.fromkeys(str(w.message) for w in caught))
    data["warnings"] = found
    notes = assumed_units(spec)
    if o.as_json:
        print_json(data)
        print_notes(notes, stderr=True)
    else:
        print_ride(data)
        print_notes(notes)
        print_warnings(found)  # with --json they are the payload's "warnings"


def print_ride(data: dict[str, Any]) -> None:
    """The metrics table (floor, seat, head) and the section force table."""
    from rich.table import Table

    out = console()
    out.print(f"{data['model']} · {data['duration_s']:g} s at {data['sample_rate_hz']:g} Hz · ISO 2631-1 W{data['weighting']}")
    table = Table(show_edge=False)
    for col in ("where", "a_w [m/s^2]", "MTVV [m/s^2]", "VDV [m/s^1.75]", "crest factor"):
        table.add_column(col, justify="left" if col == "where" else "right")
    for where in ("floor", "seat", "head"):
        m = data[where]
        table.add_row(where, f"{m['a_w_m_s2']:.4g}", f"{m['mtvv_m_s2']:.4g}", f"{m['vdv_m_s175']:.4g}", f"{m['crest_factor']:.3g}")
    out.print(table)
    forces = Table(show_edge=False)
    for col in ("section", "mean [N]", "r.m.s. about mean [N]", "max compression [N]", "max tension [N]"):
        forces.add_column(col, justify="left" if col == "section" else "right")
    for name, f in data["sections"].items():
        forces.add_row(name, f"{f['mean_N']:.1f}", f"{f['rms_N']:.1f}", f"{f['max_compression_N']:.1f}", f"{f['max_tension_N']:.1f}")
    out.print(forces)


__all__ = ["print_ride", "ride_command", "run"]
