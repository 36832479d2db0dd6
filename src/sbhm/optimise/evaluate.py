"""Running designs over the scenario set: each call is one batch of runs.

A design is a vector of design-variable values (:class:`sbhm.optimise.spec.Variable`).
For every design and every scenario (occupant x excitation x parameter lists of the
study) the run's model is built the way a study builds it
(:func:`sbhm.studies.runner.build_model`: seat, occupant scaling, parameter values, then
the roof and the belt placed at the seated equilibrium), with the design's values set at
their paths; all runs of all designs of one call go to one
:func:`sbhm.simulate_batch` call (``on_divergence="record"``: a diverged run gets its
sentence in ``status``), on all local cores or split into tasks on a Dask cluster.

A design that a law refuses (e.g. a load-stroke table whose force would fall) is not run:
its rows get ``status = "invalid design: ..."``. The rows carry the criteria of the study
with the limits of each run's occupant (:func:`sbhm.studies.population.occupant_limits`):
``criteria.<name>.value|limit|ratio|margin|passed``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from sbhm.batch import simulate_batch
from sbhm.errors import DivergenceError, InputError
from sbhm.excitation import Excitation
from sbhm.model import GRAVITY, Model
from sbhm.optimise.spec import Problem, Variable
from sbhm.studies import paths as P
from sbhm.studies.plan import make_plan
from sbhm.studies.population import occupant_limits
from sbhm.studies.runner import SCHEDULERS, build_model, check_execution, prepare
from sbhm.studies.spec import PEAK_CRITERIA, excitation_from_table


@dataclass(frozen=True, eq=False)
class Scenarios:
    """The scenario set: ``frame`` (``scenario`` and one column per axis), the values of
    the axes that need a model of their own (``structural``: occupant, parameter lists)
    per scenario, and each scenario's excitation."""

    frame: pd.DataFrame
    structural: tuple[str, ...]
    keys: tuple[tuple[Any, ...], ...]
    excitations: tuple[Excitation, ...]

    @property
    def count(self) -> int:
        return len(self.keys)

    def values(self, s: int) -> dict[str, Any]:
        """The structural axis values of scenario ``s``."""
        return dict(zip(self.structural, self.keys[s]))

    def label(self, s: int) -> str:
        """``occupant = 5F, excitation.peak_velocity = 10`` for scenario ``s``."""
        row = self.frame.iloc[s]
        parts = [f"{c} = {row[c]:g}" if isinstance(row[c], float) else f"{c} = {row[c]}" for c in self.frame.columns if c != "scenario"]
        return ", ".join(parts) or "the one scenario"


def scenario_set(problem: Problem) -> Scenarios:
    """The scenarios of ``problem``'s study, in its run order (the last axis fastest)."""
    study = problem.study
    plan = make_plan(study)
    cols = plan.columns(0, plan.runs)
    frame = pd.DataFrame({"scenario": cols["run"], **{a.name: cols[a.name] for a in study.axes}})
    structural = tuple(a.name for a in study.axes if a.kind != "excitation")
    exc_axes = [a.name for a in study.axes if a.kind == "excitation"]
    built: dict[tuple[Any, ...], Excitation] = {}
    excitations = []
    for s in range(plan.runs):
        combo = tuple(cols[a][s] for a in exc_axes)
        if combo not in built:
            fields = {**study.excitation_fixed, **{a.split(".", 1)[1]: v for a, v in zip(exc_axes, combo)}}
            built[combo] = excitation_from_table(fields, study.base_dir)
        excitations.append(built[combo])
    keys = tuple(tuple(cols[a][s] for a in structural) for s in range(plan.runs))
    return Scenarios(frame, structural, keys, tuple(excitations))


def _sentence(exc: Exception) -> str:
    import re

    return re.sub(r"\brun \d+, ", "", str(exc))


def batch_task(models: Sequence[Model], excitations: Sequence[Excitation], settings: dict[str, Any]) -> pd.DataFrame:
    """:func:`sbhm.simulate_batch` of these runs (one row each, ``status`` per run); a run
    the batch refuses as a whole (no static equilibrium, a step above its bound) is found
    by halving and gets its sentence. The task of one Dask worker, and the local path."""
    frames: list[pd.DataFrame] = []

    def solve(lo: int, hi: int) -> None:
        try:
            frame = simulate_batch(list(models[lo:hi]), list(excitations[lo:hi]), on_divergence="record", **settings)
        except (DivergenceError, InputError) as exc:
            if hi - lo == 1:
                frames.append(pd.DataFrame({"status": [_sentence(exc)]}, index=[lo]))
                return
            mid = (lo + hi) // 2
            solve(lo, mid)
            solve(mid, hi)
            return
        frame = frame.reset_index(drop=True)
        frame.index = range(lo, hi)
        frame["status"] = [m if m == "ok" else _sentence(RuntimeError(m)) for m in frame["status"]]
        frames.append(frame)

    if models:
        solve(0, len(models))
    return pd.concat(frames).sort_index() if frames else pd.DataFrame({"status": []})


class Evaluator:
    """Runs designs of ``problem`` over its scenario set (use as a context manager: the
    Dask client, when there is one, is closed on exit).

    Parameters
    ----------
    scheduler : {"local", "dask"}
        ``local``: one :func:`sbhm.simulate_batch` call per batch on ``workers`` numba
        threads (default all cores). ``dask``: the batch split into tasks of a
        ``dask.distributed`` cluster (the one at ``address``, or a ``LocalCluster`` of
        ``workers`` processes), each a :func:`batch_task`.
    """

    def __init__(self, problem: Problem, *, scheduler: str = "local", address: str | None = None,
                 workers: int | None = None, timeout: float = 60.0) -> None:
        check_execution(scheduler, address, workers)
        self.problem = problem
        self.scenarios = scenario_set(problem)
        self.ctx = prepare(problem.study)
        self.baseline_ctx = prepare(dataclasses.replace(problem.study, model=problem.baseline)) \
            if problem.baseline is not problem.study.model else self.ctx
        s = problem.study.table.study
        self.settings: dict[str, Any] = {"duration": s.duration, "solver": s.solver, "dt": s.dt, "settle": s.settle}
        self.scheduler, self.address, self.workers, self.timeout = scheduler, address, workers, timeout
        self._client: Any = None
        self._cluster: Any = None
        self._threads = 1
        self._supported: dict[tuple[Any, ...], float] = {}
        self._body = {e.name for e in problem.study.model.elements}
        self.runs_done = 0

    # ------------------------------------------------------------------ models

    def supported_mass(self, key: tuple[Any, ...], element: str) -> float:
        """The mass [kg] element ``element`` carries at rest in the scenarios of ``key``:
        its static force over g, with the model's own values (no design set)."""
        from sbhm.solvers.static import static_equilibrium

        k = (key, element)
        if k not in self._supported:
            model = build_model(self.ctx, dict(zip(self.scenarios.structural, key)))
            eq = static_equilibrium(model)
            names = model.node_names
            el = model.element(element)
            d = eq.u[names.index(el.lower)] - eq.u[names.index(el.upper)]
            force = el.force(float(d), 0.0, float(eq.pset[[e.name for e in model.elements].index(element)]))
            self._supported[k] = force / GRAVITY
        return self._supported[k]

    def design_values(self, x: np.ndarray, key: tuple[Any, ...]) -> dict[str, float]:
        """The numbers design ``x`` sets in the scenarios of structural ``key``, by path."""
        values = dict(zip(self.scenarios.structural, key))
        occupant = values.get("occupant")
        out: dict[str, float] = {}
        for v, xv in zip(self.problem.variables, x):
            if v.occupant is not None and v.occupant != occupant:
                continue
            out.update({p: self.number(v, float(xv), key) for p in v.paths})
        return self._ordered(out)

    def _ordered(self, values: dict[str, float]) -> dict[str, float]:
        """``values`` in an order in which setting them one at a time (as a study does)
        keeps every table valid on the way: of the points of one table, those that rise
        are set from the last to the first, then those that fall from the first to the
        last (so a non-decreasing table stays so between the steps)."""
        plain: dict[str, float] = {}
        tables: dict[tuple[str, tuple[str, ...]], list[tuple[int, str, float]]] = {}
        for path, value in values.items():
            pp = P.parse(path)
            if pp.index is None or pp.kind != "element" or pp.target not in self._body:
                plain[path] = value
            else:
                tables.setdefault((pp.target, pp.attrs), []).append((pp.index, path, value))
        for points in tables.values():
            now = {i: P.check(P.parse(path), self.problem.study.model) for i, path, _ in points}
            rise = sorted((p for p in points if p[2] > now[p[0]]), key=lambda p: -p[0])
            fall = sorted((p for p in points if p[2] <= now[p[0]]), key=lambda p: p[0])
            plain.update({path: value for _, path, value in rise + fall})
        return plain

    def number(self, v: Variable, x: float, key: tuple[Any, ...]) -> float:
        """The number variable ``v`` at value ``x`` sets in the scenarios of ``key``."""
        if v.rule == "mass":
            return x * self.problem.study.occupants[dict(zip(self.scenarios.structural, key))["occupant"]].total_mass
        if v.rule == "supported_mass":
            return x * self.supported_mass(key, v.element or "")
        return x

    def model(self, x: np.ndarray | None, scenario: int) -> Model:
        """The model of one run: design ``x`` (``None``: the baseline) in ``scenario``."""
        key = self.scenarios.keys[scenario]
        values = dict(zip(self.scenarios.structural, key))
        if x is None:
            return build_model(self.baseline_ctx, values)
        return build_model(self.ctx, {**values, **self.design_values(np.asarray(x, dtype=float), key)})

    # ------------------------------------------------------------------ runs

    def run(self, X: np.ndarray | None) -> pd.DataFrame:
        """One row per design (``row``: its index in ``X``; ``X = None``: the baseline as
        row 0) and scenario: the scenario's axes, ``status`` and the result columns."""
        sc = self.scenarios
        designs: list[np.ndarray | None] = [None] if X is None else [np.asarray(x, dtype=float) for x in np.atleast_2d(X)]
        rows: list[tuple[int, int]] = []
        runs: list[int] = []
        models: list[Model] = []
        excitations: list[Excitation] = []
        status: dict[int, str] = {}
        for p, x in enumerate(designs):
            built: dict[tuple[Any, ...], Model | str] = {}
            for s, key in enumerate(sc.keys):
                if key not in built:
                    try:
                        built[key] = self.model(x, s)
                    except InputError as exc:
                        built[key] = f"invalid design: {exc}"
                m = built[key]
                if isinstance(m, str):
                    status[len(rows)] = m
                else:
                    runs.append(len(rows))
                    models.append(m)
                    excitations.append(sc.excitations[s])
                rows.append((p, s))
        frame = self._simulate(models, excitations)
        n = len(rows)
        out: dict[str, Any] = {"row": np.array([r[0] for r in rows], dtype=np.int64),
                               "scenario": np.array([r[1] for r in rows], dtype=np.int64)}
        scen = sc.frame.iloc[out["scenario"]].reset_index(drop=True)
        for c in sc.frame.columns:
            if c != "scenario":
                out[c] = scen[c].to_numpy()
        st = np.full(n, "ok", dtype=object)
        for i, message in status.items():
            st[i] = message
        idx = np.asarray(runs, dtype=np.int64)
        if len(frame):
            st[idx] = frame["status"].to_numpy()
        out["status"] = st.astype(str)
        for name in self.problem.columns:
            if name.startswith("criteria."):
                continue
            col = np.full(n, np.nan)
            if name in frame.columns and len(frame):
                col[idx] = frame[name].to_numpy(dtype=float)
            out[name] = col
        self._criteria(out, scen)
        self.runs_done += len(models)
        return pd.DataFrame(out)

    def _criteria(self, out: dict[str, Any], scen: pd.DataFrame) -> None:
        study = self.problem.study
        labels = scen["occupant"].to_numpy() if "occupant" in scen.columns else None
        limits = {label: occupant_limits(study.occupants[label]) for label in study.occupants}
        default = occupant_limits(None)
        n = len(out["row"])
        for name in study.criteria:
            section, f = PEAK_CRITERIA[name]
            value = out[f"{section}.{f}"]
            if labels is not None:
                limit = np.array([limits[label][name].value for label in labels], dtype=float)
            else:
                limit = np.full(n, default[name].value)
            passed = pd.array(value <= limit, dtype="boolean")
            passed[np.isnan(value)] = pd.NA
            out[f"criteria.{name}.value"] = value
            out[f"criteria.{name}.limit"] = limit
            out[f"criteria.{name}.ratio"] = value / limit
            out[f"criteria.{name}.margin"] = (limit - value) / limit
            out[f"criteria.{name}.passed"] = passed

    def _simulate(self, models: list[Model], excitations: list[Excitation]) -> pd.DataFrame:
        if not models:
            return pd.DataFrame({"status": []})
        if self.scheduler == "local":
            return batch_task(models, excitations, {**self.settings, "workers": self.workers})
        client = self._dask()
        settings = {**self.settings, "workers": self._threads}
        slots = 2 * max(1, len(client.scheduler_info()["workers"]))
        bounds = np.linspace(0, len(models), min(slots, len(models)) + 1).astype(int)
        futures = [client.submit(batch_task, models[a:b], excitations[a:b], settings, pure=False)
                   for a, b in zip(bounds[:-1], bounds[1:])]
        frames = client.gather(futures)
        for frame, a in zip(frames, bounds[:-1]):
            frame.index = frame.index + a
        return pd.concat(frames)

    # ------------------------------------------------------------------ dask

    def _dask(self) -> Any:
        if self._client is not None:
            return self._client
        import logging

        from distributed import Client, LocalCluster

        if self.address is None:
            self._cluster = LocalCluster(n_workers=self.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=logging.ERROR)
            self._client = Client(self._cluster, timeout=self.timeout)
        else:
            try:
                self._client = Client(self.address, timeout=self.timeout)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"--address {self.address}: no Dask scheduler answered within {self.timeout:g} s ({exc})") from None
        self._client.wait_for_workers(1, timeout=self.timeout)
        info = self._client.scheduler_info()["workers"]
        cores = self._client.run(os.cpu_count)
        per_host: dict[str, int] = {}
        for w in info.values():
            per_host[w["host"]] = per_host.get(w["host"], 0) + int(w["nthreads"])
        self._threads = max(1, min((cores.get(a) or 1) // per_host[w["host"]] for a, w in info.items()))
        return self._client

    def connect(self) -> None:
        """Start or reach the Dask cluster now (``scheduler="dask"``; nothing for local)."""
        if self.scheduler == "dask":
            self._dask()

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def __enter__(self) -> "Evaluator":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


__all__ = ["Evaluator", "SCHEDULERS", "Scenarios", "batch_task", "scenario_set"]
