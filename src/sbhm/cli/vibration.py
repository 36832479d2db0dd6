"""``sbhm modes`` and ``sbhm response``: the model linearised about its static
equilibrium (docs/frequency.md); the JSON is the library objects' ``to_dict()``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer

from sbhm.cli.options import ModesOptions, ResponseOptions, ResponseQuantity
from sbhm.cli.output import check_folder, console, json_writer, png_writer, print_json, report_written, write_folder

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.frequency import FrequencyResponse, Modes
    from sbhm.model import Model


def load_models(model: str, seat: Optional[bool]) -> "list[Model]":
    """The model named (or every built-in one for ``all``), on a seat if asked."""
    import sbhm

    names = list(sbhm.MODEL_NAMES) if model == "all" else [model]
    return [sbhm.load_model(n, seat=seat) for n in names]


# --------------------------------------------------------------------------- modes


def modes_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Built-in model or a model .json file."),
    seat: Optional[bool] = typer.Option(
        None, "--seat/--no-seat", help="Put a literature model on the default seat DOF (default: the model as published)."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the modes as JSON (Modes.to_dict())."),
) -> None:
    """Natural frequencies [Hz], mode shapes and damped modes (frequency [Hz], damping ratio [-];
    overdamped roots by decay rate [1/s]) of the model linearised about its static equilibrium,
    base held fixed."""
    run_modes(ModesOptions(model=model, seat=seat, as_json=as_json))


def run_modes(o: ModesOptions) -> None:
    from sbhm.frequency import modes

    result = modes(load_models(o.model, o.seat)[0])
    if o.as_json:
        print_json(result.to_dict())
    else:
        print_modes(result)


def print_modes(m: "Modes") -> None:
    """Undamped frequencies, one row per damped mode (by frequency), the overdamped roots
    once, and the mode shapes."""
    from rich.table import Table

    out = console()
    out.print(f"{m.model}: natural frequencies [Hz] (undamped, base fixed): "
              + ", ".join(f"{f:.3f}" for f in m.natural_frequencies_hz))
    table = Table(show_edge=False)
    table.add_column("damped mode")
    table.add_column("frequency [Hz]", justify="right")
    table.add_column("damping ratio [-]", justify="right")
    for i, d in enumerate(m.oscillatory, start=1):
        table.add_row(str(i), f"{d.frequency_hz:.3f}", f"{d.damping_ratio:.3f}")
    if m.overdamped:
        rates = ", ".join(f"{-d.eigenvalue.real:.4g}" for d in m.overdamped)
        table.add_row("overdamped", "-", f"decay rates {rates} 1/s")
    out.print(table)
    out.print("mode shapes (mass-normalised, per node): "
              + "; ".join(f"{n}: " + ", ".join(f"{x:.3g}" for x in v) for n, v in m.mode_shapes.items()))


# --------------------------------------------------------------------------- response


def response_command(
    model: str = typer.Option(
        ..., "--model", "-m", metavar="NAME|FILE|all", help="Built-in model, a model .json file, or 'all' built-in models."
    ),
    seat: Optional[bool] = typer.Option(
        None, "--seat/--no-seat",
        help="Put the literature models on the default seat DOF: the base is then the cab floor; without a seat it is the seat surface.",
    ),
    quantity: ResponseQuantity = typer.Option(
        ResponseQuantity.stht, "--quantity",
        help="stht: seat-to-head transmissibility [-]; apms: apparent mass [kg]; dpmi: driving-point impedance [N s/m].",
    ),
    fmin: float = typer.Option(0.5, "--fmin", metavar="HZ", help="Lowest frequency [Hz]."),
    fmax: float = typer.Option(20.0, "--fmax", metavar="HZ", help="Highest frequency [Hz]."),
    points: int = typer.Option(200, "--points", metavar="N", help="Number of frequencies [-], 2 to 100000."),
    log: bool = typer.Option(False, "--log", help="Logarithmically spaced frequencies, plotted on a log axis (default: linear)."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help="Folder for response.json and response.png."),
    as_json: bool = typer.Option(False, "--json", help="Print the response as JSON (FrequencyResponse.to_dict(); a list for --model all)."),
) -> None:
    """Frequency response to base motion of the model linearised about its static equilibrium:
    magnitude, phase [deg] and peak over a frequency grid [Hz]."""
    run_response(ResponseOptions(
        model=model, seat=seat, quantity=quantity, fmin=fmin, fmax=fmax, points=points, log=log, out=out, as_json=as_json,
    ))


def run_response(o: ResponseOptions) -> None:
    from sbhm.frequency import frequency_grid, frequency_response
    from sbhm.plotting import plot_responses

    check_folder("--out", o.out)
    grid = frequency_grid(o.fmin, o.fmax, o.points, log=o.log)
    responses = [frequency_response(m, grid, o.quantity.value) for m in load_models(o.model, o.seat)]
    payload = response_json(responses)
    written = write_folder("--out", o.out, {
        "response.json": json_writer(payload),
        "response.png": png_writer(lambda: plot_responses(responses, log=o.log)),
    }) if o.out is not None else []
    if o.as_json:
        print_json(payload)
    else:
        text = console()
        for r in responses:
            text.print(f"{r.model} ({r.at}): {r.quantity} peak {r.peak_magnitude:.4g} {r.unit} at {r.peak_frequency_hz:.3f} Hz")
    report_written(written, as_json=o.as_json)


def response_json(responses: "list[FrequencyResponse]") -> object:
    """One response's ``to_dict()``, or the list of them for several models."""
    dicts = [r.to_dict() for r in responses]
    return dicts if len(dicts) > 1 else dicts[0]


__all__ = ["load_models", "modes_command", "print_modes", "response_command", "response_json", "run_modes", "run_response"]
