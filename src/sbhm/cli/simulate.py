"""``sbhm simulate``: one run of a model under a base motion, its peak table and files.

The command builds the library objects (:func:`sbhm.load_model`, the excitation,
:func:`sbhm.simulate`, optionally :func:`sbhm.assess`) and prints what they return; every
value is checked there (README.md, "Command line")."""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import typer

from sbhm import excitation_spec
from sbhm.cli.assess import print_criteria
from sbhm.cli.compile_notice import announce_compile
from sbhm.cli.options import FileFormat, SignalQuantity, SimulateOptions, Solver, settle_value
from sbhm.cli.output import (
    Writer,
    check_folder,
    console,
    json_writer,
    png_writer,
    print_json,
    print_notes,
    print_warnings,
    report_written,
    write_folder,
)
from sbhm.cli.records import assumed_units

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.assessment import Assessment
    from sbhm.excitation_spec import ExcitationSpec
    from sbhm.model import Model
    from sbhm.result import Result

#: the sample interval [s] of the stored series when --output-dt is not given
DEFAULT_OUTPUT_DT = 1e-4


def simulate_command(
    model: str = typer.Option(
        ..., "--model", "-m", metavar="NAME|FILE",
        help="Built-in model (boileau-rakheja-1998, wan-schimmels-1995, sbhm; see `sbhm models`) or a model .json file.",
    ),
    seat: Optional[bool] = typer.Option(
        None, "--seat/--no-seat",
        help="Put the model on the seat DOF (default: the model's own form: literature models without, sbhm with).",
        show_default=False,
    ),
    seat_mass: Optional[float] = typer.Option(None, "--seat-mass", metavar="KG", help="Seat mass [kg] (implies --seat; default 12 kg)."),
    seat_stiffness: Optional[float] = typer.Option(
        None, "--seat-stiffness", metavar="N_PER_M", help="Seat base stiffness [N/m] (implies --seat; default 1e6 N/m)."
    ),
    seat_damping: Optional[float] = typer.Option(
        None, "--seat-damping", metavar="NS_PER_M", help="Seat base damping [N s/m] (implies --seat; default 2000 N s/m)."
    ),
    headroom: Optional[float] = typer.Option(
        None, "--headroom", metavar="M", help="Add a head-to-roof contact this far [m] above the head at the seated equilibrium."
    ),
    roof_stiffness: Optional[float] = typer.Option(
        None, "--roof-stiffness", metavar="N_PER_M", help="Roof contact stiffness [N/m] (needs --headroom; default 2e6 N/m)."
    ),
    roof_damping: Optional[float] = typer.Option(
        None, "--roof-damping", metavar="NS_PER_M", help="Roof contact damping [N s/m] (needs --headroom; default 500 N s/m)."
    ),
    belt: bool = typer.Option(False, "--belt", help="Add a snug lap belt (seat or base to pelvis; 1e5 N/m, 500 N s/m)."),
    excitation: str = typer.Option(
        "upthrow", "--excitation", "-e", metavar="upthrow|none|halfsine|sine|table|csv|SPEC",
        help="Base motion: upthrow (the paper's accident), none (base at rest), halfsine (shock pulse), "
        "sine (vibration), table (velocity table CSV: time [s], velocity [m/s]), csv (measured record, see --quantity), "
        "each set by the flags below; or a whole spec such as upthrow:peak_velocity=7,rise_time=0.03 or "
        "halfsine:peak=100,duration=0.01 (the grammar of calibration cases and study files).",
    ),
    peak_velocity: Optional[float] = typer.Option(
        None, "--peak-velocity", metavar="M_PER_S", help="Upthrow: peak base velocity [m/s] (default 10 m/s)."
    ),
    rise_time: Optional[float] = typer.Option(None, "--rise-time", metavar="S", help="Upthrow: throw (ramp) time [s] (default 0.020 s)."),
    flight_time: Optional[float] = typer.Option(
        None, "--flight-time", metavar="S", help="Upthrow: ballistic flight time [s] before the roof stop (default 0.050 s)."
    ),
    stop_time: Optional[float] = typer.Option(None, "--stop-time", metavar="S", help="Upthrow: roof-stop duration [s] (default 0.005 s)."),
    restitution: Optional[float] = typer.Option(
        None, "--restitution", metavar="E", help="Upthrow: coefficient of restitution [-] of the roof stop, 0..1 (default 0.3)."
    ),
    start: Optional[float] = typer.Option(
        None, "--start", metavar="S", help="Upthrow / halfsine: time [s] the base rests before the motion (default 0 s)."
    ),
    peak_acceleration: Optional[float] = typer.Option(
        None, "--peak-acceleration", metavar="M_PER_S2",
        help="Halfsine: peak base acceleration [m/s^2] (required for halfsine; upward positive).",
    ),
    pulse_duration: Optional[float] = typer.Option(
        None, "--pulse-duration", metavar="S", help="Halfsine: pulse duration [s] (required for halfsine)."
    ),
    amplitude: Optional[float] = typer.Option(
        None, "--amplitude", metavar="M_PER_S2", help="Sine: base acceleration amplitude [m/s^2] (required for sine)."
    ),
    frequency: Optional[float] = typer.Option(None, "--frequency", metavar="HZ", help="Sine: frequency [Hz] (required for sine)."),
    input_file: Optional[Path] = typer.Option(
        None, "--input", "-i", metavar="FILE",
        help="Table / csv: CSV file, first column time, then the signal; units from the header (time [ms], a [g]), "
        "else --unit, else SI [s, m/s^2, m/s, m] (the run says which it assumed).",
    ),
    quantity: Optional[SignalQuantity] = typer.Option(
        None, "--quantity",
        help="Csv: what the signal is: acceleration [m/s^2] (default), velocity [m/s] or displacement [m].",
    ),
    column: Optional[str] = typer.Option(
        None, "--column", metavar="NAME", help="Table / csv: the signal column's name (without its unit) when the file has several."
    ),
    unit: Optional[str] = typer.Option(
        None, "--unit", metavar="UNIT",
        help="Table / csv: the signal's unit when its header has none, e.g. g or m/s2, mm/s, mm; a header unit that "
        "contradicts it is an error.",
    ),
    duration: float = typer.Option(0.5, "--duration", "-d", metavar="S", help="Length [s] of the reported window after settling."),
    solver: Solver = typer.Option(
        Solver.adaptive, "--solver",
        help="adaptive (default: Dormand-Prince 5(4), error controlled), euler (the paper's explicit Euler, dt 1e-5 s) "
        "or rk4 (dt 1e-4 s).",
    ),
    dt: Optional[float] = typer.Option(
        None, "--dt", metavar="S", help="Fixed step [s] for euler / rk4 (refused above the stability bound; default: the solver's)."
    ),
    settle: str = typer.Option(
        "static", "--settle", metavar="static|S",
        help="Initial state: static (static equilibrium at rest) or a time [s] of gravity alone from the unstressed state (the paper: 3).",
    ),
    output_dt: Optional[float] = typer.Option(
        None, "--output-dt", metavar="S",
        help="Sample interval [s] of the written time series (default 1e-4 s; peaks always use every step).",
    ),
    out: Optional[Path] = typer.Option(
        None, "--out", "-o", metavar="DIR",
        help="Write timeseries.csv (or .parquet), peaks.json and forces.png into this folder (created; nothing is written on error).",
    ),
    file_format: Optional[FileFormat] = typer.Option(
        None, "--format", help="Time-series file format for --out: csv (default) or parquet."
    ),
    as_json: bool = typer.Option(
        False, "--json", help="Print only the peak table as JSON (forces [N], times [s]) on stdout."
    ),
    assess: bool = typer.Option(
        False, "--assess",
        help="Also judge injury: DRI, lumbar compression, upper-neck tension/compression, HIC15/HIC36 (and ISO 2631-1 VDV "
        "for runs of 1 s or more); --json gains \"criteria\", --out gains criteria.json and assessment.png.",
    ),
    no_filter: bool = typer.Option(
        False, "--no-filter", help="With --assess: do not apply the SAE J211 channel-class filters before the criteria."
    ),
    report: bool = typer.Option(
        False, "--report", help="With --out: also write report.html, one self-contained HTML report of the run (as `sbhm report DIR`)."
    ),
) -> None:
    """Simulate one run and print the peak section forces [N] (compression positive; times [ms]).

    Exit codes: 0 success; 2 bad input (one "error:" line on stderr, nothing written);
    1 the run diverged (the state became non-finite) or sbhm failed internally.
    """
    run(SimulateOptions(
        model=model, seat=seat, seat_mass=seat_mass, seat_stiffness=seat_stiffness, seat_damping=seat_damping,
        headroom=headroom, roof_stiffness=roof_stiffness, roof_damping=roof_damping, belt=belt,
        excitation=excitation, peak_velocity=peak_velocity, rise_time=rise_time, flight_time=flight_time,
        stop_time=stop_time, restitution=restitution, start=start, peak_acceleration=peak_acceleration,
        pulse_duration=pulse_duration, amplitude=amplitude, frequency=frequency, input_file=input_file,
        quantity=quantity, column=column, unit=unit, duration=duration, solver=solver, dt=dt, settle=settle,
        output_dt=output_dt, out=out, file_format=file_format, as_json=as_json, assess=assess, no_filter=no_filter, report=report,
    ))


def run(o: SimulateOptions) -> None:
    """The command: check the flags, build the run, simulate, write, print."""
    o.check()
    check_folder("--out", o.out)
    settle = settle_value(o.settle)
    model = build_model(o)
    spec = excitation_spec.parse(o.excitation_spec(), what="--excitation")
    exc, label, notes = spec.excitation, excitation_label(spec), assumed_units(spec)

    import sbhm

    announce_compile(o.solver.value)
    t0 = time.perf_counter()
    with warnings.catch_warnings():  # the run's warnings are in res.warnings: printed once below
        warnings.simplefilter("ignore")
        res = sbhm.simulate(
            model, exc, duration=o.duration, solver=o.solver.value, dt=o.dt, settle=settle,
            # without --out or --assess only the peaks are needed: store no series
            output_dt=(o.output_dt if o.output_dt is not None else DEFAULT_OUTPUT_DT) if o.keeps_series else None,
        )
    wall = time.perf_counter() - t0
    assessment = sbhm.assess(res, filter=not o.no_filter) if o.assess else None
    written = []
    if o.out is not None:
        files = writers(res, o.file_format or FileFormat.csv, assessment)
        files.update(run_files(o, model, spec, res, assessment, settle))
        written = write_folder("--out", o.out, files)

    if o.as_json:
        payload = res.peaks_dict()
        if assessment is not None:
            payload.update(assessment.to_dict())
        print_json(payload)
        print_notes(notes, stderr=True)
    else:
        print_run(model, label, res, wall)
        if assessment is not None:
            print_criteria(assessment)
        print_notes(notes)
        print_warnings(res.warnings)  # with --json they are the payload's "warnings"
    report_written(written, as_json=o.as_json)


def build_model(o: SimulateOptions) -> "Model":
    """The model with the attachments the flags ask for."""
    import sbhm

    seat_fields = o.seat_fields()
    seat: Any = sbhm.Seat(**seat_fields) if seat_fields else o.seat
    roof = sbhm.Roof(o.headroom, **o.roof_fields()) if o.headroom is not None else None
    return sbhm.load_model(o.model, seat=seat, headroom=o.headroom, roof=roof, belt=o.belt)


def excitation_label(spec: "ExcitationSpec") -> str:
    """The excitation as the header line names it (``upthrow 10 m/s``, ``velocity table vel.csv``)."""
    p, exc = spec.params, spec.excitation
    if spec.kind == "halfsine":
        return f"half-sine {float(p['peak']):g} m/s^2, {float(p['duration']) * 1e3:g} ms"
    if spec.kind == "sine":
        return f"sine {float(p['amplitude']):g} m/s^2 at {float(p['frequency']):g} Hz"
    if spec.kind == "table":
        return f"velocity table {Path(str(p['file'])).name}"
    if spec.kind == "csv":
        return f"{p.get('quantity', SignalQuantity.acceleration.value)} record {Path(str(p['file'])).name}"
    return exc.label


def writers(res: "Result", fmt: FileFormat, assessment: "Assessment | None") -> dict[str, Writer]:
    """The files of ``simulate --out`` by name (the run figure: the event cropped, base
    motion above, limit lines and peak marks, :func:`sbhm.plotting.plot_run`)."""
    from sbhm.plotting import plot_run

    files: dict[str, Writer] = {
        f"timeseries.{fmt.value}": res.save,
        "peaks.json": res.save_peaks,
        "forces.png": png_writer(lambda: plot_run(res, criteria=None if assessment is None else assessment.criteria)),
    }
    if assessment is not None:
        files["criteria.json"] = json_writer(assessment.to_dict())
        files["assessment.png"] = png_writer(assessment.plot)
    return files


def run_files(
    o: SimulateOptions, model: "Model", spec: Any, res: "Result", assessment: "Assessment | None", settle: Any
) -> dict[str, Writer]:
    """``run.json`` (what was run: :func:`sbhm.report.run_record`) and, with ``--report``,
    ``report.html``; written after the other files, into the same temporary folder (the
    report is rendered from them)."""
    import sbhm
    from sbhm.report import render_run, run_record

    seat = sbhm.Seat(**o.seat_fields()) if o.seat_fields() else o.seat
    roof = sbhm.Roof(o.headroom, **o.roof_fields()) if o.headroom is not None and o.roof_fields() else None
    record = run_record(
        model, spec.excitation, res, model_source=o.model, excitation_kind=spec.kind, excitation_parameters=dict(spec.params),
        excitation_label=excitation_label(spec), seat=seat, headroom=o.headroom, roof=roof, belt=o.belt,
        duration=o.duration, settle=settle, output_dt=o.output_dt if o.output_dt is not None else DEFAULT_OUTPUT_DT,
        assessment=assessment, filtered=None if assessment is None else not o.no_filter,
        input_files={"excitation": str(o.input_file)} if o.input_file is not None else None,
    )
    files: dict[str, Writer] = {"run.json": json_writer(record)}
    if o.report:
        files["report.html"] = lambda path: render_run(path.parent, path)
    return files


def print_run(model: "Model", label: str, res: "Result", wall: float) -> None:
    """The header line (model, excitation, solver, steps, wall time) and the peak table."""
    from rich.table import Table

    info = res.solver
    step = f" dt={info.dt:g} s" if info.dt is not None else ""
    steps = f"{info.steps:,}".replace(",", " ")
    header = f"{model.description or model.name} · {label} · {info.method}{step} · {steps} steps · {wall:.3g} s"
    out = console()
    out.print(header, soft_wrap=True)
    table = Table(show_edge=False)
    table.add_column("section")
    for title in ("max compression [N]", "at [ms]", "max tension [N]", "at [ms]"):
        table.add_column(title, justify="right")
    for name, pk in res.peaks("sections").items():
        table.add_row(
            name,
            f"{pk.max_compression_N:.1f}",
            f"{pk.t_max_compression_s * 1e3:.2f}",
            f"{pk.max_tension_N:.1f}",
            f"{pk.t_max_tension_s * 1e3:.2f}",
        )
    out.print(table)


__all__ = ["build_model", "excitation_label", "print_run", "run", "simulate_command", "writers"]
