"""``sbhm calibrate`` and ``sbhm compare``: a model's tables fitted to reference runs, and a
model scored against them (:mod:`sbhm.calibration`, docs/calibration.md).

A case is ``[NAME=]REFERENCE.csv:EXCITATION`` (:data:`sbhm.calibration.CASE_GRAMMAR`);
:func:`sbhm.calibration.load_cases` names the cases without a name, distinctly (two runs
written by ``simulate --out`` are both ``timeseries.csv``: ``a/timeseries``,
``b/timeseries``). The fit's progress goes to stderr: one live display with a bar per
start on a terminal, a line per start begun and ended otherwise."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Sequence

import typer

from sbhm.cli.compile_notice import announce_compile
from sbhm.cli.options import CalibrateOptions, CaseOptions, CompareOptions, Solver
from sbhm.cli.output import (
    check_folder,
    console,
    json_writer,
    png_writer,
    print_json,
    report_written,
    write_files,
    write_folder,
)
from sbhm.io import check_output_file

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.calibration import ChannelScore, FitProgress, ReferenceCase, TargetScore

CASE_HELP = (
    "A reference run and its excitation, [NAME=]REF.csv:EXCITATION[:PARAMS], e.g. ref5.csv:upthrow:peak_velocity=5, "
    "five=runs/a/timeseries.csv:upthrow:5 or ref.csv:csv:floor.csv (repeat for several cases)."
)
CASES_HELP = "Cases as [[case]] tables of a TOML file (spec, channels, units, tension_positive, name)."
UNITS_HELP = "Units the CSV headers lack, e.g. lumbar=kN,head.a=g (a unit in a header, e.g. lumbar [kN], is read from the file)."


# --------------------------------------------------------------------------- cases


def load_cases(o: CaseOptions) -> "list[ReferenceCase]":
    """The cases of ``--case`` and ``--cases``, read by the calibration library."""
    from sbhm.calibration import load_cases as load
    from sbhm.calibration import load_cases_toml

    o.check()
    cases = load(list(o.cases), channels=o.channel_list, units=o.unit_map(), tension_positive=o.tension_positive) if o.cases else []
    if o.cases_file is not None:
        cases += load_cases_toml(o.cases_file)
    return cases


# --------------------------------------------------------------------------- progress


class FitDisplay:
    """The fit's progress on stderr (a callback for :func:`sbhm.calibration.fit`).

    On a terminal: one live rich display, a bar per start filled to the share of its
    evaluation budget used (:attr:`~sbhm.calibration.FitProgress.fraction`), with its
    iteration, runs and cost. Elsewhere (a pipe, a log file): one line when a start begins
    and one when it ends (:meth:`~sbhm.calibration.FitProgress.line`), not one per iteration."""

    def __init__(self, live: Optional[bool] = None) -> None:
        self.live = sys.stderr.isatty() if live is None else live
        self.out = console(stderr=True)
        self.progress: Any = None
        self.tasks: dict[int, Any] = {}

    def __enter__(self) -> "FitDisplay":
        if self.live:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.progress = Progress(
                TextColumn("start {task.fields[which]}"),
                BarColumn(),
                TextColumn("{task.fields[status]}"),
                TimeElapsedColumn(),
                console=self.out,
            )
            self.progress.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.progress is not None:
            self.progress.stop()

    def __call__(self, p: "FitProgress") -> None:
        if self.progress is None:
            if p.stage == "start_done":
                self.out.print(f"{p.line()} · {p.iteration} iterations", soft_wrap=True)
            elif p.stage != "iteration":
                self.out.print(p.line(), soft_wrap=True)
            return
        status = f"iteration {p.iteration} · {p.runs} runs · cost {p.cost:.4g} (best {p.best_cost:.4g})"
        if p.stage == "done":
            self.progress.console.print(p.line(), soft_wrap=True)
            return
        if p.start not in self.tasks:
            self.tasks[p.start] = self.progress.add_task("", total=1.0, which=f"{p.start}/{p.starts}", status=status)
        self.progress.update(self.tasks[p.start], completed=p.fraction, status=status)


# --------------------------------------------------------------------------- calibrate


def calibrate_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Model whose tables are fitted (e.g. sbhm)."),
    case: list[str] = typer.Option([], "--case", metavar="[NAME=]REF.csv:EXCITATION[:PARAMS]", help=CASE_HELP),
    cases_file: Optional[Path] = typer.Option(None, "--cases", metavar="FILE.toml", help=CASES_HELP),
    channels: Optional[str] = typer.Option(
        None, "--channels", metavar="NAMES", help="Model channels fitted, e.g. lumbar,cervical (sections [N]; node.a [m/s^2])."
    ),
    units: Optional[str] = typer.Option(None, "--units", metavar="NAME=UNIT,...", help=UNITS_HELP),
    tension_positive: bool = typer.Option(
        False, "--tension-positive", help="The reference forces are tension positive (SAE J211 style): convert them."
    ),
    elements: Optional[str] = typer.Option(None, "--elements", metavar="NAMES", help="Tabulated elements whose tables are fitted (default: all)."),
    damping: Optional[str] = typer.Option(None, "--damping", metavar="NAMES", help="Elements whose damping [N s/m] is fitted too."),
    free_linear: bool = typer.Option(False, "--free-linear", help="Also scale each linear range (kept linear)."),
    literature_bounds: bool = typer.Option(
        False, "--literature-bounds", help="Bound lumbar 100-300 kN/m, thoracic 150-200 kN/m, damping 500-4000 N s/m."
    ),
    starts: int = typer.Option(1, "--starts", metavar="N", help="Starting points [-] (the model's tables first, then seeded perturbations)."),
    seed: int = typer.Option(0, "--seed", metavar="N", help="Seed of the extra starting points."),
    tolerance: float = typer.Option(0.10, "--tolerance", metavar="NRMSE", help="Success needs every channel's NRMSE [-] at or below this."),
    solver: Solver = typer.Option(Solver.adaptive, "--solver", help="adaptive (default), euler (dt 1e-5 s) or rk4."),
    dt: Optional[float] = typer.Option(None, "--dt", metavar="S", help="Fixed step [s]."),
    out: Path = typer.Option(
        ..., "--out", metavar="FITTED.json", help="The fitted model with its provenance (sbhm.load_model and --model read it)."
    ),
    plot: Optional[Path] = typer.Option(
        None, "--plot", metavar="FILE.png", help="Reference vs start vs fitted vs Boileau-Rakheja on the seat."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the calibration report as JSON (Calibration.to_dict())."),
    validate: list[str] = typer.Option(
        [], "--validate", metavar="[NAME=]REF.csv:EXCITATION[:PARAMS]",
        help="A case scored with the fitted model but not fitted, as --case (repeatable); its peak errors and ratings are reported.",
    ),
    cross_validate: bool = typer.Option(
        False, "--cross-validate", help="Leave one case out: refit without each case in turn and report the error predicting it."
    ),
    peak_tolerance: float = typer.Option(
        0.02, "--peak-tolerance", metavar="FRACTION", help="Largest relative peak error [-] of a target, a validated or cross-validated peak."
    ),
    peak_weight: float = typer.Option(
        1.0, "--peak-weight", metavar="W", help="Weight [-] of each channel's peak value and time in the cost (0: whole histories only)."
    ),
    knots: str = typer.Option(
        "auto", "--knots", metavar="auto|table|N",
        help="Table knots: placed where the cases reach (auto: 8 per side, or N per side), or the model's own (table)."
    ),
) -> None:
    """Fit a model's nonlinear tables to reference force histories (e.g. a MADYMO Hybrid III
    run) or to peak targets (a --cases file) by weighted least squares over all cases and
    channels; force stays monotonic, the linear range linear, unilateral elements unilateral.
    --validate and --cross-validate report the error predicting cases not fitted. Exit code 1
    when the fit does not meet --tolerance (the best model found is still written, marked so
    in its provenance)."""
    run_calibrate(CalibrateOptions(
        model=model,
        cases=CaseOptions(cases=tuple(case), cases_file=cases_file, channels=channels, units=units, tension_positive=tension_positive),
        out=out, elements=elements, damping=damping, free_linear=free_linear, literature_bounds=literature_bounds,
        starts=starts, seed=seed, tolerance=tolerance, solver=solver, dt=dt, plot=plot, as_json=as_json,
    ), PredictOptions(tuple(validate), cross_validate, peak_tolerance, peak_weight, knots))


@dataclass(frozen=True)
class PredictOptions:
    """The options of ``calibrate`` about prediction: cases to validate on (``--validate``),
    leave one out (``--cross-validate``), the peak tolerance, the peak terms' weight and
    the knots (:func:`sbhm.calibration.fit`)."""

    validate: tuple[str, ...] = ()
    cross_validate: bool = False
    peak_tolerance: float = 0.02
    peak_weight: float = 1.0
    knots: str = "auto"

    def fit_arguments(self, o: CaseOptions) -> dict[str, Any]:
        from sbhm.calibration import load_cases as load
        from sbhm.errors import InputError

        knots: str | int = self.knots
        if self.knots not in ("auto", "table"):
            try:
                knots = int(self.knots)
            except ValueError:
                raise InputError(f"--knots must be auto, table or a whole number >= 1 of knots per side, got {self.knots!r}") from None
        checks = load(list(self.validate), channels=o.channel_list, units=o.unit_map(),
                      tension_positive=o.tension_positive) if self.validate else []
        return {"validate": checks, "cross_validate": self.cross_validate, "peak_tolerance": self.peak_tolerance,
                "peak_weight": self.peak_weight, "knots": knots}


def run_calibrate(o: CalibrateOptions, p: Optional[PredictOptions] = None) -> None:
    import sbhm
    from sbhm.calibration import fit

    # the files first: the fit may take minutes (fit(out=) checks --out again and writes it)
    check_output_file(o.out, "--out")
    if o.plot is not None:
        check_output_file(o.plot, "--plot")
    cases = load_cases(o.cases)
    extra = (p or PredictOptions()).fit_arguments(o.cases)
    base = sbhm.load_model(o.model)
    announce_compile(o.solver.value)
    with FitDisplay() as display:
        cal = fit(base, cases, progress=display, out=o.out, **o.fit_arguments(), **extra)
    written = [o.out]
    if o.plot is not None:
        linear = sbhm.load_model("boileau-rakheja-1998", seat=True)
        written += write_files([("--plot", o.plot, png_writer(lambda: cal.plot(linear_model=linear)))])
    if o.as_json:
        print_json(cal.to_dict())
    else:
        text = console()
        text.print(("fit succeeded: " if cal.success else "fit did NOT meet the tolerance: ") + cal.message, soft_wrap=True)
        for w in cal.warnings:
            text.print(f"warning: {w}", soft_wrap=True)
        if cal.scores:
            print_scores(cal.scores)
        if cal.target_scores:
            print_targets(cal.target_scores, "fitted peak targets")
        for check in (cal.validation, cal.cross_validation):
            if check is not None:
                title = "NOT FITTED: validation" if check.kind == "validation" else "NOT FITTED: each case predicted by the fit without it"
                if check.scores:
                    print_scores(check.scores, title)
                if check.target_scores:
                    print_targets(check.target_scores, title)
                text.print(("" if check.passed else "WARNING: ") + check.message(), soft_wrap=True)
    report_written(written, as_json=o.as_json)
    if not cal.success:
        raise typer.Exit(1)


# --------------------------------------------------------------------------- compare


def compare_command(
    model: str = typer.Option(..., "--model", "-m", metavar="NAME|FILE", help="Model to score (a built-in name or a fitted .json)."),
    case: list[str] = typer.Option([], "--case", metavar="[NAME=]REF.csv:EXCITATION[:PARAMS]", help=CASE_HELP),
    cases_file: Optional[Path] = typer.Option(None, "--cases", metavar="FILE.toml", help=CASES_HELP),
    channels: Optional[str] = typer.Option(None, "--channels", metavar="NAMES", help="Model channels compared, e.g. lumbar,cervical."),
    units: Optional[str] = typer.Option(None, "--units", metavar="NAME=UNIT,...", help=UNITS_HELP),
    tension_positive: bool = typer.Option(
        False, "--tension-positive", help="The reference forces are tension positive: convert them."
    ),
    solver: Solver = typer.Option(Solver.adaptive, "--solver", help="adaptive (default), euler or rk4."),
    dt: Optional[float] = typer.Option(None, "--dt", metavar="S", help="Fixed step [s]."),
    out: Optional[Path] = typer.Option(
        None, "--out", metavar="DIR", help="Write scores.json and scores.png (reference vs model, one panel per case and channel)."
    ),
    as_json: bool = typer.Option(False, "--json", help='Print {"model", "scores": [...]} as JSON.'),
) -> None:
    """Score a model against reference runs without fitting: peak error (value and time),
    NRMSE and the ISO/TS 18571 objective rating (corridor, phase, magnitude, slope, overall)."""
    run_compare(CompareOptions(
        model=model,
        cases=CaseOptions(cases=tuple(case), cases_file=cases_file, channels=channels, units=units, tension_positive=tension_positive),
        solver=solver, dt=dt, out=out, as_json=as_json,
    ))


def run_compare(o: CompareOptions) -> None:
    import sbhm
    from sbhm.calibration import compare, plot_scores

    check_folder("--out", o.out)
    cases = load_cases(o.cases)
    m = sbhm.load_model(o.model)
    announce_compile(o.solver.value)
    scores = compare(m, cases, channels=o.cases.channel_list, solver=o.solver.value, dt=o.dt)  # type: ignore[arg-type]
    payload = {"model": m.name, "scores": [s.to_dict() for s in scores]}
    written = write_folder("--out", o.out, {
        "scores.json": json_writer(payload),
        "scores.png": png_writer(lambda: plot_scores({m.name: scores})),
    }) if o.out is not None else []
    if o.as_json:
        print_json(payload)
    else:
        print_scores(scores)
    report_written(written, as_json=o.as_json)


def print_targets(scores: "Sequence[TargetScore]", title: str) -> None:
    """Per case and target: the target, the model's value and the relative error."""
    from rich.table import Table

    table = Table(show_edge=False, title=f"{title}: target / model (SI units)")
    for col in ("case", "target", "value", "model", "error"):
        table.add_column(col, justify="left" if col in ("case", "target") else "right")
    for sc in scores:
        table.add_row(sc.case, f"{sc.key}", f"{sc.target:.6g}", f"{sc.simulated:.6g}", f"{sc.error_relative:+.2%}")
    console().print(table)


def print_scores(scores: "Sequence[ChannelScore]", title: str = "peaks") -> None:
    """Per case and channel: reference and model peaks with their times, the peak error,
    the NRMSE and the ISO/TS 18571 rating."""
    from rich.table import Table

    def num(x: float) -> str:
        return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"

    table = Table(show_edge=False, title=f"{title}: reference / model (unit, time in ms); ISO/TS 18571 rating R and grade")
    for col in ("case", "channel", "ref", "t", "model", "t", "error", "NRMSE", "R", "grade"):
        table.add_column(col, justify="left" if col in ("case", "channel", "grade") else "right")
    for sc in scores:
        r = sc.rating
        table.add_row(sc.case, f"{sc.channel} [{sc.unit}]", num(sc.peak_reference), f"{sc.t_peak_reference * 1e3:.1f}",
                      num(sc.peak_simulated), f"{sc.t_peak_simulated * 1e3:.1f}", f"{sc.peak_error_relative:+.1%}",
                      f"{sc.nrmse:.3f}", f"{r.overall:.3f}" if r is not None else "-", r.grade if r is not None else "not rated")
    console().print(table)


__all__ = [
    "FitDisplay",
    "calibrate_command",
    "compare_command",
    "load_cases",
    "print_scores",
    "run_calibrate",
    "run_compare",
]
