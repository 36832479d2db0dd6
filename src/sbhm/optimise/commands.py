"""``sbhm optimise FILE --out DIR``: optimise a design over a study's scenario set.

The command function; the main command line registers it as ``sbhm optimise``. Bad input is one
``error:`` sentence on stderr and exit code 2 with nothing written; an infeasible problem
writes its folder, says which constraint could not be met and by how much, and exits 1.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Optional

import typer

from sbhm.errors import EXIT_FAILED, error_line
from sbhm.studies.commands import ProgressBar, Scheduler, console, guard

EXIT_INFEASIBLE = EXIT_FAILED  # a problem no design meets


class _Bar(ProgressBar):
    """The optimisation's bar: generations done, the best so far, ETA."""

    def __init__(self, enabled: bool) -> None:
        super().__init__(enabled, "generations")

    def __call__(self, generation: int, total: int, best: str) -> None:
        self.show(generation, total, best)


def write_outputs(outcome: Any) -> tuple[dict[str, Any], dict[str, Any], list[Path]]:
    """Write ``optimum.json``, ``evaluations.parquet``, ``pareto.parquet`` (two or more
    objectives), ``verdicts.json`` and the figures into the folder (each atomically);
    returns the optimum, the verdicts and the paths written."""
    from sbhm.optimise import results
    from sbhm.optimise.figures import write_figures

    store = outcome.store
    best = results.optimum(outcome)
    verdicts = {"best": results.verdicts(outcome, outcome.best), "baseline": results.verdicts(outcome, -1),
                "baseline_is": outcome.problem.baseline_named}
    written = [store.write_file("optimum.json", lambda p: p.write_text(json.dumps(best, indent=2) + "\n"))]
    written.append(store.write_file("verdicts.json", lambda p: p.write_text(json.dumps(verdicts, indent=2) + "\n")))
    frame = results.evaluations(outcome)
    written.append(store.write_file("evaluations.parquet", lambda p: frame.to_parquet(p, index=False)))
    if len(outcome.problem.objectives) > 1:
        front = results.pareto(outcome)
        written.append(store.write_file("pareto.parquet", lambda p: front.to_parquet(p, index=False)))
    written += write_figures(outcome, store.root)
    return best, verdicts, written


def optimise_command(
    file: Path = typer.Argument(..., metavar="FILE", help="Study file (TOML) with an [optimise] table."),
    out: Path = typer.Option(..., "--out", metavar="DIR", help="Optimisation folder: created, or resumed when it holds this file."),
    scheduler: Scheduler = typer.Option(Scheduler.local, "--scheduler", help="local: all cores here; dask: a Dask cluster."),
    address: Optional[str] = typer.Option(None, "--address", metavar="TCP_ADDRESS", help="Dask scheduler tcp://HOST:PORT (default: a LocalCluster)."),
    workers: Optional[int] = typer.Option(None, "--workers", metavar="N", help="local: threads; dask LocalCluster: worker processes."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    as_json: bool = typer.Option(False, "--json", help="Print optimum.json instead of the tables."),
) -> None:
    """Optimise the design variables of a study file's [optimise] table (resumable: run it
    again on the same folder), then print the best design with its per-occupant verdicts."""
    bar = _Bar(not quiet)
    t0 = time.perf_counter()

    def work() -> tuple[Any, dict[str, Any], dict[str, Any], list[Path], Any]:
        from sbhm.optimise.driver import run_optimisation
        from sbhm.optimise.results import infeasibility
        from sbhm.optimise.spec import read_problem

        problem = read_problem(file)
        try:
            outcome = run_optimisation(problem, out, scheduler=scheduler.value, address=address, workers=workers, progress=bar)
        finally:
            bar.stop()
        best, verdicts, written = write_outputs(outcome)
        return outcome, best, verdicts, written, infeasibility(outcome)

    outcome, best, verdicts, written, failure = guard(work, kept="generations")
    seconds = time.perf_counter() - t0
    if as_json:
        typer.echo(json.dumps(best, indent=2))
    else:
        _print(outcome, best, verdicts, seconds)
    sys.stderr.write("wrote " + ", ".join(str(p) for p in written) + "\n")
    if failure is not None:
        sys.stderr.write(error_line(failure))
        raise typer.Exit(EXIT_INFEASIBLE)


def _fmt(v: Any, unit: str = "") -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        text = f"{v:.5g}"
        return f"{text} {unit}".strip()
    return str(v)


def _print(outcome: Any, best: dict[str, Any], verdicts: dict[str, Any], seconds: float) -> None:
    from rich.table import Table

    from sbhm.optimise.results import unit_of

    p = outcome.problem
    a = outcome.archive
    runs = best["history"][-1]["runs"] if best["history"] else 0
    out = console()
    computed = f"{a.computed} of {a.batches} batches computed now" if a.stored else f"{a.batches} batches"
    out.print(f"optimise {p.study.name} ({p.path.name}): {p.method}, {best['evaluations']} designs x "
              f"{outcome.archive.evaluator.scenarios.count} scenarios = {runs} runs ({computed}), {seconds:.1f} s", soft_wrap=True)
    b = best["best"]
    out.print(f"best design ({'feasible' if b['feasible'] else 'NOT feasible'}):", soft_wrap=True)
    t = Table(box=None, pad_edge=False)
    t.add_column("variable")
    t.add_column("value", justify="right")
    for name, value in b["variables"].items():
        t.add_row(name, _fmt(value))
    out.print(t)
    obj = p.objectives[0]
    more = ""
    if len(p.objectives) > 1:
        s = a.scores[outcome.best]
        more = " (Pareto front: " + str(len(outcome.pareto)) + " designs; this one: " + ", ".join(
            f"{n} = {_fmt(float(v), unit_of(n))}" for n, v in zip(p.objectives, s.objectives)) + ")"
    out.print(f"objective: {p.aggregate} {obj} = {_fmt(b['objective'], unit_of(obj))}{more}", soft_wrap=True)
    if b["constraints"]:
        t = Table(box=None, pad_edge=False)
        for col in ("constraint", "worst value", "satisfied"):
            t.add_column(col, justify="left" if col == "constraint" else "right")
        for expr, c in b["constraints"].items():
            column = expr.split()[0]
            unit = "(margin)" if column.endswith(".passed") else unit_of(column)
            t.add_row(expr, _fmt(c["value"], unit), _fmt(c["satisfied"]))
        out.print(t)
    names = [n for n in ("lumbar_compression", "neck_compression", "neck_tension", "dri") if any(
        n in v for v in verdicts["best"].values())]
    t = Table(box=None, pad_edge=False, title="per occupant, worst over the scenarios (value / limit)")
    t.add_column("occupant")
    t.add_column("design")
    for n in names:
        t.add_column(n, justify="right")
    t.add_column("stroke used", justify="right")
    t.add_column("verdict")
    for label in verdicts["best"]:
        for which in ("baseline", "best"):
            v = verdicts[which].get(label)
            if v is None:
                continue
            cells = []
            for n in names:
                c = v.get(n)
                if c is None:
                    cells.append("-")
                    continue
                unit = "" if n == "dri" else " N"
                value = "-" if c["value"] is None else f"{c['value']:.0f}" if unit else f"{c['value']:.1f}"
                cells.append(f"{value} / {c['limit']:.0f}{unit}{'*' if c['scaled'] else ''}" if unit else f"{value} / {c['limit']:.1f}")
            stroke = ", ".join(f"{e} {s * 1e3:.0f} mm" for e, s in v["stroke_m"].items() if s is not None) or "-"
            t.add_row(label, "baseline" if which == "baseline" else "best", *cells, stroke, "pass" if v["passed"] else "FAIL")
    out.print(t)
    out.print(f"baseline: {verdicts['baseline_is']}; * limit scaled to the occupant (no published value); a 1-D model "
              "gives the neck's axial force only", soft_wrap=True)


__all__ = ["optimise_command", "write_outputs"]
