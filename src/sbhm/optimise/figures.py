"""The figures of an optimisation folder: convergence, the Pareto front, and the best
design's force histories against the baseline's in the best design's worst scenario."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sbhm.optimise.driver import Outcome
from sbhm.optimise.results import unit_of
from sbhm.studies.population import occupant_limits

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure


def _figure(rows: int = 1, cols: int = 1, size: tuple[float, float] = (7.0, 4.2)) -> tuple["Figure", Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, constrained_layout=True)
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def convergence(outcome: Outcome) -> "Figure":
    """Best feasible objective (one objective) or the front's size and each objective's
    best (several) against the designs evaluated, one point per batch."""
    p, history = outcome.problem, outcome.archive.history()
    n = [h["evaluations"] for h in history]
    if len(p.objectives) == 1:
        fig, ax = _figure()
        a = ax[0, 0]
        best = [np.nan if h["best_objective"] is None else h["best_objective"] for h in history]
        a.step(n, best, where="post", marker="o", ms=3)
        a.set_xlabel("designs evaluated")
        u = unit_of(p.objectives[0])
        a.set_ylabel(f"{p.aggregate} {p.objectives[0]}" + (f" [{u}]" if u else ""))
        a.set_title(f"{p.method}: best feasible design so far")
        a.grid(alpha=0.3)
        return fig
    fig, ax = _figure(len(p.objectives), 1, (7.0, 2.4 * len(p.objectives)))
    for i, name in enumerate(p.objectives):
        a = ax[i, 0]
        best = [np.nan if h["best_objectives"] is None else h["best_objectives"][i] for h in history]
        a.step(n, best, where="post", marker="o", ms=3)
        u = unit_of(name)
        a.set_ylabel(f"best {name}" + (f" [{u}]" if u else ""), fontsize=8)
        a.grid(alpha=0.3)
    ax[-1, 0].set_xlabel("designs evaluated")
    ax[0, 0].set_title(f"{p.method}: best value of each objective on the front so far")
    return fig


def pareto_front(outcome: Outcome) -> "Figure":
    """The first two objectives of every feasible design, the front, the chosen design
    and the baseline."""
    p, a = outcome.problem, outcome.archive
    fig, ax = _figure()
    axis = ax[0, 0]
    ok = a.feasible()
    F = np.array([a.scores[d].objectives[:2] for d in ok]) if ok else np.zeros((0, 2))
    axis.scatter(F[:, 0], F[:, 1], s=8, color="0.7", label="feasible designs")
    front = np.array([a.scores[d].objectives[:2] for d in outcome.pareto]) if outcome.pareto else np.zeros((0, 2))
    if len(front):
        order = np.argsort(front[:, 0])
        axis.plot(front[order, 0], front[order, 1], "o-", ms=4, color="C0", label="Pareto front")
    b = a.scores[outcome.best].objectives[:2]
    axis.plot([b[0]], [b[1]], "*", ms=14, color="C3", label="chosen (nearest the ideal point)")
    from sbhm.optimise.aggregate import score

    base = score(p, outcome.baseline).objectives[:2]
    if np.all(np.isfinite(base)):
        axis.plot([base[0]], [base[1]], "s", ms=8, color="k", label="baseline")
    for setter, name in ((axis.set_xlabel, p.objectives[0]), (axis.set_ylabel, p.objectives[1])):
        u = unit_of(name)
        setter(f"{p.aggregate} {name}" + (f" [{u}]" if u else ""))
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)
    return fig


def worst_scenario(outcome: Outcome) -> int:
    """The best design's scenario with the largest value of the first objective."""
    from sbhm.optimise.results import rows_of

    rows = rows_of(outcome, outcome.best)
    ok = rows[rows["status"] == "ok"]
    col = ok[outcome.problem.objectives[0]].to_numpy(dtype=float)
    return int(ok["scenario"].to_numpy()[int(np.argmax(col))]) if len(ok) else 0


def forces(outcome: Outcome, scenario: int | None = None) -> "Figure":
    """Lumbar and neck section forces and the force of the element the design variables
    set, best design against the baseline, in ``scenario`` (default: the worst one)."""
    import sbhm

    p = outcome.problem
    ev = outcome.archive.evaluator
    assert ev is not None
    s = scenario if scenario is not None else worst_scenario(outcome)
    st = p.study.table.study
    kw: dict[str, Any] = dict(duration=st.duration, solver=st.solver, dt=st.dt, settle=st.settle, output_dt=1e-4)
    exc = ev.scenarios.excitations[s]
    runs = {}
    for label, x in (("baseline", None), ("best design", outcome.archive.x[outcome.best])):
        try:
            runs[label] = sbhm.simulate(ev.model(x, s), exc, **kw)
        except (ValueError, ArithmeticError):  # a baseline that does not run is left out
            continue
    model = ev.model(outcome.archive.x[outcome.best], s)
    roles = model.roles
    channels: list[tuple[str, str]] = []
    for role in ("lumbar", "neck"):
        name = getattr(roles, role)
        if name is not None:
            channels.append(("section", name))
    elements = [v.element for v in p.variables if v.element is not None]
    if elements:
        channels.append(("element", elements[0]))
    fig, ax = _figure(len(channels), 1, (7.5, 2.5 * len(channels)))
    occupant = ev.scenarios.values(s).get("occupant")
    limits = occupant_limits(p.study.occupants.get(occupant) if occupant else None)
    for i, (kind, name) in enumerate(channels):
        a = ax[i, 0]
        for j, (label, res) in enumerate(runs.items()):
            series = res.section(name) if kind == "section" and name in res.section_names else (
                res.element(name) if name in res.element_names else None)
            if series is not None:
                a.plot(res.time * 1e3, series / 1e3, color="0.4" if label == "baseline" else "C0", lw=1.2, label=label)
        limit = None
        if kind == "section" and name == roles.neck:
            limit = limits["neck_compression"].value
        elif kind == "section" and name == roles.lumbar:
            limit = limits["lumbar_compression"].value
        if limit is not None:
            a.axhline(limit / 1e3, color="C3", ls="--", lw=0.8, label=f"compression limit {limit / 1e3:.2f} kN")
        a.set_ylabel(f"{name} [kN]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    ax[-1, 0].set_xlabel("time [ms]")
    ax[0, 0].set_title(f"worst scenario of the best design: {ev.scenarios.label(s)}", fontsize=9)
    return fig


def write_figures(outcome: Outcome, folder: Path) -> list[Path]:
    """``convergence.png``, ``pareto.png`` (two or more objectives) and ``forces.png``
    in ``folder``, each written atomically."""
    from sbhm.studies.store import atomic_write

    figs = [("convergence.png", convergence(outcome))]
    if len(outcome.problem.objectives) > 1 and outcome.pareto:
        figs.append(("pareto.png", pareto_front(outcome)))
    if outcome.archive.scores[outcome.best].failed == 0:
        figs.append(("forces.png", forces(outcome)))
    out = []
    for name, fig in figs:
        path = folder / name
        atomic_write(path, lambda tmp, fig=fig: fig.savefig(tmp, dpi=110, format="png"))
        out.append(path)
    return out


__all__ = ["convergence", "forces", "pareto_front", "worst_scenario", "write_figures"]
