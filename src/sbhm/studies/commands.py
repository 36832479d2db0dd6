"""``sbhm study``: check, run (resumable, local or Dask), status and summary of a study.

A typer sub-app; the main command line registers it as ``sbhm study``. Bad input is one
``error:`` sentence on stderr and exit code 2, with nothing written.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Any, Optional, TypeVar

import typer
from typer.core import TyperCommand, TyperGroup

from sbhm.errors import EXIT_ABORTED, EXIT_INPUT, InputError, error_line
from sbhm.helptext import readable

T = TypeVar("T")


class _Command(TyperCommand):
    """A study subcommand with readable help (:func:`sbhm.helptext.readable`)."""

    def get_params(self, ctx: Any) -> list[Any]:
        return readable(super().get_params(ctx))


class _Group(TyperGroup):
    """The ``sbhm study`` group with readable help (:func:`sbhm.helptext.readable`)."""

    def get_params(self, ctx: Any) -> list[Any]:
        return readable(super().get_params(ctx))


app = typer.Typer(
    name="study",
    cls=_Group,
    help="Design studies: sweeps over occupants, excitations and model parameters (a TOML study file).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Scheduler(str, Enum):
    """Where runs go: all cores here, or a Dask cluster (``sbhm study run``, ``sbhm optimise``)."""

    local = "local"
    dask = "dask"


def console(stderr: bool = False):  # type: ignore[no-untyped-def]
    """A rich console for tables (stdout) or progress (stderr): no markup, 120 columns off a terminal."""
    from rich.console import Console

    stream = sys.stderr if stderr else sys.stdout
    return Console(stderr=stderr, markup=False, highlight=False, emoji=False, width=None if stream.isatty() else 120)


def guard(work: Callable[[], T], kept: str = "chunks") -> T:
    """Run ``work``; an input error is one ``error:`` line and exit code 2, an interrupt
    says that the finished ``kept`` (chunks, generations) stay, and exits 130."""
    try:
        return work()
    except KeyboardInterrupt:
        sys.stderr.write(f"error: interrupted; the finished {kept} are kept: run the same command again to resume\n")
        raise typer.Exit(EXIT_ABORTED) from None
    except InputError as exc:
        if os.environ.get("SBHM_DEBUG"):
            import traceback

            traceback.print_exc()
        sys.stderr.write(error_line(exc))
        raise typer.Exit(EXIT_INPUT) from None


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _force(v: float | None) -> str:
    return "-" if v is None else f"{v:,.0f} N".replace(",", " ")


# --------------------------------------------------------------------------- check


@app.command(cls=_Command)
def check(
    file: Path = typer.Argument(..., metavar="FILE", help="Study file (TOML)."),
    estimate: bool = typer.Option(True, "--estimate/--no-estimate", help="Time a few runs to estimate the study's time."),
    as_json: bool = typer.Option(False, "--json", help="Print the plan as JSON."),
) -> None:
    """Validate a study file and print its plan: runs, axes, outputs, estimated time."""

    def work() -> dict[str, Any]:
        from sbhm.studies.runner import prepare, time_per_run
        from sbhm.studies.spec import read_study_file

        study = read_study_file(file)
        ctx = prepare(study)
        plan = ctx.plan
        per_run = time_per_run(ctx) if estimate else None
        s = study.table.study
        return {
            "study": study.name, "file": str(file), "sha256": study.sha256, "model": study.model.name,
            "solver": s.solver, "dt_s": s.dt, "duration_s": s.duration, "settle": s.settle,
            "sampling": plan.method, "samples": plan.samples, "runs": plan.runs,
            "scenarios": plan.scenarios, "per_scenario": plan.per_scenario,
            "axes": [{"name": a.name, "kind": a.kind, "values": list(a.values) if a.values is not None else None,
                      "low": a.low, "high": a.high} for a in study.axes],
            "sections": list(ctx.sections), "elements": list(ctx.elements), "criteria": list(study.criteria),
            "seconds_per_run": per_run, "estimated_s": None if per_run is None else per_run * plan.runs,
        }

    info = guard(work)
    if as_json:
        typer.echo(json.dumps(info, indent=2))
        return
    out = console()
    out.print(f"study {info['study']} ({info['file']}, sha256 {info['sha256'][:12]}...)", soft_wrap=True)
    dt = f" dt={info['dt_s']:g} s" if info["dt_s"] else ""
    out.print(f"model {info['model']} · solver {info['solver']}{dt} · duration {info['duration_s']:g} s · settle {info['settle']}", soft_wrap=True)
    extra = f" ({info['scenarios']} scenarios x {info['per_scenario']} samples)" if info["sampling"] != "grid" else ""
    out.print(f"sampling {info['sampling']} · {info['runs']} runs{extra}", soft_wrap=True)
    from rich.table import Table

    table = Table(box=None, pad_edge=False)
    for col in ("axis", "kind", "values"):
        table.add_column(col)
    for a in info["axes"]:
        if a["values"] is not None:
            shown = ", ".join(_fmt(v) for v in a["values"][:8]) + (", ..." if len(a["values"]) > 8 else "")
            table.add_row(a["name"], a["kind"], f"{shown} ({len(a['values'])})")
        else:
            table.add_row(a["name"], a["kind"], f"{_fmt(a['low'])} .. {_fmt(a['high'])} (sampled)")
    out.print(table)
    out.print(f"outputs: {len(info['sections'])} sections, {len(info['elements'])} elements with deflection ranges, "
              f"criteria {', '.join(info['criteria']) or 'none'} (dri and hic need time histories: not in studies)", soft_wrap=True)
    if info["seconds_per_run"] is not None:
        out.print(f"estimated time: {info['runs']} runs x {info['seconds_per_run'] * 1e3:.3g} ms = "
                  f"{info['estimated_s']:.3g} s locally (measured on the first runs, on this machine)", soft_wrap=True)


# --------------------------------------------------------------------------- run


class ProgressBar:
    """A rich progress bar on stderr: ``label``, the bar, done/total, a note, time elapsed
    and ETA (``sbhm study run``, ``sbhm optimise``); nothing when not ``enabled``."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.enabled = enabled
        self.label = label
        self.progress: Any = None
        self.task: Any = None

    def show(self, done: int, total: int, note: str = "") -> None:
        if not self.enabled:
            return
        if self.progress is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.progress = Progress(
                TextColumn(self.label), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[note]}"),
                TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), console=console(stderr=True),
            )
            self.progress.start()
            self.task = self.progress.add_task(self.label, total=total, completed=done, note=note)
            return
        self.progress.update(self.task, total=total, completed=min(done, total), note=note)

    def stop(self) -> None:
        if self.progress is not None:
            self.progress.stop()


class _Bar(ProgressBar):
    """The study's bar: runs done, runs/s of this session, ETA."""

    def __init__(self, enabled: bool) -> None:
        super().__init__(enabled, "runs")
        self.start_done: int | None = None
        self.t0 = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if self.start_done is None:
            self.start_done, self.t0 = done, time.perf_counter()
            self.show(done, total)
            return
        elapsed = time.perf_counter() - self.t0
        rate = (done - self.start_done) / elapsed if elapsed > 0 else 0.0
        self.show(done, total, f"{rate:.1f} runs/s")


@app.command(cls=_Command)
def run(
    file: Path = typer.Argument(..., metavar="FILE", help="Study file (TOML)."),
    out: Path = typer.Option(..., "--out", metavar="DIR", help="Study folder: created, or resumed when it holds this study."),
    scheduler: Scheduler = typer.Option(Scheduler.local, "--scheduler", metavar="local|dask", help="local: all cores here; dask: a Dask cluster."),
    address: Optional[str] = typer.Option(
        None, "--address", metavar="tcp://HOST:PORT", help="Dask scheduler tcp://HOST:PORT (default: a LocalCluster)."
    ),
    workers: Optional[int] = typer.Option(None, "--workers", metavar="N", help="local: threads; dask LocalCluster: worker processes."),
    chunk: Optional[int] = typer.Option(None, "--chunk", metavar="N", help="Runs per chunk (written atomically; the unit of resume)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """Run a study into a folder (or resume it), then print its summary."""
    bar = _Bar(not quiet)

    def work() -> dict[str, Any]:
        from sbhm.studies.runner import run_study
        from sbhm.studies.spec import read_study_file
        from sbhm.studies.summary import summarise

        study = read_study_file(file)
        try:
            store = run_study(study, out, scheduler=scheduler.value, address=address, workers=workers, chunk=chunk, progress=bar)
        finally:
            bar.stop()
        return summarise(store.root)

    summary = guard(work)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        _print_summary(summary)
    sys.stderr.write(f"wrote {Path(out) / 'results.parquet'}\n")


# --------------------------------------------------------------------------- status


@app.command(cls=_Command)
def status(
    folder: Path = typer.Argument(..., metavar="DIR", help="Study folder."),
    as_json: bool = typer.Option(False, "--json", help="Print the status as JSON."),
) -> None:
    """How far a study folder is: runs and chunks done, failures so far."""

    def work() -> dict[str, Any]:
        from sbhm.studies.store import open_store

        store = open_store(folder)
        finished = store.finished()
        frame = store.read_chunks(finished, columns=["status"])
        done = int(len(frame))
        failed = int((frame["status"] != "ok").sum()) if done else 0
        return {"study": store.manifest["study"], "folder": str(store.root), "runs": store.runs, "runs_done": done,
                "chunks": store.chunks, "chunks_done": len(finished), "failed": failed, "complete": store.complete,
                "study_file": store.manifest.get("study_path", store.manifest["study_file"])}

    info = guard(work)
    if as_json:
        typer.echo(json.dumps(info, indent=2))
        return
    state = "finished" if info["complete"] else (
        f"not finished: run sbhm study run {info['study_file']} --out {info['folder']} to resume")
    console().print(f"study {info['study']} in {info['folder']}: {info['runs_done']} of {info['runs']} runs done "
                     f"({info['chunks_done']} of {info['chunks']} chunks), {info['failed']} failed; {state}", soft_wrap=True)


# --------------------------------------------------------------------------- summary


@app.command(cls=_Command)
def summary(
    folder: Path = typer.Argument(..., metavar="DIR", help="Study folder of a finished study."),
    metric: Optional[str] = typer.Option(
        None, "--metric", metavar="COLUMN", help="Result column for the sensitivities (default: the first criterion)."
    ),
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help="Folder for the figures (tornado.png or sobol.png)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """Runs, failures, pass rate and worst run per criterion, per occupant, sensitivities."""

    def work() -> tuple[dict[str, Any], list[Path]]:
        from sbhm.studies.summary import figures, summarise

        info = summarise(folder, metric)
        return info, (figures(info, out) if out is not None else [])

    info, written = guard(work)
    if as_json:
        typer.echo(json.dumps(info, indent=2))
    else:
        _print_summary(info)
    if written:
        sys.stderr.write("wrote " + ", ".join(str(p) for p in written) + "\n")


def _print_summary(info: dict[str, Any]) -> None:
    from rich.table import Table

    out = console()
    out.print(f"study {info['study']} ({info['folder']}): {info['runs']} runs, {info['ok']} ok, {info['failed']} failed", soft_wrap=True)
    for f in info["failures"]:
        out.print(f"  run {f['run']}: {f['status']}", soft_wrap=True)
    crit = info["criteria"]
    if crit:
        table = Table(box=None, pad_edge=False)
        for col in ("criterion", "pass rate", "worst run", "value", "limit"):
            table.add_column(col, justify="left" if col in ("criterion", "worst run") else "right")
        for name, c in crit.items():
            w = c.get("worst")
            rate = f"{c['passed']}/{c['assessed']} ({100 * c['pass_rate']:.0f} %)" if c["pass_rate"] is not None else "-"
            table.add_row(name, rate, f"run {w['run']}" if w else "-", _force(w["value"]) if w else "-",
                          (_force(w["limit"]) + (" scaled" if w["limit_scaled"] else "")) if w else "-")
        out.print(table)
        worst = max((c["worst"] | {"name": n} for n, c in crit.items() if c.get("worst")), key=lambda w: w["ratio"], default=None)
        if worst:
            where = ", ".join(f"{k} = {_fmt(v)}" for k, v in worst["axes"].items())
            out.print(f"worst case: run {worst['run']} ({where}): {worst['name']} {_force(worst['value'])}, "
                      f"{worst['ratio']:.2f} x its limit {_force(worst['limit'])}{' (scaled)' if worst['limit_scaled'] else ''}", soft_wrap=True)
        if info.get("all_passed") is not None:
            out.print(f"runs passing every criterion: {info['all_passed']} of {info['ok']}", soft_wrap=True)
    if info.get("occupants") and crit:
        table = Table(box=None, pad_edge=False, title="per occupant: passed / runs, worst value")
        table.add_column("occupant")
        for name in crit:
            table.add_column(name, justify="right")
        for label, cs in info["occupants"].items():
            row = [label]
            for name in crit:
                c = cs.get(name, {})
                w = c.get("worst")
                row.append(f"{c.get('passed', 0)}/{c.get('assessed', 0)}, {_force(w['value']) if w else '-'}")
            table.add_row(*row)
        out.print(table)
    t = info.get("tornado")
    if t and t.get("bars"):
        out.print(f"one-at-a-time sensitivity of {t['metric']} about run {t['baseline_run']} "
                  f"({', '.join(f'{k} = {_fmt(v)}' for k, v in t['baseline'].items())}): {_fmt(t['baseline_value'])}", soft_wrap=True)
        table = Table(box=None, pad_edge=False)
        for col in ("axis", "lowest", "highest", "range"):
            table.add_column(col, justify="left" if col == "axis" else "right")
        for b in t["bars"]:
            table.add_row(b["axis"], _fmt(b["low"]), _fmt(b["high"]), _fmt(b["range"]))
        out.print(table)
    elif t and t.get("note"):
        out.print(t["note"])
    s = info.get("sobol")
    if s:
        for sc in s["scenarios"]:
            label = ", ".join(f"{k} = {_fmt(v)}" for k, v in sc["scenario"].items()) or "all runs"
            if "indices" not in sc:
                out.print(f"Sobol indices of {s['metric']} ({label}): {sc['note']}", soft_wrap=True)
                continue
            parts = [f"{k} S1 {v['S1']:.3f}" + (f" ST {v['ST']:.3f}" if "ST" in v else "") for k, v in sc["indices"].items()]
            out.print(f"Sobol indices of {s['metric']} ({label}, {s['method']}): " + "; ".join(parts), soft_wrap=True)


if __name__ == "__main__":  # pragma: no cover
    app()
