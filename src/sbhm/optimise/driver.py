"""The optimisers: scipy's differential evolution (one objective) and pymoo's NSGA-II (the
Pareto front of two or more), each generation one batch of runs, resumable.

* **Differential evolution** (``scipy.optimize.differential_evolution``): seeded,
  ``vectorized=True`` with ``updating="deferred"``, so each generation's trial population
  is one call, hence one batch; ``init="latinhypercube"``, ``polish=False`` (a polish would
  evaluate designs one by one); the constraints, and a design's failed runs, go in as one
  ``NonlinearConstraint`` of the violations (:mod:`sbhm.optimise.aggregate`), so scipy's
  feasibility rules apply [1]. ``population`` is scipy's ``popsize`` (members =
  population x variables), ``generations`` its ``maxiter``, ``tol`` its ``tol``.
* **NSGA-II** (``pymoo.algorithms.moo.nsga2.NSGA2``) [2]: seeded, the population
  evaluated as one batch per generation (``elementwise=False``), constraints as
  inequalities ``G <= 0`` (pymoo's constraint domination). ``population`` is its
  ``pop_size``, ``generations`` its ``n_gen``.

Every design evaluated is kept in an :class:`Archive` keyed by its exact float64 vector.
Resuming runs the optimiser again from the start with the same seed: a design the stored
batches hold is answered from them, so the optimiser takes the same path (same numbers,
same random draws) and only the missing batches are computed. The best design is the best
feasible one ever evaluated (DE: the lowest objective; NSGA-II: the Pareto design nearest
the ideal point once each objective is scaled to 0..1 over the front); with none feasible,
the one with the least total violation.

References
----------
[1] Lampinen J. (2002). A constraint handling approach for the differential evolution
    algorithm. Proc. 2002 Congress on Evolutionary Computation, 1468-1473.
[2] Deb K., Pratap A., Agarwal S., Meyarivan T. (2002). A fast and elitist multiobjective
    genetic algorithm: NSGA-II. IEEE Trans. Evolutionary Computation 6, 182-197.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from sbhm.optimise.aggregate import Score, pareto_mask, score
from sbhm.optimise.evaluate import Evaluator
from sbhm.optimise.spec import Problem
from sbhm.optimise.store import OptimiseStore, create_or_resume

#: called as progress(generation, generations, best) after every generation
Progress = Callable[[int, int, str], None]
#: F of a design whose runs failed, for pymoo (it is infeasible anyway)
_UNRUN = 1e30


@dataclass
class Archive:
    """Every design evaluated (ids from 0 in order of first evaluation), its runs' rows and
    its score; new designs are run by the evaluator as one batch and stored at once."""

    problem: Problem
    store: OptimiseStore
    evaluator: Evaluator | None
    keys: dict[bytes, int] = field(default_factory=dict)
    x: list[np.ndarray] = field(default_factory=list)
    generation: list[int] = field(default_factory=list)
    scores: list[Score] = field(default_factory=list)
    frames: list[pd.DataFrame] = field(default_factory=list)
    stored: int = 0  # batches in the store when the run started
    computed: int = 0  # batches computed in this run

    @classmethod
    def load(cls, problem: Problem, store: OptimiseStore, evaluator: Evaluator | None) -> "Archive":
        archive = cls(problem, store, evaluator)
        names = [v.name for v in problem.variables]
        for g in store.batches():
            frame = pd.read_parquet(store.batch_path(g))
            archive._add(frame, names, g)
        archive.stored = len(archive.frames)
        return archive

    def _add(self, frame: pd.DataFrame, names: list[str], g: int) -> None:
        for d, rows in frame.groupby("design", sort=True):
            if int(d) != len(self.x):
                raise RuntimeError(f"batch {g} of {self.store.root} breaks the design numbering")  # pragma: no cover
            x = rows[names].iloc[0].to_numpy(dtype=float)
            self.keys[x.tobytes()] = int(d)
            self.x.append(x)
            self.generation.append(g)
            self.scores.append(score(self.problem, rows))
        self.frames.append(frame)

    @property
    def batches(self) -> int:
        return len(self.frames)

    def evaluate(self, X: np.ndarray) -> list[int]:
        """Design ids of the rows of ``X``; the new ones are run (one batch) and stored."""
        X = np.ascontiguousarray(np.atleast_2d(np.asarray(X, dtype=float)))
        ids: list[int] = []
        new: list[np.ndarray] = []
        for x in X:
            key = x.tobytes()
            if key not in self.keys:
                self.keys[key] = len(self.x) + len(new)
                new.append(x.copy())
            ids.append(self.keys[key])
        if new:
            if self.evaluator is None:
                raise RuntimeError("a finished optimisation asked for a design it did not store")  # pragma: no cover
            g = self.batches
            first = len(self.x)
            frame = self.evaluator.run(np.array(new))
            frame.insert(0, "design", frame.pop("row").to_numpy() + first)
            frame.insert(1, "generation", np.full(len(frame), g, dtype=np.int64))
            for j, v in enumerate(self.problem.variables):
                frame.insert(2 + j, v.name, np.array([new[r][j] for r in frame["design"].to_numpy() - first]))
            self.store.write_batch(g, frame)
            self._add(frame, [v.name for v in self.problem.variables], g)
            self.computed += 1
        return ids

    def frame(self) -> pd.DataFrame:
        return pd.concat(self.frames, ignore_index=True) if self.frames else pd.DataFrame()

    # ------------------------------------------------------------------ choices

    def feasible(self) -> list[int]:
        return [d for d, s in enumerate(self.scores) if s.feasible]

    def best(self) -> int:
        """The best feasible design (single objective: lowest; several: the Pareto design
        nearest the ideal point, objectives scaled to 0..1 over the front), else the
        design with the least total violation (lowest id on ties)."""
        ok = self.feasible()
        if not ok:
            return min(range(len(self.scores)), key=lambda d: (self.scores[d].total_violation, d))
        if len(self.problem.objectives) == 1:
            return min(ok, key=lambda d: (float(self.scores[d].objectives[0]), d))
        front = self.pareto()
        F = np.array([self.scores[d].objectives for d in front])
        span = F.max(axis=0) - F.min(axis=0)
        unit = (F - F.min(axis=0)) / np.where(span > 0, span, 1.0)
        dist = np.sqrt((unit**2).sum(axis=1))
        return front[int(np.lexsort((np.array(front), dist))[0])]

    def pareto(self) -> list[int]:
        """The feasible designs that no other feasible design dominates, by id."""
        ok = self.feasible()
        if not ok:
            return []
        F = np.array([self.scores[d].objectives for d in ok])
        mask = pareto_mask(F)
        return [d for d, m in zip(ok, mask) if m]

    def history(self) -> list[dict[str, Any]]:
        """One entry per batch: designs and runs so far and the best so far."""
        out: list[dict[str, Any]] = []
        multi = len(self.problem.objectives) > 1
        runs = 0
        for g, frame in enumerate(self.frames):
            runs += int((~frame["status"].str.startswith("invalid design")).sum())
            upto = [d for d in range(len(self.x)) if self.generation[d] <= g]
            ok = [d for d in upto if self.scores[d].feasible]
            entry: dict[str, Any] = {"generation": g, "evaluations": len(upto), "runs": runs}
            if multi:
                F = np.array([self.scores[d].objectives for d in ok]) if ok else np.zeros((0, len(self.problem.objectives)))
                entry["pareto_size"] = int(pareto_mask(F).sum()) if ok else 0
                entry["best_objectives"] = [float(v) for v in F.min(axis=0)] if ok else None
            else:
                best = min(ok, key=lambda d: (float(self.scores[d].objectives[0]), d)) if ok else None
                entry["best_objective"] = float(self.scores[best].objectives[0]) if best is not None else None
                entry["best_design"] = best
            entry["feasible"] = bool(ok)
            out.append(entry)
        return out


# --------------------------------------------------------------------------- the optimisers


def _designs(x: np.ndarray) -> np.ndarray:
    """scipy's vectorised ``x`` (variables, designs) or one design (variables,) as rows."""
    x = np.asarray(x, dtype=float)
    return x[None, :] if x.ndim == 1 else x.T


def _differential_evolution(problem: Problem, archive: Archive, progress: Progress) -> None:
    from scipy.optimize import NonlinearConstraint, differential_evolution

    t = problem.table

    def objective(x: np.ndarray) -> np.ndarray:
        ids = archive.evaluate(_designs(x))
        f = np.array([archive.scores[d].objectives[0] for d in ids])
        out = np.where(np.isfinite(f), f, np.inf)
        return out if np.asarray(x).ndim > 1 else out[0]

    def violations(x: np.ndarray) -> np.ndarray:
        ids = archive.evaluate(_designs(x))
        v = np.array([archive.scores[d].violations for d in ids]).T  # (constraints + 1, designs)
        return v if np.asarray(x).ndim > 1 else v[:, 0]

    state = {"generation": 0}

    def callback(xk: np.ndarray, convergence: float | None = None) -> bool:
        state["generation"] += 1
        progress(state["generation"], t.generations, _best_text(problem, archive))
        return False

    kwargs: dict[str, Any] = dict(
        strategy="best1bin", maxiter=t.generations, popsize=t.population or 15, tol=t.tol, mutation=(0.5, 1.0),
        recombination=0.7, init="latinhypercube", polish=False, updating="deferred", vectorized=True,
        constraints=(NonlinearConstraint(violations, -np.inf, 0.0),), callback=callback,
    )
    seed_name = "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"
    kwargs[seed_name] = t.seed
    progress(0, t.generations, "")
    differential_evolution(objective, problem.bounds, **kwargs)
    progress(state["generation"], state["generation"], _best_text(problem, archive))  # converged before maxiter: full bar


def _nsga2(problem: Problem, archive: Archive, progress: Progress) -> None:
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.optimize import minimize

    t = problem.table
    n_obj, n_con = len(problem.objectives), len(problem.constraints) + 1
    xl = np.array([v.low for v in problem.variables])
    xu = np.array([v.high for v in problem.variables])

    class _Designs(PymooProblem):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(n_var=len(xl), n_obj=n_obj, n_ieq_constr=n_con, xl=xl, xu=xu, elementwise=False)

        def _evaluate(self, X: np.ndarray, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
            ids = archive.evaluate(X)
            F = np.array([archive.scores[d].objectives for d in ids])
            out["F"] = np.where(np.isfinite(F), F, _UNRUN)
            out["G"] = np.array([archive.scores[d].violations for d in ids])

    def callback(algorithm: Any) -> None:
        progress(int(algorithm.n_gen), t.generations, _best_text(problem, archive))

    progress(0, t.generations, "")
    minimize(_Designs(), NSGA2(pop_size=t.population or 20), ("n_gen", t.generations), seed=t.seed, callback=callback,
             verbose=False)


def _best_text(problem: Problem, archive: Archive) -> str:
    if not archive.scores:
        return ""
    d = archive.best()
    s = archive.scores[d]
    if not s.feasible:
        return "no feasible design yet"
    if len(problem.objectives) > 1:
        return f"{len(archive.pareto())} on the front"
    return f"best {s.objectives[0]:.6g}"


@dataclass(frozen=True, eq=False)
class Outcome:
    """A finished optimisation: the problem, its folder, every design and the baseline."""

    problem: Problem
    store: OptimiseStore
    archive: Archive
    baseline: pd.DataFrame
    best: int
    pareto: tuple[int, ...]


def run_optimisation(
    problem: Problem,
    out: str | os.PathLike[str],
    *,
    scheduler: str = "local",
    address: str | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
    timeout: float = 60.0,
) -> Outcome:
    """Run (or resume) ``problem`` into the folder ``out``; the baseline design is run
    first, then the optimiser (module docstring). ``scheduler``, ``address`` and
    ``workers`` as :class:`sbhm.optimise.evaluate.Evaluator`; ``progress(generation,
    generations, best)`` is called after every generation."""
    report = progress or (lambda g, n, text: None)
    with Evaluator(problem, scheduler=scheduler, address=address, workers=workers, timeout=timeout) as evaluator:
        evaluator.connect()  # a Dask scheduler that does not answer is bad input: before any file is written
        store = create_or_resume(os.fspath(out), problem)
        baseline = store.baseline()
        if baseline is None:
            baseline = evaluator.run(None)
            baseline.insert(0, "design", np.full(len(baseline), -1, dtype=np.int64))
            baseline.insert(1, "generation", np.full(len(baseline), -1, dtype=np.int64))
            baseline = baseline.drop(columns=["row"])
            store.write_baseline(baseline)
        archive = Archive.load(problem, store, evaluator)
        if problem.method == "nsga2":
            _nsga2(problem, archive, report)
        else:
            _differential_evolution(problem, archive, report)
    return Outcome(problem, store, archive, baseline, archive.best(), tuple(archive.pareto()))


__all__ = ["Archive", "Outcome", "run_optimisation"]
