"""What a finished optimisation reports: ``optimum.json`` (what ``--json`` prints),
``evaluations.parquet``, ``pareto.parquet``, the per-occupant verdicts of the best design
and of the baseline, and the sentence of an infeasible problem (docs/design-study.md).

``optimum.json`` is exactly::

    {"best": {"variables": {NAME: value}, "objective": float,
              "constraints": {EXPR: {"value": float, "satisfied": bool}}, "feasible": bool},
     "evaluations": int, "method": str, "history": [...]}

``objective`` is the aggregated value of the (first) objective; a constraint's ``value``
is its worst value over the scenario set (a criterion's ``passed``: the smallest margin
(limit - value) / limit); ``evaluations`` counts designs (each run over every scenario);
``history`` has one entry per batch (:meth:`sbhm.optimise.driver.Archive.history`).
Numbers that do not exist (a design whose runs failed) are ``null``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from sbhm.optimise.aggregate import satisfied
from sbhm.optimise.driver import Outcome
from sbhm.studies.population import occupant_limits

UNITS = {"_N": "N", "_m": "m", "_s": "s"}


def _num(v: Any) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def unit_of(column: str) -> str:
    """The unit of a result column from its name (``_N``, ``_m``, ``_s``; else none)."""
    return next((u for suffix, u in UNITS.items() if column.endswith(suffix)), "")


def variables(outcome: Outcome, design: int) -> dict[str, float]:
    return {v.name: float(outcome.archive.x[design][j]) for j, v in enumerate(outcome.problem.variables)}


def optimum(outcome: Outcome) -> dict[str, Any]:
    """The ``optimum.json`` object (module docstring)."""
    p, a, d = outcome.problem, outcome.archive, outcome.best
    s = a.scores[d]
    ok = satisfied(p, s)
    return {
        "best": {
            "variables": variables(outcome, d),
            "objective": _num(s.objectives[0]),
            "constraints": {c.text: {"value": _num(s.values[i]), "satisfied": ok[i]} for i, c in enumerate(p.constraints)},
            "feasible": s.feasible,
        },
        "evaluations": len(a.x),
        "method": p.method,
        "history": a.history(),
    }


def evaluations(outcome: Outcome) -> pd.DataFrame:
    """Every design evaluated (and the baseline, ``design = -1``), one row per design and
    scenario, with the design's aggregated ``objective.<column>`` values, ``feasible`` and
    ``pareto`` columns."""
    p, a = outcome.problem, outcome.archive
    frame = pd.concat([outcome.baseline, a.frame()], ignore_index=True)
    design = frame["design"].to_numpy()
    front = set(outcome.pareto)
    from sbhm.optimise.aggregate import score

    base = score(p, outcome.baseline)
    scores = {-1: base, **dict(enumerate(a.scores))}
    for i, name in enumerate(p.objectives):
        frame[f"objective.{name}"] = [scores[int(d)].objectives[i] for d in design]
    frame["feasible"] = [scores[int(d)].feasible for d in design]
    frame["pareto"] = [int(d) in front for d in design]
    return frame


def pareto(outcome: Outcome) -> pd.DataFrame:
    """The Pareto front: one row per design, its variables, objectives and constraint values."""
    p, a = outcome.problem, outcome.archive
    rows = []
    for d in outcome.pareto:
        s = a.scores[d]
        row: dict[str, Any] = {"design": d, **variables(outcome, d)}
        row.update({name: float(s.objectives[i]) for i, name in enumerate(p.objectives)})
        row.update({c.text: float(s.values[i]) for i, c in enumerate(p.constraints)})
        row["best"] = d == outcome.best
        rows.append(row)
    frame = pd.DataFrame(rows)
    return frame.sort_values(p.objectives[0]).reset_index(drop=True) if len(frame) else frame


def rows_of(outcome: Outcome, design: int) -> pd.DataFrame:
    """The runs' rows of ``design`` (-1: the baseline)."""
    if design < 0:
        return outcome.baseline
    frame = outcome.archive.frames[outcome.archive.generation[design]]
    return frame[frame["design"] == design]


def infeasibility(outcome: Outcome) -> str | None:
    """``None`` when the best design is feasible, else one sentence: which constraints the
    least-violating design misses, where and by how much."""
    p, a = outcome.problem, outcome.archive
    s = a.scores[outcome.best]
    if s.feasible:
        return None
    n = len(a.x)
    head = f"no feasible design among the {n} evaluated"
    if s.failed and all(sc.failed for sc in a.scores):
        return f"{head}: every design has runs that did not finish, e.g. {s.message}"
    rows = rows_of(outcome, outcome.best)
    sc = outcome.archive.evaluator.scenarios if outcome.archive.evaluator is not None else None
    parts = []
    for i, c in enumerate(p.constraints):
        if s.violations[i] <= 0:
            continue
        where = f" ({sc.label(s.where[i])})" if sc is not None and s.where[i] >= 0 else ""
        if c.bound is None:
            run = rows[rows["scenario"] == s.where[i]].iloc[0]
            value, limit = float(run[f"criteria.{c.criterion}.value"]), float(run[f"criteria.{c.criterion}.limit"])
            parts.append(f"{c.text} could not be met: {c.criterion} reaches {value:.4g} N, {value - limit:.4g} N "
                         f"({100 * (value - limit) / limit:.1f} %) over its limit {limit:.4g} N{where}")
        else:
            u = unit_of(c.column)
            excess = s.values[i] - c.bound if c.op == "<=" else c.bound - s.values[i]
            parts.append(f"{c.text} could not be met: {c.column} reaches {s.values[i]:.4g}{' ' + u if u else ''}, "
                         f"{excess:.4g}{' ' + u if u else ''} {'above' if c.op == '<=' else 'below'} the bound{where}")
    if s.failed:
        parts.append(f"{s.failed} of its runs did not finish ({s.message})")
    return f"{head}; the least violating one (design {outcome.best}): " + "; ".join(parts)


def verdicts(outcome: Outcome, design: int, *, dri: bool = True) -> dict[str, Any]:
    """Per occupant (or ``all`` without occupants): each criterion's worst value over the
    occupant's scenarios with its limit and verdict, the stroke used by the elements the
    design variables set (their largest ``max_compression_m`` [m]) and, with ``dri``, the
    DRI of every scenario re-simulated (:func:`sbhm.assess`; DRI needs the seat's
    acceleration history, which the batch does not keep; only for a model that names its
    seat node, ``roles.seat``)."""
    import sbhm

    p = outcome.problem
    ev = outcome.archive.evaluator
    rows = rows_of(outcome, design)
    x = None if design < 0 else outcome.archive.x[design]
    elements = sorted({v.element for v in p.variables if v.element is not None})
    labels = rows["occupant"].to_numpy() if "occupant" in rows.columns else np.full(len(rows), "all", dtype=object)
    dri_values = np.full(len(rows), np.nan)
    dri_limit = None
    if dri and ev is not None and p.study.model.roles.seat is not None:  # the DRI reads the seat's acceleration
        s = p.study.table.study
        for i, (scen, status) in enumerate(zip(rows["scenario"].to_numpy(), rows["status"].to_numpy())):
            if status != "ok":
                continue
            res = sbhm.simulate(ev.model(x, int(scen)), ev.scenarios.excitations[int(scen)], duration=s.duration,
                                solver=s.solver, dt=s.dt, settle=s.settle, output_dt=1e-4)
            c = sbhm.assess(res).criteria.get("dri")
            if c is not None:
                dri_values[i], dri_limit = c.value, c.limit
    out: dict[str, Any] = {}
    for label in dict.fromkeys(labels):
        mine = rows[labels == label]
        entry: dict[str, Any] = {"runs": int(len(mine)), "failed": int((mine["status"] != "ok").sum())}
        limits = occupant_limits(p.study.occupants.get(str(label))) if label != "all" else occupant_limits(None)
        passed_all = entry["failed"] == 0
        for name in p.study.criteria:
            v = mine[f"criteria.{name}.value"].to_numpy(dtype=float)
            worst = float(np.nanmax(v)) if np.isfinite(v).any() else math.nan
            ok = bool(np.all(v <= limits[name].value)) and entry["failed"] == 0
            entry[name] = {"value": _num(worst), "limit": limits[name].value, "passed": ok, "scaled": limits[name].scaled}
            passed_all &= ok
        if dri_limit is not None:
            v = dri_values[labels == label]
            worst = float(np.nanmax(v)) if np.isfinite(v).any() else math.nan
            ok = bool(np.all(v <= dri_limit))
            entry["dri"] = {"value": _num(worst), "limit": dri_limit, "passed": ok, "scaled": False}
            passed_all &= ok
        entry["stroke_m"] = {e: _num(np.nanmax(mine[f"{e}.max_compression_m"].to_numpy(dtype=float)))
                             for e in elements if f"{e}.max_compression_m" in mine.columns}
        entry["passed"] = bool(passed_all)
        out[str(label)] = entry
    return out


__all__ = ["evaluations", "infeasibility", "optimum", "pareto", "rows_of", "unit_of", "variables", "verdicts"]
