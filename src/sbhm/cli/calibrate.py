"""``sbhm calibrate`` and ``sbhm compare``: a model's tables fitted to reference runs, and a
model scored against them (:mod:`sbhm.calibration`, docs/calibration.md).

A case is ``[NAME=]REFERENCE.csv:EXCITATION`` (:data:`sbhm.calibration.CASE_GRAMMAR`);
:func:`sbhm.calibration.load_cases` names the cases without a name, distinctly (two runs
written by ``simulate --out`` are both ``timeseries.csv``: ``a/timeseries``,
``b/timeseries``). The fit's progress goes to stderr: one live display with a bar per
start on a terminal, a line per start begun and ended otherwise."""

from __future__ import annotations

import sys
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
    from sbhm.calibration import ChannelScore, FitProgress, ReferenceCase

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
) -> None:
    """Fit a model's nonlinear tables to reference force histories (e.g. a MADYMO Hybrid III
    run) by weighted least squares over all cases and channels; force stays monotonic, the
    linear range linear, unilateral elements unilateral. Exit code 1 when the fit does not
    meet --tolerance (the best model found is still written, marked so in its provenance)."""
    run_calibrate(CalibrateOptions(
        model=model,
        cases=CaseOptions(cases=tuple(case), cases_file=cases_file, channels=channels, units=units, tension_positive=tension_positive),
        out=out, elements=elements, damping=damping, free_linear=free_linear, literature_bounds=literature_bounds,
        starts=starts, seed=seed, tolerance=tolerance, solver=solver, dt=dt, plot=plot, as_json=as_json,
    ))


def run_calibrate(o: CalibrateOptions) -> None:
    import sbhm
    from sbhm.calibration import fit

    # the files first: the fit may take minutes (fit(out=) checks --out again and writes it)
    check_output_file(o.out, "--out")
    if o.plot is not None:
        check_output_file(o.plot, "--plot")
    cases = load_cases(o.cases)
    base = sbhm.load_model(o.model)
    announce_compile(o.solver.value)
    with FitDisplay() as display:
        cal = fit(base, cases, progress=display, out=o.out, **o.fit_arguments())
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
        print_scores(cal.scores)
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


def print_scores(scores: "Sequence[ChannelScore]") -> None:
    """Per case and channel: reference and model peaks with their times, the peak error,
    the NRMSE and the ISO/TS 18571 rating."""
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
