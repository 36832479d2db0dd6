"""A design's objectives and constraints over the scenario set, from its runs' rows.

For each design (docs/design-study.md):

* an objective is the worst case of its column over the scenarios — the largest value —
  (``aggregate = "worst"``) or their mean (``"mean"``);
* a constraint ``COLUMN <= b`` is judged on the largest value over the scenarios, ``>= b``
  on the smallest, a criterion's ``passed`` on the smallest margin
  ``(limit - value) / limit`` (each run against its occupant's limit). Its *violation* is
  how far that worst value lies beyond the bound, divided by ``|b|`` (1 for ``b = 0``)
  so that constraints in N and in m weigh alike; a margin is already relative;
* a design with a run that did not finish (diverged, or a value a law refused) has no
  objective (NaN) and one more violation: the number of such runs. It is never feasible.

The optimisers see the violations (scipy's and pymoo's feasibility rules: a feasible
design beats an infeasible one, among infeasible ones the smaller violations win).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from sbhm.optimise.spec import Problem


@dataclass(frozen=True)
class Score:
    """One design over the scenario set.

    ``objectives`` (aggregated, NaN when a run failed), ``worst`` (the scenario that set
    each objective's worst value; -1 for a mean), ``values`` (each constraint's worst
    value, in its column's unit; for ``passed`` the smallest margin), ``where`` (the
    scenario of that worst value), ``violations`` (>= 0, relative; the last one counts
    the runs that failed), ``failed`` and ``message`` (the first failed run's status)."""

    objectives: np.ndarray
    worst: tuple[int, ...]
    values: np.ndarray
    where: tuple[int, ...]
    violations: np.ndarray
    failed: int
    message: str

    @property
    def feasible(self) -> bool:
        return bool(np.all(self.violations <= 0.0))

    @property
    def total_violation(self) -> float:
        return float(self.violations.sum())


def score(problem: Problem, rows: pd.DataFrame) -> Score:
    """The :class:`Score` of one design from its rows (one per scenario)."""
    status = rows["status"].to_numpy()
    ok = status == "ok"
    failed = int((~ok).sum())
    message = str(status[~ok][0]) if failed else ""
    scen = rows["scenario"].to_numpy()
    objectives, worst = [], []
    for name in problem.objectives:
        col = rows[name].to_numpy(dtype=float)
        if failed:
            objectives.append(np.nan)
            worst.append(-1)
        elif problem.aggregate == "mean":
            objectives.append(float(col.mean()))
            worst.append(-1)
        else:
            i = int(np.argmax(col))
            objectives.append(float(col[i]))
            worst.append(int(scen[i]))
    values, where, violations = [], [], []
    for c in problem.constraints:
        col = rows[c.measured].to_numpy(dtype=float)[ok]
        if col.size == 0:
            values.append(np.nan)
            where.append(-1)
            violations.append(0.0)
            continue
        if c.bound is None or c.op == ">=":
            i = int(np.argmin(col))
        else:
            i = int(np.argmax(col))
        v = float(col[i])
        values.append(v)
        where.append(int(scen[ok][i]))
        if c.bound is None:
            violations.append(max(0.0, -v))
        else:
            scale = abs(c.bound) if c.bound != 0 else 1.0
            excess = v - c.bound if c.op == "<=" else c.bound - v
            violations.append(max(0.0, excess) / scale)
    violations.append(float(failed))
    return Score(np.array(objectives), tuple(worst), np.array(values), tuple(where), np.array(violations), failed, message)


def scores(problem: Problem, frame: pd.DataFrame, key: str = "design") -> dict[int, Score]:
    """:func:`score` of every design in ``frame`` (grouped by ``key``)."""
    return {int(d): score(problem, rows) for d, rows in frame.groupby(key, sort=True)}


def satisfied(problem: Problem, s: Score) -> list[bool]:
    """Whether each constraint holds for the design of score ``s``."""
    return [bool(v <= 0.0) and not s.failed for v in s.violations[:-1]]


def pareto_mask(F: np.ndarray) -> np.ndarray:
    """True for the rows of ``F`` (designs x objectives, to minimise) that no other row
    dominates (no worse in every objective, better in one)."""
    n = F.shape[0]
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        if not keep[i]:
            continue
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        if dominated.any():
            keep[i] = False
    return keep


__all__ = ["Score", "pareto_mask", "satisfied", "score", "scores"]
