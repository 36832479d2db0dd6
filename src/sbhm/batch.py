"""``simulate_batch``: many runs of one model structure in one parallel compiled kernel."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from sbhm._checks import finite
from sbhm.errors import DivergenceError, InputError
from sbhm.excitation import Excitation
from sbhm.model import GRAVITY, Model
from sbhm.simulate import ADAPTIVE_DT, ADAPTIVE_MAX_STEP, DEFAULT_DT, DEFAULT_SOLVER, METHODS, settle_seconds
from sbhm.solvers import kernel as K
from sbhm.solvers import layout as L
from sbhm.solvers.packing import PackedExcitation, PackedModel, pack_excitation, pack_model
from sbhm.solvers.stability import check_step, run_bound, run_bounds
from sbhm.solvers.static import initial_sets, static_equilibrium
from sbhm.variants import ModelVariants

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

PEAK_FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")


def simulate_batch(
    models: Model | Sequence[Model] | ModelVariants,
    excitations: Excitation | Sequence[Excitation],
    *,
    duration: float = 0.5,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
    workers: int | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = ADAPTIVE_MAX_STEP,
    event_tol: float = 1e-7,
    on_divergence: Literal["raise", "record"] = "raise",
) -> "pd.DataFrame":
    """Peaks of many runs, computed in parallel by the compiled kernel.

    Parameters
    ----------
    models : Model, sequence of Model, or ModelVariants
        One model; models of the same structure (same nodes, elements, laws, table
        lengths and sections; any parameter values); or the variants of one model from
        :func:`sbhm.model_variants` (no Python model per run: the fast way to many runs).
    excitations : Excitation or sequence of Excitation
        Broadcast against the runs (a single one is used for every run).
    duration, solver, dt, settle, rtol, atol, max_step, event_tol
        As :func:`sbhm.simulate`. With ``"adaptive"`` each run takes its own steps (in
        its own thread) and no step bound applies.
    workers : int, optional
        Threads to use (default: all cores numba sees).
    on_divergence : {"raise", "record"}
        ``"raise"`` (default) raises :class:`~sbhm.errors.DivergenceError` for the first
        run that diverges; ``"record"`` gives that run NaN peaks and the one-sentence
        error in its ``status`` column, and the other runs go on.

    Returns
    -------
    pandas.DataFrame
        One row per run (index ``run``): columns ``<section>.<field>`` for every section
        and field of :class:`sbhm.Peak` (N and s); the same for every element whose name
        is not also a section's (an element and a section of one name are the same cut in
        the built-in models); ``<element>.max_compression_m`` and
        ``<element>.max_extension_m`` (its deflection range [m], see
        :class:`sbhm.result.DeflectionRange`) for every element; and ``status``
        (``"ok"`` or the error of a diverged run). For models given as ``Model`` objects
        the numbers are identical to ``sbhm.simulate(models[i], excitations[i], ...)`` run
        alone; for ``ModelVariants`` the static equilibrium comes from a compiled Newton
        solve instead of scipy's, which agrees to round-off (1e-12 relative, tested).
    """
    import numba
    import pandas as pd

    exc_list = list(excitations) if isinstance(excitations, Sequence) else [excitations]
    n_models = models.runs if isinstance(models, ModelVariants) else (1 if isinstance(models, Model) else len(models))
    if n_models == 0 or not exc_list:
        raise InputError("simulate_batch needs at least one model and one excitation")
    runs = max(n_models, len(exc_list))
    for what, count in (("models", n_models), ("excitations", len(exc_list))):
        if count not in (1, runs):
            raise InputError(f"{what}: got {count}, expected 1 or {runs} to broadcast against the other argument")
    if solver not in METHODS:
        raise InputError(f"solver must be one of {', '.join(METHODS)}, got {solver!r}")
    if on_divergence not in ("raise", "record"):
        raise InputError(f"on_divergence must be 'raise' or 'record', got {on_divergence!r}")
    duration = finite("duration [s]", duration, minimum=0.0, strict=True)
    t_settle = settle_seconds(settle)
    if solver == "adaptive":
        if dt is not None:
            raise InputError(ADAPTIVE_DT)
        for name, value in (("rtol", rtol), ("atol", atol), ("max_step [s]", max_step), ("event_tol [s]", event_tol)):
            finite(name, value, minimum=0.0, strict=True)
        step = 0.0  # no fixed step, no step bound
    else:
        step = DEFAULT_DT[solver] if dt is None else finite("dt [s]", dt, minimum=0.0, strict=True)
        n_window = int(round(duration / step))
        n_settle = 0 if t_settle is None else int(round(t_settle / step))
        if n_window < 1:
            raise InputError(f"duration [s] must be at least one step dt = {step:g} s, got {duration:g}")
    threads = numba.get_num_threads()
    max_threads = int(getattr(numba.config, "NUMBA_NUM_THREADS"))
    if workers is not None and not (isinstance(workers, int) and 1 <= workers <= max_threads):
        raise InputError(f"workers must be an integer from 1 to {max_threads}, got {workers!r}")

    if workers is not None:
        numba.set_num_threads(workers)
    try:
        run_time = duration + (t_settle or 0.0)
        if isinstance(models, ModelVariants):
            arrays = _variant_arrays(models, solver, step, run_time)
        else:
            arrays = _model_arrays([models] if isinstance(models, Model) else list(models), solver, step, run_time)
        structure = arrays[0]
        minv, ep, tx, ty, u_eq, p_eq = (_broadcast(a, runs) for a in arrays[1:])
        if t_settle is not None:  # start unstressed at rest
            u_eq, p_eq = np.zeros_like(u_eq), np.zeros_like(p_eq)
        packed_exc = [pack_excitation(e) for e in exc_list]
        exc = _stack_excitations(packed_exc, runs)
        v_eq = np.zeros_like(u_eq)
        if solver == "adaptive":
            t_start = -(t_settle or 0.0)
            breaks = _stack_breaks(packed_exc, runs, t_start, duration)
            status, fail_time, where, _, _, peaks, drange = K.run_adaptive_batch(
                t_start, duration, rtol, atol, max_step, min(1e-5, max_step), event_tol, breaks,
                minv, structure.ei, ep, tx, ty, structure.S, *exc, u_eq, v_eq, p_eq,
            )
        else:
            status, fail_step, where, _, peaks, drange = K.run_fixed_batch(
                0 if solver == "euler" else 1, step, n_settle, n_window,
                minv, structure.ei, ep, tx, ty, structure.S, *exc, u_eq, v_eq, p_eq,
            )
            fail_time = fail_step * step
    finally:
        numba.set_num_threads(threads)
    messages = np.full(runs, "ok", dtype=object)
    for r in np.flatnonzero(status != L.STATUS_OK):
        error = DivergenceError(float(fail_time[r]), f"run {r}, {structure.where(int(where[r]))}")
        if on_divergence == "raise":
            raise error
        messages[r] = str(error)
        peaks[r] = np.nan
        drange[r] = np.nan

    ne = len(structure.element_names)
    columns: dict[str, np.ndarray] = {}
    for s, name in enumerate(structure.section_names):
        for row, field in enumerate(PEAK_FIELDS):
            columns[f"{name}.{field}"] = peaks[:, row, ne + s]
    for e, name in enumerate(structure.element_names):
        if name not in structure.section_names:
            for row, field in enumerate(PEAK_FIELDS):
                columns[f"{name}.{field}"] = peaks[:, row, e]
    for e, name in enumerate(structure.element_names):
        columns[f"{name}.max_compression_m"] = drange[:, 0, e]
        columns[f"{name}.max_extension_m"] = drange[:, 1, e]
    columns["status"] = messages
    return pd.DataFrame(columns, index=pd.RangeIndex(runs, name="run"))


def _stack_breaks(items: list[PackedExcitation], runs: int, t_start: float, t_end: float) -> np.ndarray:
    """Each run's landing times in ``(t_start, t_end]`` (excitation breakpoints, 0 and the
    end, as :func:`sbhm.simulate` chooses them), padded with ``+inf`` to one length."""
    rows = []
    for e in items:
        b = np.unique(np.concatenate([e.breakpoints, [0.0, t_end]]))
        rows.append(b[(b > t_start) & (b <= t_end)])
    width = max(r.size for r in rows)
    stacked = np.stack([np.concatenate([r, np.full(width - r.size, np.inf)]) for r in rows])
    return np.ascontiguousarray(np.broadcast_to(stacked, (runs, width))) if len(rows) == 1 else stacked


def _broadcast(arr: np.ndarray, runs: int) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(arr, (runs,) + arr.shape[1:]) if arr.shape[0] == 1 else arr)


#: a batch's structure and its stacked per-run arrays: minv, ep, tx, ty, u_eq, p_eq
Stacked = tuple[PackedModel, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _model_arrays(model_list: list[Model], solver: str, step: float, run_time: float) -> Stacked:
    """Stacked arrays of ``Model`` objects, each with its own (scipy) static equilibrium."""
    packed = [pack_model(m) for m in model_list]
    first = packed[0]
    for i, p in enumerate(packed[1:], start=1):
        same = (
            p.node_names == first.node_names
            and p.element_names == first.element_names
            and p.section_names == first.section_names
            and np.array_equal(p.ei, first.ei)
            and np.array_equal(p.S, first.S)
        )
        if not same:
            raise InputError(f"models[{i}] differs in structure from models[0]; a batch needs one structure")
    u_eq, p_eq = [], []
    for m, p in zip(model_list, packed):
        eq = static_equilibrium(m, p)
        if solver != "adaptive":
            check_step(step, run_bound(p, eq.u, solver, run_time), solver, f"model {m.name!r}", run_time)
        u_eq.append(eq.u)
        p_eq.append(eq.pset)
    return (
        first,
        np.stack([p.minv for p in packed]),
        np.stack([p.ep for p in packed]),
        np.stack([p.tx for p in packed]),
        np.stack([p.ty for p in packed]),
        np.stack(u_eq),
        np.stack(p_eq),
    )


def _variant_arrays(variants: ModelVariants, solver: str, step: float, run_time: float) -> Stacked:
    """Arrays of :class:`ModelVariants`: compiled static equilibrium of every run from the
    base model's, vectorised stability check."""
    base = variants.packed
    runs = variants.runs
    start = np.repeat(static_equilibrium(variants.model).u[None], runs, axis=0)
    weight = GRAVITY * (1.0 / variants.minv[:, 1:]).sum(axis=1)  # [N] per run
    tx = np.repeat(base.tx[None], runs, axis=0)
    u_eq, ok = K.static_newton_batch(start, variants.minv, base.ei, variants.ep, base.tx, variants.ty, 1e-13 * weight, 50)
    if not ok.all():
        r = int(np.flatnonzero(~ok)[0])
        raise InputError(f"run {r} of the variants has no static equilibrium under gravity; check its parameters")
    if solver != "adaptive":
        bounds = run_bounds(variants.minv, base.ei, variants.ep, base.tx, variants.ty, u_eq, solver, run_time)
        too_big = np.flatnonzero(step > bounds)
        if too_big.size:
            r = int(too_big[0])
            check_step(step, float(bounds[r]), solver, f"run {r} of the variants", run_time)
    p_eq = initial_sets(base.ei, variants.ep, u_eq, base.tx, variants.ty)
    return base, variants.minv, variants.ep, tx, variants.ty, u_eq, p_eq


def _stack_excitations(items: list[PackedExcitation], runs: int) -> tuple[np.ndarray, ...]:
    """Pad the excitations' arrays to a common length (unused knots at +inf) and stack."""
    n_knots = max(e.t.size for e in items)
    n_par = max(e.params.size for e in items)

    def pad(arr: np.ndarray, size: int, fill: float) -> np.ndarray:
        return np.concatenate([arr, np.full(size - arr.size, fill)])

    code = np.array([e.code for e in items], dtype=np.int64)
    params = np.stack([pad(e.params, n_par, 0.0) for e in items])
    knots = [np.stack([pad(getattr(e, f), n_knots, np.inf if f == "t" else 0.0) for e in items]) for f in "tasvu"]
    arrays = [code, params, *knots]
    if len(items) == 1:
        arrays = [np.ascontiguousarray(np.broadcast_to(a, (runs,) + a.shape[1:])) for a in arrays]
    return tuple(arrays)
