"""The ``sbhm`` command line (README.md).

    sbhm models [--json]
    sbhm simulate --model sbhm --peak-velocity 10 --out run1

Every bad input ends with exit code 2 and one sentence on stderr that starts with
``error:``, and nothing is written; a run that diverges ends with exit code 1. Heavy
modules (pandas, matplotlib) are imported only by the commands that need them.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
import time
import warnings
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, NoReturn, Optional

import typer
from typer.core import TyperGroup

from sbhm.report.commands import report_cli

try:  # typer >= 0.2x vendors click as typer._click; older releases use click itself
    from typer._click.exceptions import ClickException
except ImportError:  # pragma: no cover - depends on the installed typer
    from click.exceptions import ClickException  # type: ignore[no-redef]

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.excitation import Excitation
    from sbhm.model import Model
    from sbhm.result import Result

#: exit codes: 2 bad input (also what click uses for usage errors), 1 a diverged run
EXIT_INPUT = 2
EXIT_DIVERGED = 1


class _CliError(Exception):
    """A bad command line, reported as one sentence and exit code 2."""


class _Group(TyperGroup):
    """The app's group: usage errors (unknown option, bad choice, missing value) are
    reported like every other input error, as one ``error:`` line on stderr (exit 2),
    instead of a usage box."""

    def main(  # type: ignore[override]
        self,
        args: Any = None,
        prog_name: Optional[str] = None,
        complete_var: Optional[str] = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `sbhm`: show the help
                exc.show()
            else:
                _say_error(exc.format_message())
            sys.exit(exc.exit_code)
        except (typer.Abort, KeyboardInterrupt):
            sys.stderr.write("error: aborted\n")
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=_Group,
    name="sbhm",
    help=(
        "Seated-operator vertical shock and vibration with lumped-mass human models. "
        "SI units throughout: m, s, kg, N; forces are compression positive."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class ExcitationKind(str, Enum):
    upthrow = "upthrow"
    none = "none"
    halfsine = "halfsine"
    sine = "sine"
    table = "table"
    csv = "csv"


class SolverKind(str, Enum):
    euler = "euler"
    rk4 = "rk4"
    adaptive = "adaptive"


class Quantity(str, Enum):
    acceleration = "acceleration"
    velocity = "velocity"
    displacement = "displacement"


class FileFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


# --------------------------------------------------------------------------- helpers


def _say_error(message: str) -> None:
    """One line on stderr: ``error: <sentence>``."""
    text = " ".join(str(message).split())  # one line, whatever the message held
    if text.lower().startswith("error: "):
        text = text[7:]
    text = text.replace(": Value error, ", ": ")  # typer's wording for a bad choice
    if text and not text.endswith((".", "!", "?")):
        text += "."
    sys.stderr.write(f"error: {text}\n")
    sys.stderr.flush()


def _fail(message: str) -> NoReturn:
    raise _CliError(message)


def _number(flag: str, value: Optional[float], unit: str, *, minimum: Optional[float] = 0.0,
            strict: bool = True, maximum: Optional[float] = None) -> None:
    """Check a numeric option: finite and within range; messages name the flag and unit."""
    if value is None:
        return
    u = f" {unit}" if unit else ""
    if not math.isfinite(value):
        _fail(f"{flag} must be a finite number{f' (in {unit})' if unit else ''}, got {value}")
    if minimum is not None:
        if strict and not value > minimum:
            _fail(f"{flag} must be > {minimum:g}{u}, got {value:g}")
        if not strict and not value >= minimum:
            _fail(f"{flag} must be >= {minimum:g}{u}, got {value:g}")
    if maximum is not None and value > maximum:
        _fail(f"{flag} must be <= {maximum:g}{u}, got {value:g}")


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _fmt_list(values: list[float]) -> str:
    return "[" + ", ".join(_fmt(v) for v in values) + "]"


def _console(stderr: bool = False):  # type: ignore[no-untyped-def]
    from rich.console import Console

    # markup off: unit brackets such as "[N]" must print as they are; off a terminal
    # (a pipe, a file) rich would assume 80 columns and wrap the tables, so allow 120
    stream = sys.stderr if stderr else sys.stdout
    width = None if stream.isatty() else 120
    return Console(stderr=stderr, markup=False, highlight=False, emoji=False, width=width)


# --------------------------------------------------------------------------- models


_SPRING_FIELDS = {
    "k": ("k", "N/m"),
    "deflection": ("deflection", "m"),
    "force": ("force", "N"),
    "stiffness": ("stiffness", "N/m"),
}
_LAW_FIELDS = {
    "damping": ("c", "N s/m"),
    "gap": ("gap", "m"),
    "slack": ("slack", "m"),
    "stiffness": ("k_e", "N/m"),
    "crush_force": ("F_c", "N"),
    "stroke": ("s_max", "m"),
    "bottoming_stiffness": ("k_b", "N/m"),
}


def _describe_value(label: str, unit: str, value: Any) -> str:
    if isinstance(value, list):
        return f"{label} [{unit}] = {_fmt_list(value)}"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{label} = {_fmt(value)} {unit}".rstrip()
    return f"{label} = {value}"


def _describe_element(d: dict[str, Any]) -> tuple[str, str]:
    """(law, parameters) of an element's ``to_dict()`` form, with units."""
    kind = str(d.get("type", "?"))
    parts: list[str] = []
    law = kind
    spring = d.get("spring")
    if isinstance(spring, dict):
        law = f"{kind} / {spring.get('law', '?')}"
        for key, value in spring.items():
            if key == "law":
                continue
            label, unit = _SPRING_FIELDS.get(key, (key, ""))
            parts.append(_describe_value(label, unit, value))
    for key, value in d.items():
        if key in ("name", "lower", "upper", "type", "spring", "after_settle"):
            continue
        label, unit = _LAW_FIELDS.get(key, (key, ""))
        parts.append(_describe_value(label, unit, value))
    if d.get("after_settle"):
        parts.append("acts from t = 0 (after settling)")
    return law, "; ".join(parts)


@app.command("models")
def models_command(
    as_json: bool = typer.Option(
        False, "--json", help="Print a JSON list of the models' full definitions (Model.to_dict()) instead of tables."
    ),
) -> None:
    """List the built-in models: DOF, masses in kg, elements (laws and parameters in SI units: N/m, N s/m, m, N), sections and citations."""
    try:
        import sbhm

        models = [sbhm.load_model(name) for name in sbhm.MODEL_NAMES]
    except ValueError as exc:  # pragma: no cover - built-ins are valid
        _say_error(str(exc))
        raise typer.Exit(EXIT_INPUT) from None
    if as_json:
        typer.echo(json.dumps([m.to_dict() for m in models], indent=2))
        return
    _print_models(models)


def _print_models(models: list["Model"]) -> None:
    from rich.table import Table

    console = _console()
    for model in models:
        d = model.to_dict()
        console.rule(f"{d['name']}", style="bold")
        console.print(d["description"])
        console.print(f"DOF: {d['dof']} · total mass {model.total_mass:.4g} kg")
        nodes = Table(title=None, show_edge=False)
        nodes.add_column("node")
        nodes.add_column("mass [kg]", justify="right")
        for n in d["nodes"]:
            nodes.add_row(n["name"], _fmt(n["mass"]))
        console.print(nodes)
        elements = Table(show_edge=False)
        elements.add_column("element")
        elements.add_column("lower → upper")
        elements.add_column("law")
        elements.add_column("parameters")
        for e in d["elements"]:
            law, params = _describe_element(e)
            elements.add_row(e["name"], f"{e['lower']} → {e['upper']}", law, params)
        console.print(elements)
        sections = ", ".join(f"{name} = {' + '.join(els)}" for name, els in d["sections"].items())
        console.print(f"sections (force = sum of element forces [N]): {sections}")
        console.print(f"citation: {d['citation']}")
        console.print()


# --------------------------------------------------------------------------- simulate

#: options that only one excitation (or a few) reads: flag -> excitations
_EXCITATION_OPTIONS: dict[str, tuple[str, ...]] = {
    "--peak-velocity": ("upthrow",),
    "--rise-time": ("upthrow",),
    "--flight-time": ("upthrow",),
    "--stop-time": ("upthrow",),
    "--restitution": ("upthrow",),
    "--start": ("upthrow", "halfsine"),
    "--peak-acceleration": ("halfsine",),
    "--pulse-duration": ("halfsine",),
    "--amplitude": ("sine",),
    "--frequency": ("sine",),
    "--input": ("table", "csv"),
    "--column": ("table", "csv"),
    "--quantity": ("csv",),
}


@app.command("simulate")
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
    seat_mass: Optional[float] = typer.Option(None, "--seat-mass", metavar="KG", help="Seat mass in kg (implies --seat; default 12 kg)."),
    seat_stiffness: Optional[float] = typer.Option(
        None, "--seat-stiffness", metavar="N_PER_M", help="Seat base stiffness in N/m (implies --seat; default 1e6 N/m)."
    ),
    seat_damping: Optional[float] = typer.Option(
        None, "--seat-damping", metavar="NS_PER_M", help="Seat base damping in N s/m (implies --seat; default 2000 N s/m)."
    ),
    headroom: Optional[float] = typer.Option(
        None, "--headroom", metavar="M", help="Add a head-to-roof contact this many m above the head at the seated equilibrium."
    ),
    roof_stiffness: Optional[float] = typer.Option(
        None, "--roof-stiffness", metavar="N_PER_M", help="Roof contact stiffness in N/m (needs --headroom; default 2e6 N/m)."
    ),
    roof_damping: Optional[float] = typer.Option(
        None, "--roof-damping", metavar="NS_PER_M", help="Roof contact damping in N s/m (needs --headroom; default 500 N s/m)."
    ),
    belt: bool = typer.Option(False, "--belt", help="Add a snug lap belt (seat or base to pelvis; 1e5 N/m, 500 N s/m)."),
    excitation: ExcitationKind = typer.Option(
        ExcitationKind.upthrow, "--excitation", "-e",
        help="Base motion: upthrow (the paper's accident), none (base at rest), halfsine (shock pulse), "
        "sine (vibration), table (velocity table CSV: time s, velocity m/s), csv (measured record, see --quantity).",
    ),
    peak_velocity: Optional[float] = typer.Option(None, "--peak-velocity", metavar="M_PER_S", help="Upthrow: peak base velocity in m/s (default 10 m/s)."),
    rise_time: Optional[float] = typer.Option(None, "--rise-time", metavar="S", help="Upthrow: throw (ramp) time in s (default 0.020 s)."),
    flight_time: Optional[float] = typer.Option(None, "--flight-time", metavar="S", help="Upthrow: ballistic flight time in s before the roof stop (default 0.050 s)."),
    stop_time: Optional[float] = typer.Option(None, "--stop-time", metavar="S", help="Upthrow: roof-stop duration in s (default 0.005 s)."),
    restitution: Optional[float] = typer.Option(None, "--restitution", metavar="E", help="Upthrow: coefficient of restitution of the roof stop, 0..1 (default 0.3)."),
    start: Optional[float] = typer.Option(None, "--start", metavar="S", help="Upthrow / halfsine: time in s the base rests before the motion (default 0 s)."),
    peak_acceleration: Optional[float] = typer.Option(
        None, "--peak-acceleration", metavar="M_PER_S2", help="Halfsine: peak base acceleration in m/s^2 (required for halfsine; upward positive)."
    ),
    pulse_duration: Optional[float] = typer.Option(None, "--pulse-duration", metavar="S", help="Halfsine: pulse duration in s (required for halfsine)."),
    amplitude: Optional[float] = typer.Option(None, "--amplitude", metavar="M_PER_S2", help="Sine: base acceleration amplitude in m/s^2 (required for sine)."),
    frequency: Optional[float] = typer.Option(None, "--frequency", metavar="HZ", help="Sine: frequency in Hz (required for sine)."),
    input_file: Optional[Path] = typer.Option(
        None, "--input", "-i", metavar="FILE",
        help="Table / csv: CSV file, first column time in s, then the signal in SI units (optional header row).",
    ),
    quantity: Optional[Quantity] = typer.Option(
        None, "--quantity", help="Csv: what the signal is: acceleration in m/s^2 (default), velocity in m/s or displacement in m."
    ),
    column: Optional[str] = typer.Option(None, "--column", metavar="NAME", help="Table / csv: the signal column's header name when the file has several."),
    duration: float = typer.Option(0.5, "--duration", "-d", metavar="S", help="Length in s of the reported window after settling."),
    solver: SolverKind = typer.Option(
        SolverKind.euler, "--solver",
        help="euler (the paper's explicit Euler, dt 1e-5 s), rk4 (dt 1e-4 s) or adaptive (Dormand-Prince 5(4), error controlled).",
    ),
    dt: Optional[float] = typer.Option(
        None, "--dt", metavar="S", help="Fixed step in s for euler / rk4 (refused above the stability bound; default: the solver's)."
    ),
    settle: str = typer.Option(
        "static", "--settle", metavar="static|S",
        help="Initial state: static (static equilibrium at rest) or a number of s of gravity alone from the unstressed state (the paper: 3).",
    ),
    output_dt: Optional[float] = typer.Option(
        None, "--output-dt", metavar="S", help="Sample interval in s of the written time series (default 1e-4 s; peaks always use every step)."
    ),
    out: Optional[Path] = typer.Option(
        None, "--out", "-o", metavar="DIR",
        help="Write timeseries.csv (or .parquet), peaks.json and forces.png into this folder (created; nothing is written on error).",
    ),
    file_format: Optional[FileFormat] = typer.Option(
        None, "--format", help="Time-series file format for --out: csv (default) or parquet."
    ),
    as_json: bool = typer.Option(
        False, "--json", help="Print only the peak table as JSON (forces in N, times in s) on stdout."
    ),
    assess: bool = typer.Option(
        False, "--assess",
        help="Also judge injury: DRI, lumbar compression, upper-neck tension/compression, HIC15/HIC36 (and ISO 2631-1 VDV for runs of 1 s or more); --json gains \"criteria\", --out gains criteria.json and assessment.png.",
    ),
    no_filter: bool = typer.Option(
        False, "--no-filter", help="With --assess: do not apply the SAE J211 channel-class filters before the criteria."
    ),
    report: bool = typer.Option(
        False, "--report", help="With --out: also write report.html, one self-contained HTML report of the run (as `sbhm report DIR`)."
    ),
) -> None:
    """Simulate one run and print the peak section forces (N, compression positive; times in ms).

    Exit codes: 0 success; 2 bad input (one "error:" line on stderr, nothing written); 1 the run diverged (the state became non-finite) or sbhm failed internally.
    """
    options = dict(locals())

    def run() -> tuple[Any, ...]:
        if report and out is None:
            _fail("--report needs --out DIR (the report is written there as report.html)")
        plan = _plan(options)
        res, wall = _run(plan)
        assessment = _assess(res, not no_filter) if assess else None
        fmt = (file_format or FileFormat.csv).value
        extra = _run_files(options, plan, res, assessment) if out is not None else {}
        written = _write_outputs(res, out, fmt, assessment, extra) if out is not None else []
        return plan, res, wall, assessment, written

    plan, res, wall, assessment, written = _guarded(run)

    wrote = "wrote " + ", ".join(str(p) for p in written) if written else ""
    if as_json:
        payload = res.peaks_dict()
        if assessment is not None:
            payload.update(assessment.to_dict())
        typer.echo(json.dumps(payload, indent=2))
        if wrote:
            sys.stderr.write(wrote + "\n")
        return
    _print_run(plan, res, wall)
    if assessment is not None:
        _print_criteria(assessment)
    if wrote:
        _console().print(wrote, soft_wrap=True)


def _report(exc: Exception) -> int:
    """Print one ``error:`` line for ``exc``; return the exit code."""
    from sbhm.errors import DivergenceError

    if os.environ.get("SBHM_DEBUG"):
        import traceback

        traceback.print_exc()
    if isinstance(exc, DivergenceError):
        _say_error(str(exc))
        return EXIT_DIVERGED
    if isinstance(exc, ValueError):  # InputError and other value checks of the library
        _say_error(str(exc))
        return EXIT_INPUT
    if isinstance(exc, OSError):
        what = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        _say_error(f"cannot use{what}: {exc.strerror or exc}")
        return EXIT_INPUT
    _say_error(
        f"unexpected failure ({type(exc).__name__}: {exc}); this is a bug in sbhm, "
        "rerun with SBHM_DEBUG=1 to see the traceback"
    )
    return 1


class _Plan:
    """What the command line asks for, checked, with the library objects built."""

    def __init__(self, model: "Model", excitation: "Excitation", exc_label: str, kwargs: dict[str, Any]) -> None:
        self.model = model
        self.excitation = excitation
        self.exc_label = exc_label
        self.kwargs = kwargs


def _plan(o: dict[str, Any]) -> _Plan:
    """Check the options (cheap checks first, before any file is read) and build the run."""
    exc_kind: str = o["excitation"].value
    solver: str = o["solver"].value

    # options that the chosen excitation does not read
    for flag, kinds in _EXCITATION_OPTIONS.items():
        key = flag[2:].replace("-", "_")
        key = "input_file" if key == "input" else key
        if o[key] is not None and exc_kind not in kinds:
            needs = " or ".join(kinds)
            _fail(f"{flag} applies only to --excitation {needs}, not {exc_kind}")

    # numbers
    _number("--seat-mass", o["seat_mass"], "kg")
    _number("--seat-stiffness", o["seat_stiffness"], "N/m")
    _number("--seat-damping", o["seat_damping"], "N s/m", strict=False)
    _number("--headroom", o["headroom"], "m", strict=False)
    _number("--roof-stiffness", o["roof_stiffness"], "N/m")
    _number("--roof-damping", o["roof_damping"], "N s/m", strict=False)
    _number("--peak-velocity", o["peak_velocity"], "m/s")
    _number("--rise-time", o["rise_time"], "s")
    _number("--flight-time", o["flight_time"], "s", strict=False)
    _number("--stop-time", o["stop_time"], "s")
    _number("--restitution", o["restitution"], "", strict=False, maximum=1.0)
    _number("--start", o["start"], "s", strict=False)
    _number("--peak-acceleration", o["peak_acceleration"], "m/s^2", minimum=None)
    _number("--pulse-duration", o["pulse_duration"], "s")
    _number("--amplitude", o["amplitude"], "m/s^2", strict=False)
    _number("--frequency", o["frequency"], "Hz")
    _number("--duration", o["duration"], "s")
    _number("--dt", o["dt"], "s")
    _number("--output-dt", o["output_dt"], "s")
    if o["dt"] is not None and solver == "adaptive":
        _fail("--dt applies to the fixed-step solvers euler and rk4; the adaptive solver chooses its own steps")
    settle: Any = o["settle"].strip()
    if settle != "static":
        try:
            settle = float(settle)
        except ValueError:
            _fail(f"--settle must be 'static' or a number of seconds >= 0, got {o['settle']!r}")
        _number("--settle", settle, "s", strict=False)

    # attachments
    seat_kw = {k: v for k, v in (("mass", o["seat_mass"]), ("stiffness", o["seat_stiffness"]), ("damping", o["seat_damping"])) if v is not None}
    if o["seat"] is False and seat_kw:
        _fail("--no-seat contradicts --seat-mass / --seat-stiffness / --seat-damping, which put the model on a seat")
    roof_kw = {k: v for k, v in (("stiffness", o["roof_stiffness"]), ("damping", o["roof_damping"])) if v is not None}
    if roof_kw and o["headroom"] is None:
        _fail("--roof-stiffness and --roof-damping need --headroom (the gap in m between head and roof)")
    if exc_kind == "halfsine" and (o["peak_acceleration"] is None or o["pulse_duration"] is None):
        _fail("--excitation halfsine needs --peak-acceleration (m/s^2) and --pulse-duration (s)")
    if exc_kind == "sine" and (o["amplitude"] is None or o["frequency"] is None):
        _fail("--excitation sine needs --amplitude (m/s^2) and --frequency (Hz)")
    if exc_kind in ("table", "csv") and o["input_file"] is None:
        _fail(f"--excitation {exc_kind} needs --input FILE (a CSV file: time in s, then the signal)")
    out: Optional[Path] = o["out"]
    if out is None:
        for flag, key in (("--format", "file_format"), ("--output-dt", "output_dt")):
            if o[key] is not None and not (key == "output_dt" and o["assess"]):
                _fail(f"{flag} applies only with --out DIR (the time series is written only there) or --assess")
    else:
        _check_out(out)
    if o["no_filter"] and not o["assess"]:
        _fail("--no-filter applies only with --assess")

    import sbhm

    seat_arg: Any = sbhm.Seat(**seat_kw) if seat_kw else o["seat"]
    roof = sbhm.Roof(o["headroom"], **roof_kw) if o["headroom"] is not None else None
    with _text_file("--model", o["model"]):
        model = sbhm.load_model(o["model"], seat=seat_arg, headroom=o["headroom"], roof=roof, belt=o["belt"])
    with _text_file("--input", o["input_file"]):
        exc, label = _excitation(o, exc_kind)

    kwargs: dict[str, Any] = {
        "duration": o["duration"],
        "solver": solver,
        "dt": o["dt"],
        "settle": settle,
        # without --out or --assess only the peaks are needed: store no series
        "output_dt": (o["output_dt"] if o["output_dt"] is not None else 1e-4) if out is not None or o["assess"] else None,
    }
    return _Plan(model, exc, label, kwargs)


@contextmanager
def _text_file(flag: str, path: Any) -> Iterator[None]:
    """Turn a failed UTF-8 decode of the file given by ``flag`` into one sentence."""
    try:
        yield
    except UnicodeDecodeError:
        _fail(f"{flag} {path} is not a UTF-8 text file")


def _excitation(o: dict[str, Any], kind: str) -> tuple["Excitation", str]:
    """The base motion and its label for the header line."""
    import sbhm
    from sbhm.excitation import read_signal_csv

    if kind == "upthrow":
        keys = ("peak_velocity", "rise_time", "flight_time", "stop_time", "restitution", "start")
        up = sbhm.upthrow(**{k: o[k] for k in keys if o[k] is not None})  # unset: the library's defaults
        return up, up.label
    if kind == "none":
        still = sbhm.no_motion()
        return still, still.label
    if kind == "halfsine":
        pulse = sbhm.half_sine(o["peak_acceleration"], o["pulse_duration"], o["start"] or 0.0)
        return pulse, f"half-sine {pulse.peak:g} m/s^2, {pulse.duration * 1e3:g} ms"
    if kind == "sine":
        vib = sbhm.sine(o["amplitude"], o["frequency"])
        return vib, f"sine {vib.amplitude:g} m/s^2 at {vib.frequency:g} Hz"
    name = Path(o["input_file"]).name
    if kind == "table":
        t, v = read_signal_csv(o["input_file"], o["column"])
        return sbhm.velocity_table(t, v), f"velocity table {name}"
    q = (o["quantity"] or Quantity.acceleration).value
    return sbhm.from_csv(o["input_file"], q, o["column"]), f"{q} record {name}"


def _check_out(out: Path) -> None:
    """Refuse an unusable --out before anything runs."""
    if out.exists() and not out.is_dir():
        _fail(f"--out {out} exists and is not a folder")
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        _fail(f"--out {out}: {parent} is not a folder")


def _run(plan: _Plan) -> tuple["Result", float]:
    import sbhm

    t0 = time.perf_counter()
    res = sbhm.simulate(plan.model, plan.excitation, **plan.kwargs)
    return res, time.perf_counter() - t0


def _write_outputs(res: "Result", out: Path, fmt: str, assessment: Any = None, extra: Optional[dict[str, Any]] = None) -> list[Path]:
    """The files of ``simulate --out``, written atomically (see :func:`_write_atomic`);
    ``extra`` writers run last, when the others are in the temporary folder."""
    writers: dict[str, Any] = {
        f"timeseries.{fmt}": res.save,
        "peaks.json": res.save_peaks,
        "forces.png": lambda path: _save_png(res.plot(), path),
    }
    if assessment is not None:
        writers["criteria.json"] = lambda path: path.write_text(json.dumps(assessment.to_dict(), indent=2) + "\n")
        writers["assessment.png"] = lambda path: _save_png(assessment.plot(), path)
    writers.update(extra or {})
    return _write_atomic(out, writers)


#: simulate options -> the excitation constructor's parameter names (for run.json)
_EXCITATION_PARAMETERS: dict[str, dict[str, str]] = {
    "upthrow": {k: k for k in ("peak_velocity", "rise_time", "flight_time", "stop_time", "restitution", "start")},
    "halfsine": {"peak_acceleration": "peak", "pulse_duration": "duration", "start": "start"},
    "sine": {"amplitude": "amplitude", "frequency": "frequency"},
    "table": {"input_file": "input", "column": "column"},
    "csv": {"input_file": "input", "column": "column", "quantity": "quantity"},
}


def _run_files(o: dict[str, Any], plan: _Plan, res: "Result", assessment: Any) -> dict[str, Any]:
    """``run.json`` (what was run: :func:`sbhm.report.run_record`) and, with --report,
    ``report.html`` (rendered from the other files, in the temporary folder)."""
    import sbhm
    from sbhm.report import render_run, run_record

    kind = o["excitation"].value
    params = {lib: (o[opt].value if isinstance(o[opt], Enum) else o[opt]) for opt, lib in _EXCITATION_PARAMETERS.get(kind, {}).items()}
    if kind == "csv" and params["quantity"] is None:
        params["quantity"] = Quantity.acceleration.value
    seat_kw = {k: o[f"seat_{k}"] for k in ("mass", "stiffness", "damping") if o[f"seat_{k}"] is not None}
    roof_kw = {k: o[f"roof_{k}"] for k in ("stiffness", "damping") if o[f"roof_{k}"] is not None}
    record = run_record(
        plan.model, plan.excitation, res, model_source=o["model"], excitation_kind=kind, excitation_parameters=params,
        excitation_label=plan.exc_label, seat=sbhm.Seat(**seat_kw) if seat_kw else o["seat"], headroom=o["headroom"],
        roof=sbhm.Roof(o["headroom"], **roof_kw) if roof_kw else None, belt=o["belt"],
        duration=plan.kwargs["duration"], settle=plan.kwargs["settle"], output_dt=plan.kwargs["output_dt"],
        assessment=assessment, filtered=None if assessment is None else not o["no_filter"],
        input_files={"excitation": o["input_file"]} if o["input_file"] is not None else None,
    )
    files: dict[str, Any] = {"run.json": lambda path: path.write_text(json.dumps(record, indent=2) + "\n")}
    if o["report"]:
        files["report.html"] = lambda path: render_run(path.parent, path)
    return files


def _assess(res: "Result", enabled: bool) -> Any:
    from sbhm.assessment import assess

    return assess(res, filter=enabled)


def _print_criteria(assessment: Any) -> None:
    from rich.table import Table

    table = Table(show_edge=False)
    for col in ("criterion", "value", "limit", "unit", "result", "margin"):
        table.add_column(col, justify="right" if col in ("value", "limit", "margin") else "left")
    for name, c in assessment.criteria.items():
        table.add_row(name, f"{c.value:.4g}", f"{c.limit:.4g}", c.unit or "-", "pass" if c.passed else "FAIL",
                      f"{c.margin:+.1%}")
    console = _console()
    console.print(table)
    console.print("margin = (limit - value) / limit; the limits' sources are in --json / criteria.json", soft_wrap=True)
    for note in assessment.notes:
        console.print(f"note: {note}", soft_wrap=True)


def _write_atomic(out: Path, writers: dict[str, Any]) -> list[Path]:
    """Write each file (name -> function of its path) into a temporary folder beside
    ``out``; move them in only when all succeeded. On any failure nothing is left (no
    partial file, no ``out``)."""
    created: list[Path] = []  # missing parents we made, deepest last
    p = out.absolute().parent
    missing = []
    while not p.exists():
        missing.append(p)
        p = p.parent
    tmp: Optional[Path] = None
    names = list(writers)
    try:
        for d in reversed(missing):
            d.mkdir()
            created.append(d)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.absolute().parent))
        for name, write in writers.items():
            write(tmp / name)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it private; give it the usual mode
        if out.is_dir():
            for name in names:
                os.replace(tmp / name, out / name)
            tmp.rmdir()
        else:
            os.rename(tmp, out)
        tmp = None
    except BaseException as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                pass
        if isinstance(exc, OSError):
            raise _CliError(f"cannot write --out {out} ({exc.strerror or exc}); nothing was written") from None
        raise
    return [out / name for name in names]


def _save_png(fig: Any, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)  # render with Agg whatever the session's default backend is
    fig.savefig(path, dpi=120, format="png")  # explicit: the path may be a temporary name


def _print_run(plan: _Plan, res: "Result", wall: float) -> None:
    from rich.table import Table

    info = res.solver
    step = f" dt={info.dt:g} s" if info.dt is not None else ""
    steps = f"{info.steps:,}".replace(",", " ")
    header = f"{plan.model.description or plan.model.name} · {plan.exc_label} · {info.method}{step} · {steps} steps · {wall:.3g} s"
    console = _console()
    console.print(header, soft_wrap=True)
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
    console.print(table)


# --------------------------------------------------------------------------- assess

_UNITS = {"acceleration": {"m/s2": 1.0, "g": None}, "force": {"N": 1.0, "kN": 1000.0}}


@app.command("assess")
def assess_command(
    input_file: Path = typer.Option(
        ..., "--input", metavar="FILE", help="Measured record CSV: first column time [s] (uniform sampling), then channels with a header row."
    ),
    channel: Optional[str] = typer.Option(None, "--channel", metavar="NAME", help="Channel column name (needed when the file has several)."),
    kind: str = typer.Option(..., "--kind", help="acceleration (upward, gravity excluded: DRI, HIC) or force (compression positive: lumbar and neck limits)."),
    unit: Optional[str] = typer.Option(None, "--unit", help="Channel unit: m/s2 (default) or g for accelerations; N (default) or kN for forces."),
    tension_positive: bool = typer.Option(False, "--tension-positive", help="The force channel is tension positive (SAE J211 style): convert it."),
    no_filter: bool = typer.Option(False, "--no-filter", help="Do not apply the SAE J211 channel-class filter first."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help="Write criteria.json and assessment.png into this folder."),
    as_json: bool = typer.Option(False, "--json", help='Print {"criteria": {...}} as JSON.'),
) -> None:
    """Judge a measured channel against the injury criteria: DRI, HIC15/HIC36 and ISO 2631-1
    VDV for an acceleration; lumbar compression and upper-neck tension/compression for a force."""
    from sbhm.assessment import assess_signal
    from sbhm.excitation import read_signal_csv

    def run() -> tuple[Any, list[Path]]:
        if kind not in _UNITS:
            _fail(f"--kind must be acceleration or force, got {kind!r}")
        units = _UNITS[kind]
        chosen = unit if unit is not None else next(iter(units))
        if chosen not in units:
            _fail(f"--unit {chosen} does not fit --kind {kind}; use {' or '.join(units)}")
        if tension_positive and kind != "force":
            _fail("--tension-positive applies only to --kind force")
        if out is not None:
            _check_out(out)
        with _text_file("--input", input_file):
            time_s, values = read_signal_csv(input_file, channel)
        scale = units[chosen]
        values = values * (9.80665 if scale is None else scale) * (-1.0 if tension_positive else 1.0)
        assessment = assess_signal(time_s, values, kind, filter=not no_filter)  # type: ignore[arg-type]
        written: list[Path] = []
        if out is not None:
            written = _write_atomic(out, {
                "criteria.json": lambda p: p.write_text(json.dumps(assessment.to_dict(), indent=2) + "\n"),
                "assessment.png": lambda p: _save_png(assessment.plot(), p),
            })
        return assessment, written

    assessment, written = _guarded(run)
    if as_json:
        typer.echo(json.dumps(assessment.to_dict(), indent=2))
    else:
        _print_criteria(assessment)
    if written:
        (sys.stderr.write if as_json else _console().print)("wrote " + ", ".join(str(p) for p in written) + ("\n" if as_json else ""))


# --------------------------------------------------------------------------- calibration


def _key_values(flag: str, text: Optional[str]) -> Optional[dict[str, str]]:
    """``"a=kN,b=g"`` -> ``{"a": "kN", "b": "g"}``."""
    if not text:
        return None
    out = {}
    for part in text.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            _fail(f"{flag} must be NAME=UNIT pairs separated by commas, e.g. lumbar=kN,head.a=g; got {text!r}")
        out[key.strip()] = value.strip()
    return out


def _names(text: Optional[str]) -> Optional[list[str]]:
    return [n.strip() for n in text.split(",") if n.strip()] if text else None


def _reference_cases(specs: list[str], cases_file: Optional[Path], channels: Optional[str], units: Optional[str],
                     tension_positive: bool, flag: str) -> list[Any]:
    from sbhm.calibration import load_case, load_cases_toml

    if not specs and cases_file is None:
        _fail(f"give at least one {flag} REFERENCE.csv:EXCITATION (e.g. ref5.csv:upthrow:peak_velocity=5) or --cases FILE.toml")
    cases = [load_case(spec, channels=_names(channels), units=_key_values("--units", units), tension_positive=tension_positive)
             for spec in specs]
    if cases_file is not None:
        cases += load_cases_toml(cases_file)
    return cases


def _write_file_atomic(path: Path, write: Any) -> Path:
    """Write ``path`` through a temporary file beside it: complete or not at all."""
    path = path.absolute()
    if not path.parent.is_dir():
        _fail(f"cannot write {path}: {path.parent} is not a folder")
    tmp = path.with_name(f".{path.name}.partial")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _print_scores(scores: Any) -> None:
    from rich.table import Table

    def num(x: float) -> str:
        return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"

    table = Table(show_edge=False, title="peaks: reference / model (unit, time in ms); ISO/TS 18571 rating R and grade")
    for col in ("case", "channel", "ref", "t", "model", "t", "error", "NRMSE", "R", "grade"):
        table.add_column(col, justify="left" if col in ("case", "channel", "grade") else "right")
    for sc in scores:
        r = sc.rating
        table.add_row(sc.case, f"{sc.channel} [{sc.unit}]", num(sc.peak_reference), f"{sc.t_peak_reference * 1e3:.1f}",
                      num(sc.peak_simulated), f"{sc.t_peak_simulated * 1e3:.1f}", f"{sc.peak_error_relative:+.1%}",
                      f"{sc.nrmse:.3f}", f"{r.overall:.3f}" if r is not None else "-", r.grade if r is not None else "not rated")
    _console().print(table)


@app.command("calibrate")
def calibrate_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Model whose tables are fitted (e.g. sbhm)."),
    case: list[str] = typer.Option(
        [], "--case", metavar="REF.csv:EXCITATION[:PARAMS]",
        help="A reference run and its excitation, e.g. ref5.csv:upthrow:peak_velocity=5 or ref.csv:csv:floor.csv (repeat for several cases).",
    ),
    cases_file: Optional[Path] = typer.Option(None, "--cases", metavar="FILE.toml", help="Cases as [[case]] tables (spec, channels, units, tension_positive, name)."),
    channels: Optional[str] = typer.Option(None, "--channels", help="Channels fitted, e.g. lumbar,cervical (sections in N; node.a in m/s^2)."),
    units: Optional[str] = typer.Option(None, "--units", help="Units the CSV headers lack, e.g. lumbar=kN,head.a=g."),
    tension_positive: bool = typer.Option(False, "--tension-positive", help="The reference forces are tension positive (SAE J211 style): convert them."),
    elements: Optional[str] = typer.Option(None, "--elements", help="Tabulated elements whose tables are fitted (default: all)."),
    damping: Optional[str] = typer.Option(None, "--damping", help="Elements whose damping [N s/m] is fitted too."),
    free_linear: bool = typer.Option(False, "--free-linear", help="Also scale each linear range (kept linear)."),
    literature_bounds: bool = typer.Option(False, "--literature-bounds", help="Bound lumbar 100-300 kN/m, thoracic 150-200 kN/m, damping 500-4000 N s/m."),
    starts: int = typer.Option(1, "--starts", help="Starting points (the model's tables first, then seeded perturbations)."),
    seed: int = typer.Option(0, "--seed", help="Seed of the extra starting points."),
    tolerance: float = typer.Option(0.10, "--tolerance", help="Success needs every channel's NRMSE at or below this."),
    solver: str = typer.Option("euler", "--solver", help="euler (default, dt 1e-5 s), rk4 or adaptive."),
    dt: Optional[float] = typer.Option(None, "--dt", help="Fixed step [s]."),
    out: Path = typer.Option(..., "--out", metavar="FITTED.json", help="The fitted model with its provenance (sbhm.load_model and --model read it)."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE.png", help="Reference vs start vs fitted vs Boileau-Rakheja on the seat."),
    as_json: bool = typer.Option(False, "--json", help="Print the calibration report as JSON."),
) -> None:
    """Fit a model's nonlinear tables to reference force histories (e.g. a MADYMO Hybrid III
    run) by weighted least squares over all cases and channels; force stays monotonic, the
    linear range linear, unilateral elements unilateral. Exit code 1 when the fit does not
    meet --tolerance (the best model found is still written, marked so in its provenance)."""
    import sbhm
    from sbhm.calibration import fit

    console = _console(stderr=True)

    def progress(p: Any) -> None:  # on stderr, so that --json output stays clean
        console.print(f"start {p.start + 1}/{p.starts} · {p.stage} · iteration {p.iteration} · {p.runs} runs · "
                      f"cost {p.cost:.4g} (best {p.best_cost:.4g})", soft_wrap=True)

    def run() -> tuple[Any, list[Path]]:
        if solver not in ("euler", "rk4", "adaptive"):
            _fail(f"--solver must be euler, rk4 or adaptive, got {solver!r}")
        if starts < 1 or starts > 100:
            _fail(f"--starts must be from 1 to 100, got {starts}")
        _number("--tolerance", tolerance, "")
        if dt is not None:
            _number("--dt", dt, "s")
        cases = _reference_cases(case, cases_file, channels, units, tension_positive, "--case")
        base = sbhm.load_model(model)
        cal = fit(base, cases, elements=_names(elements), damping=_names(damping) or (), channels=_names(channels),
                  free_linear=free_linear, literature_bounds=literature_bounds, solver=solver, dt=dt,  # type: ignore[arg-type]
                  starts=starts, seed=seed, tolerance=tolerance, progress=progress)
        written = [_write_file_atomic(out, cal.save)]
        if plot is not None:
            linear = sbhm.load_model("boileau-rakheja-1998", seat=True)
            written.append(_write_file_atomic(plot, lambda p: _save_png(cal.plot(linear_model=linear), p)))
        return cal, written

    cal, written = _guarded(run)
    if as_json:
        typer.echo(json.dumps(cal.to_dict(), indent=2, default=float))
    else:
        _console().print(("fit succeeded: " if cal.success else "fit did NOT meet the tolerance: ") + cal.message, soft_wrap=True)
        for w in cal.warnings:
            _console().print(f"warning: {w}", soft_wrap=True)
        _print_scores(cal.scores)
    (sys.stderr.write if as_json else _console().print)("wrote " + ", ".join(str(p) for p in written) + ("\n" if as_json else ""))
    if not cal.success:
        raise typer.Exit(1)


@app.command("compare")
def compare_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Model to score (a built-in name or a fitted .json)."),
    reference: list[str] = typer.Option(
        [], "--reference", metavar="REF.csv:EXCITATION[:PARAMS]", help="A reference run and its excitation, as --case of calibrate (repeatable)."
    ),
    cases_file: Optional[Path] = typer.Option(None, "--cases", metavar="FILE.toml", help="Cases as [[case]] tables."),
    channels: Optional[str] = typer.Option(None, "--channels", help="Channels compared, e.g. lumbar,cervical."),
    units: Optional[str] = typer.Option(None, "--units", help="Units the CSV headers lack, e.g. lumbar=kN."),
    tension_positive: bool = typer.Option(False, "--tension-positive", help="The reference forces are tension positive: convert them."),
    solver: str = typer.Option("euler", "--solver", help="euler (default), rk4 or adaptive."),
    dt: Optional[float] = typer.Option(None, "--dt", help="Fixed step [s]."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE.png", help="Reference vs model, one panel per case and channel."),
    as_json: bool = typer.Option(False, "--json", help='Print {"model", "scores": [...]} as JSON.'),
) -> None:
    """Score a model against reference runs without fitting: peak error (value and time),
    NRMSE and the ISO/TS 18571 objective rating (corridor, phase, magnitude, slope, overall)."""
    import sbhm
    from sbhm.calibration import compare, plot_scores

    def run() -> tuple[Any, list[Path]]:
        if solver not in ("euler", "rk4", "adaptive"):
            _fail(f"--solver must be euler, rk4 or adaptive, got {solver!r}")
        if dt is not None:
            _number("--dt", dt, "s")
        cases = _reference_cases(reference, cases_file, channels, units, tension_positive, "--reference")
        m = sbhm.load_model(model)
        scores = compare(m, cases, channels=_names(channels), solver=solver, dt=dt)  # type: ignore[arg-type]
        written = []
        if plot is not None:
            written.append(_write_file_atomic(plot, lambda p: _save_png(plot_scores({m.name: scores}), p)))
        return (m.name, scores), written

    (name, scores), written = _guarded(run)
    if as_json:
        typer.echo(json.dumps({"model": name, "scores": [s.to_dict() for s in scores]}, indent=2, default=float))
    else:
        _print_scores(scores)
    if written:
        (sys.stderr.write if as_json else _console().print)("wrote " + ", ".join(str(p) for p in written) + ("\n" if as_json else ""))


# --------------------------------------------------------------------------- vibration


class _Quantity(str, Enum):
    stht = "stht"
    apms = "apms"
    dpmi = "dpmi"


def _vibration_models(model: str, seat: Optional[bool]) -> list["Model"]:
    import sbhm

    names = list(sbhm.MODEL_NAMES) if model == "all" else [model]
    return [sbhm.load_model(n, seat=seat) for n in names]


def _guarded(action: Any) -> Any:
    """Run ``action()``; bad input becomes one ``error:`` line and exit code 2, a diverged
    run exit code 1 (see :func:`_report`)."""
    try:
        with warnings.catch_warnings():
            # numeric overflow in extreme input is reported by the library as one sentence
            warnings.simplefilter("ignore", RuntimeWarning)
            return action()
    except _CliError as exc:
        _say_error(str(exc))
        raise typer.Exit(EXIT_INPUT) from None
    except (typer.Exit, typer.Abort, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 - every failure becomes one sentence
        raise typer.Exit(_report(exc)) from None


@app.command("modes")
def modes_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Built-in model or a model .json file."),
    seat: Optional[bool] = typer.Option(
        None, "--seat/--no-seat", help="Put a literature model on the default seat DOF (default: the model as published)."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the modes as JSON."),
) -> None:
    """Natural frequencies [Hz], mode shapes and damped modes (frequency [Hz], damping ratio) of
    the model linearised about its static equilibrium, base held fixed."""
    from sbhm.frequency import modes

    def run() -> dict[str, Any]:
        m = modes(_vibration_models(model, seat)[0])
        return {
            "model": m.model,
            "natural_frequencies_hz": m.natural_frequencies_hz.tolist(),
            "damped": [{"frequency_hz": d.frequency_hz, "damping_ratio": d.damping_ratio} for d in m.damped],
            "mode_shapes": {n: v.tolist() for n, v in m.mode_shapes.items()},
        }

    data = _guarded(run)
    if as_json:
        typer.echo(json.dumps(data, indent=2))
        return
    from rich.table import Table

    console = _console()
    console.print(f"{data['model']}: natural frequencies [Hz] (undamped, base fixed): "
                  + ", ".join(f"{f:.3f}" for f in data["natural_frequencies_hz"]))
    table = Table(show_edge=False)
    table.add_column("damped mode")
    table.add_column("frequency [Hz]", justify="right")
    table.add_column("damping ratio [-]", justify="right")
    for i, d in enumerate(data["damped"], start=1):
        table.add_row(str(i), f"{d['frequency_hz']:.3f}", f"{d['damping_ratio']:.3f}")
    console.print(table)
    console.print("mode shapes (mass-normalised, per node): "
                  + "; ".join(f"{n}: " + ", ".join(f"{x:.3g}" for x in v) for n, v in data["mode_shapes"].items()))


@app.command("response")
def response_command(
    model: str = typer.Option(
        ..., "--model", "-m", metavar="NAME|FILE|all", help="Built-in model, a model .json file, or 'all' built-in models."
    ),
    seat: Optional[bool] = typer.Option(
        None, "--seat/--no-seat",
        help="Put the literature models on the default seat DOF: the base is then the cab floor; without a seat it is the seat surface.",
    ),
    quantity: _Quantity = typer.Option(
        _Quantity.stht, "--quantity",
        help="stht: seat-to-head transmissibility [-]; apms: apparent mass [kg]; dpmi: driving-point impedance [N s/m].",
    ),
    fmin: float = typer.Option(0.5, "--fmin", help="Lowest frequency [Hz]."),
    fmax: float = typer.Option(20.0, "--fmax", help="Highest frequency [Hz]."),
    points: int = typer.Option(200, "--points", help="Number of frequencies."),
    log: bool = typer.Option(False, "--log", help="Logarithmically spaced frequencies (default: linear)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Folder for response.json and response.png."),
    as_json: bool = typer.Option(False, "--json", help="Print the response as JSON (a list for --model all)."),
) -> None:
    """Frequency response to base motion of the model linearised about its static equilibrium:
    magnitude, phase [deg] and peak over a frequency grid [Hz]."""
    import numpy as np

    from sbhm.frequency import frequency_response

    def run() -> tuple[list[Any], list[Path]]:
        _number("--fmin", fmin, "Hz")
        _number("--fmax", fmax, "Hz")
        if fmax <= fmin:
            _fail(f"--fmax must be above --fmin = {fmin:g} Hz, got {fmax:g}")
        if points < 2 or points > 100_000:
            _fail(f"--points must be from 2 to 100000, got {points}")
        grid = np.geomspace(fmin, fmax, points) if log else np.linspace(fmin, fmax, points)
        responses = [frequency_response(m, grid, quantity.value) for m in _vibration_models(model, seat)]
        written: list[Path] = []
        if out is not None:
            from sbhm.plotting import plot_responses

            payload = [_response_json(r) for r in responses]
            written = _write_atomic(out, {
                "response.json": lambda p: p.write_text(json.dumps(payload if len(payload) > 1 else payload[0], indent=2) + "\n"),
                "response.png": lambda p: _save_png(plot_responses(responses), p),
            })
        return responses, written

    responses, written = _guarded(run)
    if as_json:
        payload = [_response_json(r) for r in responses]
        typer.echo(json.dumps(payload if len(payload) > 1 else payload[0], indent=2))
    else:
        console = _console()
        for r in responses:
            console.print(f"{r.model} ({r.at}): {r.quantity} peak {r.peak_magnitude:.4g} {r.unit} at {r.peak_frequency_hz:.3f} Hz")
    if written:
        (sys.stderr.write if as_json else _console().print)("wrote " + ", ".join(str(p) for p in written) + ("\n" if as_json else ""))


@app.command("ride")
def ride_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Built-in model or a model .json file."),
    input_file: Path = typer.Option(
        ..., "--input", metavar="FILE",
        help="Cab-floor record CSV: first column time [s], then the signal (SI units; see --quantity).",
    ),
    quantity: str = typer.Option("acceleration", "--quantity", help="acceleration [m/s^2], velocity [m/s] or displacement [m]."),
    column: Optional[str] = typer.Option(None, "--column", help="Signal column name when the CSV has several."),
    seat: Optional[bool] = typer.Option(None, "--seat/--no-seat", help="Put a literature model on the default seat DOF."),
    solver: str = typer.Option("rk4", "--solver", help="euler, rk4 (default) or adaptive."),
    dt: Optional[float] = typer.Option(None, "--dt", help="Fixed step [s] (default: the solver's)."),
    sample_rate: float = typer.Option(1000.0, "--sample-rate", help="Evaluation sampling rate [Hz], >= 250."),
    weighting: str = typer.Option("k", "--weighting", help="ISO 2631-1 weighting: k (vertical) or d (horizontal)."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
) -> None:
    """Run a measured cab-floor record through the model and report ISO 2631-1 metrics
    (a_w and MTVV [m/s^2], VDV [m/s^1.75], crest factor) at the floor, the seat surface and
    the head, and the mean and r.m.s. section forces [N]."""
    import sbhm
    from sbhm.ride import ride

    def run() -> dict[str, Any]:
        if solver not in ("euler", "rk4", "adaptive"):
            _fail(f"--solver must be euler, rk4 or adaptive, got {solver!r}")
        if weighting not in ("k", "d"):
            _fail(f"--weighting must be k or d, got {weighting!r}")
        if dt is not None:
            _number("--dt", dt, "s")
        _number("--sample-rate", sample_rate, "Hz")
        record = sbhm.from_csv(input_file, quantity, column)  # type: ignore[arg-type]
        return ride(sbhm.load_model(model, seat=seat), record, solver=solver, dt=dt,  # type: ignore[arg-type]
                    sample_rate=sample_rate, weighting=weighting).to_dict()  # type: ignore[arg-type]

    data = _guarded(run)
    if as_json:
        typer.echo(json.dumps(data, indent=2))
        return
    from rich.table import Table

    console = _console()
    console.print(f"{data['model']} · {data['duration_s']:g} s at {data['sample_rate_hz']:g} Hz · ISO 2631-1 W{data['weighting']}")
    table = Table(show_edge=False)
    for col in ("where", "a_w [m/s^2]", "MTVV [m/s^2]", "VDV [m/s^1.75]", "crest factor"):
        table.add_column(col, justify="left" if col == "where" else "right")
    for where in ("floor", "seat", "head"):
        m = data[where]
        table.add_row(where, f"{m['a_w_m_s2']:.4g}", f"{m['mtvv_m_s2']:.4g}", f"{m['vdv_m_s175']:.4g}", f"{m['crest_factor']:.3g}")
    console.print(table)
    forces = Table(show_edge=False)
    for col in ("section", "mean [N]", "r.m.s. about mean [N]", "max compression [N]", "max tension [N]"):
        forces.add_column(col, justify="left" if col == "section" else "right")
    for name, f in data["sections"].items():
        forces.add_row(name, f"{f['mean_N']:.1f}", f"{f['rms_N']:.1f}", f"{f['max_compression_N']:.1f}", f"{f['max_tension_N']:.1f}")
    console.print(forces)


def _response_json(r: Any) -> dict[str, Any]:
    """The documented JSON of one response (issue 5): model, quantity, frequency_hz,
    magnitude, phase_deg, peak."""
    return {
        "model": r.model,
        "quantity": r.quantity,
        "frequency_hz": r.frequency_hz.tolist(),
        "magnitude": r.magnitude.tolist(),
        "phase_deg": r.phase_deg.tolist(),
        "peak": {"frequency_hz": r.peak_frequency_hz, "magnitude": r.peak_magnitude},
    }


# --------------------------------------------------------------------------- report

app.command("report")(report_cli)  # sbhm report DIR: the command lives with the reports


def main() -> None:  # pragma: no cover - thin wrapper for `python -m sbhm.cli`
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
