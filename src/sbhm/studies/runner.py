"""Running a study: chunks of runs through the compiled batch kernel, here or on Dask.

Each run's model is built in the order the study file reads (docs/studies.md): the
model with its seat (``seat.*`` values), scaled to the run's occupant, its parameter
values set (absolute values, on the scaled model), then the roof and the lap belt
placed at the seated equilibrium (``roof.*``, ``belt.*``), then the values of the
parameters of the roof and belt elements.

Runs that share everything but numbers the kernel takes per run (damping, linear
stiffness, masses, gaps, absorber fields: :func:`sbhm.model_variants`) are one batch
of variants, so a study builds one :class:`~sbhm.Model` per occupant and structural
value, not per run. :func:`run_kernel` is the one place that calls the kernel,
:func:`sbhm.simulate_batch`, for every solver; it takes section peaks, element peaks and
deflection ranges from the batch's own columns. A run that diverges (or whose step is
above its stability bound) does not stop the study: its row gets ``status`` = the
sentence of the error and NaN peaks.
"""

from __future__ import annotations

import itertools
import math
import os
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from sbhm.batch import simulate_batch
from sbhm.errors import DivergenceError, InputError
from sbhm.excitation import Excitation
from sbhm.library import Seat
from sbhm.model import Model, Roles, Section
from sbhm.studies import paths as P
from sbhm.studies.plan import Plan, make_plan
from sbhm.studies.population import occupant_limits, scale_occupant
from sbhm.studies.spec import PEAK_CRITERIA, SeatTable, Study, attach, base_model, belt_of, excitation_from_table, roof_of
from sbhm.studies.store import StudyStore, create_or_resume
from sbhm.variants import model_variants

#: the solvers a study runs through :func:`sbhm.simulate_batch`: all of them
BATCH_SOLVERS = ("adaptive", "euler", "rk4")
#: the fields of :class:`sbhm.Peak`, as :func:`sbhm.simulate_batch` names its columns
PEAK_FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")
#: the deflection-range columns of every element [m]
RANGE_FIELDS = ("max_compression_m", "max_extension_m")
#: what a section renamed for the kernel is called there (see :func:`kernel_names`)
_SECTION_ALIAS = "__section__."
SCHEDULERS = ("local", "dask")

Progress = Callable[[int, int], None]


@dataclass(frozen=True, eq=False)
class RunContext:
    """Everything a worker needs to compute any chunk of a study (picklable)."""

    study: Study
    plan: Plan
    full_model: Model = field(repr=False)  # the model as built for the first run (names)
    sections: tuple[str, ...]
    elements: tuple[str, ...]
    structural: tuple[str, ...]  # axes that need a model of their own
    variant: dict[str, str]  # axis -> model_variants name
    excitations: dict[tuple[Any, ...], Excitation] = field(repr=False)
    columns: tuple[str, ...] = ()


def prepare(study: Study) -> RunContext:
    """The run context of ``study`` (plan, axis classes, excitations built once)."""
    m = study.table.model
    full = attach(study.model, roof_of(m), belt_of(m))
    channels = study.table.outputs.channels
    sections = tuple(s.name for s in full.sections if channels is None or s.name in channels)
    elements = tuple(e.name for e in full.elements if channels is None or e.name in channels) if study.table.outputs.elements else ()
    attached = len(full.elements) > len(study.model.elements)
    body = {e.name for e in study.model.elements}
    structural: list[str] = []
    variant: dict[str, str] = {}
    for axis in study.axes:
        if axis.kind == "occupant":
            structural.append(axis.name)
        elif axis.kind == "parameter":
            pp = P.parse(axis.name)
            name = None if pp.kind in P.HARDWARE_FIELDS else P.variant_name(pp, full)
            on_body = pp.kind == "node" or pp.target in body
            # with a roof or belt placed at the seated equilibrium, a number that moves
            # the equilibrium must come before they are placed: a model of its own
            if name is None or (attached and on_body and pp.attrs[-1] != "damping"):
                structural.append(axis.name)
            else:
                variant[axis.name] = name
    exc_axes = [a for a in study.axes if a.kind == "excitation"]
    prebuilt: dict[tuple[Any, ...], Excitation] = {}
    if all(a.discrete for a in exc_axes) and math.prod(len(a.levels) for a in exc_axes) <= 10_000:
        for combo in itertools.product(*(a.levels for a in exc_axes)):
            prebuilt[combo] = _excitation(study, dict(zip((a.name for a in exc_axes), combo)))
    ctx = RunContext(study, make_plan(study), full, sections, elements, tuple(structural), variant, prebuilt)
    empty = compute_chunk(ctx, 0, 0)
    return RunContext(study, ctx.plan, full, sections, elements, tuple(structural), variant, prebuilt, tuple(empty.columns))


def _excitation(study: Study, values: Mapping[str, Any]) -> Excitation:
    fields = {**study.excitation_fixed, **{k.split(".", 1)[1]: v for k, v in values.items()}}
    return excitation_from_table(fields, study.base_dir)


def build_model(ctx: RunContext, values: Mapping[str, Any]) -> Model:
    """The model of one run from its structural axis values (module docstring order)."""
    study = ctx.study
    m = study.table.model
    hw = {k: {a.split(".", 1)[1]: v for a, v in values.items() if a.startswith(k + ".")} for k in ("seat", "roof", "belt")}
    model = study.model
    if hw["seat"]:
        current = m.seat.model_dump() if isinstance(m.seat, SeatTable) else {}
        model = base_model(m, study.base_dir, study.file_model, Seat(**{**current, **hw["seat"]}))
    if "occupant" in values:
        occ = study.table.occupants
        assert occ is not None
        model = scale_occupant(model, study.occupants[values["occupant"]].total_mass,
                               reference_mass=occ.reference_mass, keep=occ.keep)
    numbers = {**study.parameters_fixed, **{k: v for k, v in values.items() if k != "occupant" and k.split(".")[0] in ("nodes", "elements")}}
    later = {}
    for path, value in numbers.items():
        pp = P.parse(path)
        if pp.kind == "element" and pp.target not in {e.name for e in model.elements}:
            later[path] = value  # an element of the roof or the belt
        else:
            model = P.apply(model, pp, float(value))
    model = attach(model, roof_of(m, hw["roof"]), belt_of(m, hw["belt"]))
    for path, value in later.items():
        model = P.apply(model, P.parse(path), float(value))
    return model


def _sentence(exc: Exception) -> str:
    """The error of one run, without the batch's run numbering."""
    text = str(exc)
    text = re.sub(r"\brun \d+, ", "", text)
    text = re.sub(r"for run \d+ of the variants", "for this run", text)
    return text


def output_columns(
    model: Model, sections: Sequence[str], elements: Sequence[str], alias: Mapping[str, str] | None = None
) -> dict[str, str]:
    """The peak columns of a study of ``model`` that keeps ``sections`` and ``elements``,
    in order, each with the :func:`sbhm.simulate_batch` column it is taken from.

    Sections give ``<section>.<field>`` (:data:`PEAK_FIELDS`); elements
    ``<element>.<field>`` (an element that is the whole of a section of its own name
    shares that section's columns; an element named like a section of other elements is
    ``elements.<element>.<field>``), then ``<element>.max_compression_m`` and
    ``<element>.max_extension_m`` [m] (:data:`RANGE_FIELDS`). ``alias`` gives the
    kernel's name of a renamed section (:func:`kernel_names`).
    """
    alias = alias or {}
    own = {s.name: s.elements for s in model.sections}
    names = {f"{s}.{f}": f"{alias.get(s, s)}.{f}" for s in sections for f in PEAK_FIELDS}
    for e in elements:
        if own.get(e) == (e,):
            continue  # the section of this element alone: its columns are the element's
        prefix = e if e not in own else f"elements.{e}"
        names.update({f"{prefix}.{f}": f"{e}.{f}" for f in PEAK_FIELDS})
    names.update({f"{e}.{f}": f"{e}.{f}" for e in elements for f in RANGE_FIELDS})
    return names


def kernel_names(model: Model) -> tuple[Model, dict[str, str]]:
    """``model`` as the kernel gets it, and the kernel's name of each section renamed.

    :func:`sbhm.simulate_batch` leaves out the peaks of an element named like a section
    (the same cut in the built-in models). Where such a section is not that element
    alone, the section is renamed for the kernel (``__section__.<name>``; a name only,
    no number changes) so that the batch reports both; :func:`output_columns` names
    them back (the section ``<name>``, the element ``elements.<name>``)."""
    elements = {e.name for e in model.elements}
    alias = {s.name: _SECTION_ALIAS + s.name for s in model.sections if s.name in elements and s.elements != (s.name,)}
    if not alias:
        return model, {}
    sections = tuple(Section(alias.get(s.name, s.name), s.elements) for s in model.sections)
    roles = {k: alias.get(v, v) for k, v in model.roles.to_dict().items()}
    return model.replace(sections=sections, roles=Roles(**roles)), alias


def run_kernel(
    ctx: RunContext, model: Model, variant_columns: Mapping[str, np.ndarray], excitations: Sequence[Excitation],
    threads: int | None,
) -> tuple[dict[str, np.ndarray], dict[int, str]]:
    """The peak columns (:func:`output_columns`, with study names) of the runs of one
    model, and the error of each failed run (by position in ``excitations``).

    The one place where a study calls the simulation kernel: :func:`sbhm.simulate_batch`
    for every solver, with ``on_divergence="record"``, so a run that diverges gets its
    sentence and the others go on. An :class:`~sbhm.errors.InputError` of the batch as a
    whole (a run's step above its stability bound, a run with no static equilibrium)
    names only the first such run: then the runs are split in halves until each failing
    run is found (the other runs' numbers do not depend on the split)."""
    s = ctx.study.table.study
    n = len(excitations)
    out: dict[str, np.ndarray] = {}
    failed: dict[int, str] = {}
    if n == 0:
        return out, failed
    kernel_model, alias = kernel_names(model)
    source = output_columns(ctx.full_model, ctx.sections, ctx.elements, alias)
    same_excitation = all(e is excitations[0] for e in excitations)

    def solve(idx: np.ndarray) -> None:
        runs = model_variants(kernel_model, {k: v[idx] for k, v in variant_columns.items()}) if variant_columns else kernel_model
        # one excitation for every run is broadcast by the batch (packed once, the same numbers)
        exc = excitations[0] if same_excitation and variant_columns else [excitations[i] for i in idx]
        try:
            frame = simulate_batch(runs, exc, duration=s.duration, solver=s.solver, dt=s.dt,  # type: ignore[arg-type]
                                   settle=s.settle, workers=threads, on_divergence="record")
        except (DivergenceError, InputError) as exc_:
            if idx.size == 1:
                failed[int(idx[0])] = _sentence(exc_)
                return
            solve(idx[: idx.size // 2])
            solve(idx[idx.size // 2 :])
            return
        for i, message in zip(idx, frame["status"]):
            if message != "ok":
                failed[int(i)] = _sentence(RuntimeError(message))
        for name, col in source.items():
            if name not in out:
                out[name] = np.full(n, np.nan)
            out[name][idx] = frame[col].to_numpy(dtype=float)

    solve(np.arange(n))
    return out, failed


class _Missing(dict):  # type: ignore[type-arg]
    def __init__(self, data: Mapping[str, np.ndarray], n: int) -> None:
        super().__init__(data)
        self.n = n

    def __missing__(self, key: str) -> np.ndarray:
        return np.full(self.n, np.nan)


def compute_chunk(ctx: RunContext, start: int, stop: int, threads: int | None = None) -> pd.DataFrame:
    """The result rows of runs ``start .. stop - 1`` (the task of one chunk)."""
    study = ctx.study
    cols = ctx.plan.columns(start, stop)
    n = stop - start
    status = np.full(n, "ok", dtype=object)
    exc_names = [a.name for a in study.axes if a.kind == "excitation"]
    excitations: list[Excitation | None] = []
    for i in range(n):
        key = tuple(cols[a][i] for a in exc_names)
        exc = ctx.excitations.get(key)
        if exc is None:
            try:
                exc = _excitation(study, dict(zip(exc_names, key)))
            except InputError as err:
                status[i] = f"excitation: {err}"
        excitations.append(exc)
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i in range(n):
        if excitations[i] is not None:
            groups.setdefault(tuple(cols[a][i] for a in ctx.structural), []).append(i)
    peaks: dict[str, np.ndarray] = {}
    for key, members in groups.items():
        idx = np.asarray(members)
        try:
            model = build_model(ctx, dict(zip(ctx.structural, key)))
        except InputError as err:
            status[idx] = str(err)
            continue
        got, failed = run_kernel(ctx, model, {ctx.variant[a]: cols[a][idx] for a in ctx.variant},
                                 [excitations[i] for i in members], threads)  # type: ignore[misc]
        for name, values in got.items():
            peaks.setdefault(name, np.full(n, np.nan))[idx] = values
        for j, message in failed.items():
            status[idx[j]] = message
    return _frame(ctx, cols, status, _Missing(peaks, n))


def _frame(ctx: RunContext, cols: dict[str, np.ndarray], status: np.ndarray, peaks: Mapping[str, np.ndarray]) -> pd.DataFrame:
    study = ctx.study
    data: dict[str, Any] = {"run": cols["run"]}
    for axis in study.axes:
        data[axis.name] = cols[axis.name]
    data["status"] = status.astype(str) if status.size else np.array([], dtype=object)
    outputs = {name: peaks[name] for name in output_columns(ctx.full_model, ctx.sections, ctx.elements)}
    data.update(outputs)
    labels = cols.get("occupant")
    limits = {label: occupant_limits(study.occupants[label]) for label in study.occupants} if labels is not None else {}
    default = occupant_limits(None)
    for name in study.criteria:
        section, f = PEAK_CRITERIA[name]
        value = outputs[f"{section}.{f}"]
        if labels is not None:
            limit = np.array([limits[label][name].value for label in labels], dtype=float)
            scaled = np.array([limits[label][name].scaled for label in labels], dtype=bool)
        else:
            limit = np.full(value.size, default[name].value)
            scaled = np.zeros(value.size, dtype=bool)
        passed = pd.array(value <= limit, dtype="boolean")
        passed[np.isnan(value)] = pd.NA
        data[f"criteria.{name}.value"] = value
        data[f"criteria.{name}.limit"] = limit
        data[f"criteria.{name}.passed"] = passed
        data[f"criteria.{name}.scaled"] = scaled
    return pd.DataFrame(data)


# --------------------------------------------------------------------------- execution


def check_execution(scheduler: str, address: str | None, workers: int | None) -> None:
    """Refuse a scheduler, address and worker count that do not go together (the
    ``--scheduler``, ``--address`` and ``--workers`` of ``sbhm study run`` and
    ``sbhm optimise``): local workers are numba threads, at most the cores numba uses."""
    if scheduler not in SCHEDULERS:
        raise InputError(f"--scheduler must be local or dask, got {scheduler!r}")
    if address is not None and scheduler != "dask":
        raise InputError("--address names a Dask scheduler; add --scheduler dask")
    if workers is not None and not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise InputError(f"--workers must be an integer >= 1, got {workers!r}")
    if scheduler == "local" and workers is not None:
        import numba

        limit = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
        if workers > limit:
            raise InputError(f"--workers must be at most {limit} threads here, got {workers}")


def run_study(
    study: Study,
    out: str | os.PathLike[str],
    *,
    scheduler: str = "local",
    address: str | None = None,
    workers: int | None = None,
    chunk: int | None = None,
    progress: Progress | None = None,
    timeout: float = 60.0,
) -> StudyStore:
    """Run (or resume) ``study`` into the folder ``out``; returns the finished store.

    Parameters
    ----------
    scheduler : {"local", "dask"}
        ``local``: chunks one after the other, each on all cores (``workers`` numba
        threads). ``dask``: chunks are tasks of a ``dask.distributed`` cluster, the one
        at ``address`` (``tcp://host:port``) or a ``LocalCluster`` of ``workers``
        processes; the chunks are written here as they finish.
    chunk : int, optional
        Runs per chunk (default :func:`sbhm.studies.store.default_chunk`); a resumed
        study keeps its own.
    progress : callable, optional
        Called as ``progress(done_runs, total_runs)`` after every chunk.
    timeout : float
        Seconds to wait for the Dask scheduler and workers.
    """
    check_execution(scheduler, address, workers)
    ctx = prepare(study)
    layout = {"per_scenario": ctx.plan.per_scenario, "ranges": [a.name for a in ctx.plan.ranges]}
    store = create_or_resume(os.fspath(out), study, ctx.plan.runs, ctx.columns, chunk, layout)
    pending = store.pending()
    done = store.runs - sum(b - a for a, b in map(store.bounds, pending))
    report = progress or (lambda d, t: None)
    report(done, store.runs)
    if scheduler == "local":
        for c in pending:
            a, b = store.bounds(c)
            store.write_chunk(c, compute_chunk(ctx, a, b, workers))
            done += b - a
            report(done, store.runs)
    else:
        _run_dask(ctx, store, pending, address, workers, timeout, done, report)
    if not store.complete:
        store.finish()
    return store


def _run_dask(ctx: RunContext, store: StudyStore, pending: list[int], address: str | None, workers: int | None,
              timeout: float, done: int, report: Progress) -> None:
    import logging

    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if address is None:
        n_workers = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
        client = Client(cluster, timeout=timeout)
    else:
        try:
            client = Client(address, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--address {address}: no Dask scheduler answered within {timeout:g} s ({exc})") from None
    try:
        client.wait_for_workers(1, timeout=timeout)
        threads = _threads_per_task(client)
        shared = client.scatter(ctx, broadcast=True)
        slots = 2 * max(1, len(client.scheduler_info()["workers"]))
        queue = list(pending)
        chunk_of = {}
        running = as_completed()
        token = f"{ctx.study.sha256[:12]}-{time.time_ns()}"

        def submit() -> None:
            c = queue.pop(0)
            fut = client.submit(compute_chunk, shared, *store.bounds(c), threads, key=f"sbhm-chunk-{token}-{c}", pure=False)
            chunk_of[fut.key] = c
            running.add(fut)

        for _ in range(min(slots, len(queue))):
            submit()
        for fut in running:
            c = chunk_of.pop(fut.key)
            frame = fut.result()
            fut.release()
            store.write_chunk(c, frame)
            a, b = store.bounds(c)
            done += b - a
            report(done, store.runs)
            if queue:
                submit()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _threads_per_task(client: Any) -> int:
    """Numba threads per task so that the tasks running at once on a host share its
    cores: its cores over the Dask threads of all its workers (the least over hosts)."""
    workers = client.scheduler_info()["workers"]
    cores = client.run(os.cpu_count)
    per_host: dict[str, int] = {}
    for w in workers.values():
        per_host[w["host"]] = per_host.get(w["host"], 0) + int(w["nthreads"])
    return max(1, min((cores.get(a) or 1) // per_host[w["host"]] for a, w in workers.items()))


def time_per_run(ctx: RunContext, runs: int = 4, threads: int | None = None) -> float:
    """Seconds per run of the first ``runs`` runs (after one untimed pass that compiles
    or loads the kernel), for ``sbhm study check``'s estimate."""
    k = max(1, min(runs, ctx.plan.runs))
    compute_chunk(ctx, 0, k, threads)
    t0 = time.perf_counter()
    compute_chunk(ctx, 0, k, threads)
    return (time.perf_counter() - t0) / k


__all__ = [
    "BATCH_SOLVERS", "PEAK_FIELDS", "RANGE_FIELDS", "RunContext", "build_model", "compute_chunk", "kernel_names",
    "output_columns", "prepare", "run_kernel", "run_study", "time_per_run",
]
