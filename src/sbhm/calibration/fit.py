"""Fit a model's tabulated characteristics to reference runs (the paper's calibration method).

The paper starts from the linear Boileau–Rakheja stiffnesses, makes them functions of
deflection, and chooses the tables so that the 1-D model's spinal forces match a full
dummy for several excitation velocities at once, keeping the small-deflection range
linear (R > 0.9998). :func:`fit` does that by weighted least squares.

Unknowns (:class:`~sbhm.calibration.parametrisation.Parametrisation`)
    The table ordinates beyond each fitted element's linear range (bounded so that every
    point the optimiser visits is a non-decreasing characteristic), optionally a factor
    on the linear range and the damping: see :mod:`sbhm.calibration.parametrisation`.

Residuals
    Every case is simulated once per evaluation with ``sbhm.simulate`` (the compiled
    kernel; ~3 ms for 0.15 s), sampled at the reference times (the output step is chosen
    so the samples fall on the reference grid when it is a multiple of the solver step;
    otherwise linear interpolation). For case ``c`` and channel ``k`` with ``N`` samples::

        r = sqrt(w_ck) * (sim - ref) / (scale_ck * sqrt(N))

    where ``scale_ck`` is the reference's range (max - min). The cost
    ``0.5 * sum(r**2) = 0.5 * sum_ck w_ck * NRMSE_ck**2``, so every case and channel
    counts by its normalised error whatever its amplitude or sampling.

Optimiser
    ``scipy.optimize.least_squares(method="trf")`` with the bounds above, ``x_scale`` the
    parameters' starting magnitudes (not ``"jac"``: a knot the data barely reach has a
    near-zero Jacobian column, which ``"jac"`` scaling turns into huge steps; measured
    on the docs example it took 128 iterations instead of 30), and a finite-difference
    Jacobian computed here: one run per parameter and case, a
    forward step of ``diff_step`` relative (backward at an upper bound). Starting point:
    the model's current tables. ``starts > 1`` adds starts perturbed multiplicatively
    (log-normal, sigma 0.3) by ``numpy.random.default_rng(seed)``, clipped into the
    bounds; the best is kept. Everything is deterministic.

Verdict
    ``Calibration.success`` is true only if the optimiser converged **and** every case and
    channel ends with NRMSE <= ``tolerance`` (default 0.10); otherwise ``message`` says
    which channel is off and by how much. A run that diverges during the search counts as
    a large residual, never as a crash.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import warnings as _warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sbhm.calibration.channels import channel_kind
from sbhm.calibration.parametrisation import (
    LITERATURE_SOURCE,
    Parameter,
    Parametrisation,
    check_constraints,
    table_of,
)
from sbhm.calibration.plotting import plot_scores
from sbhm.calibration.reference import ReferenceCase
from sbhm.calibration.scoring import CaseRunner, ChannelScore, channel_scale, channel_weight, compare, prepare_cases, score_cases
from sbhm.elements import TabulatedStiffness
from sbhm.errors import DivergenceError, InputError
from sbhm.io import check_output_file, write_text_atomic
from sbhm.model import Model
from sbhm.simulate import DEFAULT_SOLVER

#: residual value per sample (in NRMSE units) for a run that failed (diverged)
_PENALTY = 10.0

# --------------------------------------------------------------------------- the fit


#: the stages a progress report can be at (:class:`FitProgress`)
Stage = Literal["start", "iteration", "start_done", "done"]


@dataclass(frozen=True)
class FitProgress:
    """What the progress callback of :func:`fit` receives.

    ``stage`` is ``"start"`` (start number ``start`` begins; ``cost`` at its starting
    point), ``"iteration"`` (a new accepted point of this start, whose Jacobian is being
    computed; ``iteration`` counts them from 1 within the start), ``"start_done"`` (the
    start ended; ``cost`` its final cost) or ``"done"`` (the fit ended; ``cost`` the best
    start's). ``start`` counts from 1 to ``starts`` (it is never 0 and never above
    ``starts``). ``evaluations`` counts the optimiser's residual evaluations within this
    start (each one run per case), of at most ``max_evaluations``; ``runs`` counts every
    simulation so far (finite differences included); ``best_cost`` is the lowest cost
    seen over all starts.
    """

    stage: Stage
    start: int
    starts: int
    iteration: int
    evaluations: int
    max_evaluations: int
    runs: int
    cost: float
    best_cost: float

    @property
    def fraction(self) -> float:
        """Share of this start's evaluation budget used (1 once it has ended): a bar per
        start fills up to it; most starts converge before the budget is spent."""
        if self.stage in ("start_done", "done"):
            return 1.0
        return min(1.0, self.evaluations / max(self.max_evaluations, 1))

    def line(self) -> str:
        """One plain line (for logs and output that is not a terminal)."""
        what = {"start": "begins", "iteration": f"iteration {self.iteration}", "start_done": "ended",
                "done": "fit done"}[self.stage]
        return (f"start {self.start}/{self.starts} {what} · {self.runs} runs · cost {self.cost:.4g} "
                f"(best {self.best_cost:.4g})")


#: the progress callback of :func:`fit`
ProgressCallback = Callable[[FitProgress], None]


@dataclass
class _Search:
    """The running state of one :func:`fit` (local to it): the start being run (from 1),
    its accepted points and evaluations, the best cost so far, and failed trial runs."""

    start: int = 0
    iteration: int = 0
    evaluations: int = 0
    history: list[float] = field(default_factory=list)
    best: float = math.inf
    failures: int = 0
    last_failure: str = ""

    def begin(self, start: int) -> None:
        self.start, self.iteration, self.evaluations, self.history = start, 0, 0, []


@dataclass(frozen=True, eq=False)
class Calibration:
    """Result of :func:`fit`.

    ``model`` is the fitted model; ``values`` the fitted parameter values (in the order
    of ``parameters``); ``scores`` / ``initial_scores`` the per case and channel goodness
    of fit of the fitted / starting model; ``cost`` = 0.5 sum w NRMSE²; ``cost_history``
    the cost at each accepted point of the best start; ``success`` and ``message`` the
    verdict (module docstring); ``warnings`` what the user should know (knots the data do
    not reach, parameters ending on a bound, runs that diverged); ``constraints`` the
    checks of :func:`check_constraints`; ``reach`` per fitted element the largest
    compression and tension deflection [m] over all cases (fitted model); ``knots`` per
    fitted element the table as fitted with, per knot, whether the data reach it.
    """

    model: Model
    initial_model: Model
    parameters: tuple[Parameter, ...]
    values: np.ndarray = field(repr=False)
    scores: tuple[ChannelScore, ...] = field(repr=False)
    initial_scores: tuple[ChannelScore, ...] = field(repr=False)
    cost: float = math.nan
    initial_cost: float = math.nan
    cost_history: tuple[float, ...] = ()
    start_costs: tuple[float, ...] = ()
    success: bool = False
    message: str = ""
    warnings: tuple[str, ...] = ()
    constraints: dict[str, dict[str, Any]] = field(default_factory=dict)
    reach: dict[str, tuple[float, float]] = field(default_factory=dict)
    knots: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    cases: tuple[ReferenceCase, ...] = field(default=(), repr=False)
    settings: dict[str, Any] = field(default_factory=dict)
    runs: int = 0

    def parameter_values(self) -> dict[str, float]:
        """Fitted value of each parameter by name."""
        return {p.name: float(v) for p, v in zip(self.parameters, self.values)}

    def score(self, case: str, channel: str, *, initial: bool = False) -> ChannelScore:
        """The score of one case and channel (fitted model, or the start with ``initial``)."""
        for s in self.initial_scores if initial else self.scores:
            if s.case == case and s.channel == channel:
                return s
        raise InputError(f"no score for case {case!r} channel {channel!r}")

    @property
    def worst_nrmse(self) -> float:
        return max(s.nrmse for s in self.scores)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no arrays): verdict, parameters, tables, scores, checks."""
        return {
            "success": self.success,
            "message": self.message,
            "warnings": list(self.warnings),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "cost_history": list(self.cost_history),
            "start_costs": list(self.start_costs),
            "runs": self.runs,
            "parameters": [
                {**p.to_dict(), "value": float(v)} for p, v in zip(self.parameters, self.values)
            ],
            "tables": self.knots,
            "reach_m": {k: {"compression": v[0], "tension": v[1]} for k, v in self.reach.items()},
            "constraints": self.constraints,
            "scores": [s.to_dict() for s in self.scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "settings": self.settings,
        }

    def provenance(self) -> dict[str, Any]:
        """The ``"provenance"`` object written by :meth:`save`."""
        from sbhm import __version__

        return {
            "tool": "sbhm.calibration.fit",
            "sbhm_version": __version__,
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "start_model": self.initial_model.name,
            "method": "weighted least squares, scipy.optimize.least_squares(method='trf'), bounded",
            "settings": self.settings,
            "cases": [c.describe() for c in self.cases],
            "parameters": [
                {**p.to_dict(), "value": float(v)} for p, v in zip(self.parameters, self.values)
            ],
            "success": self.success,
            "message": self.message,
            "warnings": list(self.warnings),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "scores": [s.to_dict() for s in self.scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "constraints": self.constraints,
            "reach_m": {k: {"compression": v[0], "tension": v[1]} for k, v in self.reach.items()},
        }

    def plot(self, linear_model: Model | None = None) -> Any:
        """Reference vs the starting and the fitted model (and ``linear_model``, e.g.
        ``sbhm.load_model("boileau-rakheja-1998", seat=True)``, if given), one panel per
        case and channel. Returns the matplotlib Figure."""
        curves: dict[str, Sequence[ChannelScore]] = {"start": self.initial_scores, "fitted": self.scores}
        if linear_model is not None:
            s = self.settings
            curves = {"linear": compare(linear_model, self.cases, solver=s["solver"], dt=s["dt"], settle=s["settle"]), **curves}
        return plot_scores(curves)

    def save(self, path: str | Path) -> Path:
        """Write the fitted model as self-contained JSON (``Model.to_dict()`` plus a
        ``"provenance"`` object), completely or not at all; ``sbhm.load_model(path)`` reads
        the model back. An unwritable path is an InputError naming it."""
        data = self.model.to_dict()
        data["provenance"] = _jsonable(self.provenance())
        return write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n", "fitted model file")


def _jsonable(obj: Any) -> Any:
    """Replace non-finite floats by None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    return obj


def fit(
    model: Model,
    cases: Sequence[ReferenceCase] | ReferenceCase,
    *,
    elements: Sequence[str] | None = None,
    damping: Sequence[str] = (),
    channels: Sequence[str] | None = None,
    weights: Mapping[str, float] | None = None,
    free_linear: bool = False,
    literature_bounds: bool = False,
    max_ratio: float = 10.0,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
    starts: int = 1,
    seed: int = 0,
    tolerance: float = 0.10,
    max_evaluations: int | None = None,
    ftol: float = 1e-8,
    xtol: float = 1e-8,
    gtol: float = 1e-8,
    diff_step: float = 1e-4,
    progress: ProgressCallback | None = None,
    name: str | None = None,
    out: str | Path | None = None,
) -> Calibration:
    """Fit the tables (and optionally damping) of ``model`` to reference cases.

    Parameters
    ----------
    model : Model
        Starting model (e.g. ``sbhm.load_model("sbhm")``); its tables are the start.
    cases : ReferenceCase or sequence
        Reference runs (:func:`~sbhm.calibration.load_reference`); all fitted at once.
    elements, damping, free_linear, literature_bounds, max_ratio
        The unknowns and their bounds: see :class:`~sbhm.calibration.parametrisation.Parametrisation`.
    channels : sequence of str, optional
        Channels to fit (every case must have them); default every channel of each case.
    weights : dict, optional
        Weight per channel (``{"lumbar": 1, "cervical": 0.5}``), per case name, or per
        ``"case/channel"``; default 1.
    solver, dt, settle
        As :func:`sbhm.simulate` (default: the adaptive solver, static start).
    starts, seed
        Number of starts (the first is the model's own tables) and the seed of the others.
    tolerance : float
        Largest NRMSE of any case and channel for ``success``.
    max_evaluations : int, optional
        Limit of residual evaluations per start (default ``100 * parameters``).
    ftol, xtol, gtol : float
        Convergence tolerances of ``least_squares``.
    diff_step : float
        Relative finite-difference step of the Jacobian.
    progress : callable, optional
        Called with a :class:`FitProgress` when each start begins, at each accepted
        point, when each start ends, and at the end.
    name : str, optional
        Name of the fitted model (default ``<model name>-calibrated``).
    out : str or Path, optional
        Save the calibration there (:meth:`Calibration.save`) at the end, also when it
        does not succeed. The path is checked **before** any work: a folder that does not
        exist or cannot be written is an InputError at once.

    Returns
    -------
    Calibration
        Never raises for a reference that cannot be matched: ``success`` is then false and
        ``message`` says why. Bad input (unknown channel or element, bad settings, a
        starting model that cannot run the cases) raises :class:`~sbhm.InputError`.
    """
    from scipy.optimize import least_squares

    if out is not None:
        check_output_file(out, "out")
    case_list = prepare_cases(model, cases, channels)
    par = Parametrisation(model, elements, damping, free_linear=free_linear,
                          literature_bounds=literature_bounds, max_ratio=max_ratio)
    for label, value in (("tolerance", tolerance), ("diff_step", diff_step), ("ftol", ftol), ("xtol", xtol), ("gtol", gtol)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{label} must be a finite number > 0, got {value!r}")
    if not (isinstance(starts, int) and starts >= 1):
        raise InputError(f"starts must be an integer >= 1, got {starts!r}")
    if max_evaluations is not None and not (isinstance(max_evaluations, int) and max_evaluations >= 1):
        raise InputError(f"max_evaluations must be an integer >= 1, got {max_evaluations!r}")
    budget = max_evaluations or 100 * par.x0.size
    runner = CaseRunner(case_list, solver, dt, settle)

    # channel bookkeeping: (case index, channel, ref values, factor sqrt(w)/(scale sqrt(N)))
    layout = []
    notes = list(par.notes)
    for ci, case in enumerate(case_list):
        for ch, ref in case.channels.items():
            w = channel_weight(weights, case.name, ch)
            scale = channel_scale(ref)
            if float(ref.max() - ref.min()) == 0.0:
                notes.append(f"case {case.name!r} channel {ch!r} is constant; its residuals are scaled by "
                             f"{scale:.6g} {channel_kind(ch).si_unit} instead of its range")
            layout.append((ci, ch, ref, math.sqrt(w) / (scale * math.sqrt(ref.size))))
    n_res = sum(ref.size for _, _, ref, _ in layout)
    search = _Search()

    def residuals_of(results: list[Any]) -> np.ndarray:
        parts = []
        for ci, ch, ref, factor in layout:
            sim = runner.sampled(results[ci], case_list[ci], ch)
            parts.append((sim - ref) * factor)
        return np.concatenate(parts)

    def penalty() -> np.ndarray:
        return np.concatenate([np.full(ref.size, _PENALTY * factor) for _, _, ref, factor in layout])

    cache: dict[bytes, np.ndarray] = {}

    def fun(x: np.ndarray) -> np.ndarray:
        key = np.asarray(x, dtype=float).tobytes()
        hit = cache.get(key)
        if hit is not None:
            return hit
        try:
            r = residuals_of(runner.run(par.model_at(x)))
            if not np.all(np.isfinite(r)):
                raise DivergenceError(math.nan, "the residuals")
        except (DivergenceError, InputError, FloatingPointError) as exc:
            search.failures += 1
            search.last_failure = str(exc)
            r = penalty()
        if len(cache) > 256:
            cache.clear()
        cache[key] = r
        return r

    def counted(x: np.ndarray) -> np.ndarray:  # the optimiser's own evaluations
        search.evaluations += 1
        return fun(x)

    # the start must run
    try:
        r_init = residuals_of(runner.run(par.model_at(par.x0)))
    except DivergenceError as exc:
        raise InputError(f"the starting model cannot run the reference cases: {exc}") from None
    initial_cost = 0.5 * float(r_init @ r_init)
    cache[np.asarray(par.x0, dtype=float).tobytes()] = r_init
    search.best = initial_cost

    typical = par.typical()

    def report(stage: Stage, cost: float) -> None:
        search.best = min(search.best, cost)
        if progress is not None:
            progress(FitProgress(stage, search.start, starts, search.iteration, search.evaluations, budget,
                                 runner.runs, cost, search.best))

    def jac(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r0 = fun(x)
        cost = 0.5 * float(r0 @ r0)
        search.iteration += 1
        search.history.append(cost)
        report("iteration", cost)
        J = np.empty((n_res, x.size))
        for j in range(x.size):
            h = diff_step * max(abs(x[j]), typical[j])
            if x[j] + h > par.upper[j]:
                h = -h
            xp = x.copy()
            xp[j] += h
            J[:, j] = (fun(xp) - r0) / (xp[j] - x[j])
        return J

    rng = np.random.default_rng(seed)
    starts_x = [par.x0]
    for _ in range(starts - 1):
        trial = par.x0 * np.exp(0.3 * rng.standard_normal(par.x0.size))
        starts_x.append(np.clip(trial, par.lower, par.upper))

    best: tuple[Any, float, tuple[float, ...]] | None = None
    start_costs = []
    for number, x_start in enumerate(starts_x, start=1):
        search.begin(number)
        r_s = fun(x_start)
        report("start", 0.5 * float(r_s @ r_s))
        with _warnings.catch_warnings():
            _warnings.simplefilter("ignore", RuntimeWarning)
            sol = least_squares(
                counted, x_start, jac=jac, bounds=(par.lower, par.upper), method="trf", x_scale=typical,
                ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=budget,
            )
        r_end = fun(sol.x)
        cost = 0.5 * float(r_end @ r_end)
        start_costs.append(cost)
        report("start_done", cost)
        if best is None or cost < best[1]:
            best = (sol, cost, tuple(search.history) + (cost,))
    assert best is not None
    sol, cost, history = best
    x_best = np.clip(np.asarray(sol.x, dtype=float), par.lower, par.upper)

    fitted = par.model_at(x_best)
    fitted = fitted.replace(
        name=name or f"{model.name}-calibrated",
        description=(model.description + " — " if model.description else "")
        + f"tables fitted to {len(case_list)} reference case(s) by sbhm.calibration",
        citation=model.citation,
    )
    try:
        initial_results = runner.run(model)
    except DivergenceError:  # a start outside the bounds that cannot run: score the clipped start instead
        initial_results = runner.run(par.model_at(par.x0))
    try:
        results = runner.run(fitted)
    except DivergenceError as exc:  # cannot happen for a point the optimiser accepted; report, never crash
        results = None
        search.last_failure = str(exc)
    initial_scores = score_cases(runner, initial_results, case_list, weights)
    scores = score_cases(runner, results, case_list, weights) if results is not None else initial_scores

    # reach of the data over each fitted element (fitted model), and the knots it constrains
    reach: dict[str, tuple[float, float]] = {}
    knots: dict[str, list[dict[str, Any]]] = {}
    warn = list(notes)
    for t in par.tables:
        if results is not None:
            idx = results[0].element_names.index(t.element)
            dmax = max(float(np.max(r.deflection[:, idx])) for r in results)
            dmin = min(float(np.min(r.deflection[:, idx])) for r in results)
        else:
            dmax = dmin = 0.0
        reach[t.element] = (max(dmax, 0.0), max(-dmin, 0.0))
        spring = table_of(fitted, t.element)
        ys = spring.stiffness if isinstance(spring, TabulatedStiffness) else spring.force_values
        rows = []
        for j, xj in enumerate(t.x):
            fixed = t.lo <= j <= t.hi and not free_linear
            reached = (xj <= dmax) if xj >= 0 else (xj >= dmin)
            row = {"deflection_m": float(xj), "force_N": float(spring.force(float(xj))), "fixed": fixed, "reached": bool(reached)}
            row["stiffness_N_m" if t.law == "stiffness" else "force_table_N"] = float(ys[j])
            rows.append(row)
            if not fixed and not (t.lo <= j <= t.hi):
                inner = t.x[j - 1] if j > t.hi else t.x[j + 1]
                touched = (dmax > inner) if xj > 0 else (dmin < inner)
                if not touched:
                    warn.append(
                        f"{t.element}: the knot at {xj * 1e3:.4g} mm is beyond the reach of every case "
                        f"(deflection {dmax * 1e3 if xj > 0 else dmin * 1e3:.4g} mm): the data do not constrain it "
                        "(its fitted value is arbitrary)"
                    )
        knots[t.element] = rows
    for p, v in zip(par.parameters, x_best):
        span = max(abs(p.upper - p.lower), 1e-12)
        for side, bound in (("lower", p.lower), ("upper", p.upper)):
            if abs(v - bound) <= 1e-6 * span and abs(p.start - bound) > 1e-6 * span:
                warn.append(f"{p.name} ({p.description}) ended on its {side} bound {bound:.6g}")
    if search.failures:
        warn.append(f"{search.failures} trial point(s) could not be run and counted as large residuals "
                    f"(last: {search.last_failure})")

    constraints = check_constraints(fitted, model, par.elements)
    worst = max(scores, key=lambda s: s.nrmse)
    if results is None:
        success, message = False, f"the fitted model cannot run the reference cases: {search.last_failure}"
    elif sol.status <= 0:
        success = False
        message = (f"the optimiser stopped before converging ({sol.message}); worst NRMSE {worst.nrmse:.3g} "
                   f"in case {worst.case!r} channel {worst.channel!r}")
    elif worst.nrmse > tolerance:
        success = False
        message = (f"the model cannot match the reference: the best fit leaves NRMSE {worst.nrmse:.3g} "
                   f"(> tolerance {tolerance:g}) in case {worst.case!r} channel {worst.channel!r} "
                   f"(peak {worst.peak_simulated:.6g} vs {worst.peak_reference:.6g} {worst.unit})")
    else:
        success = True
        message = (f"converged ({sol.message}); worst NRMSE {worst.nrmse:.3g} in case {worst.case!r} "
                   f"channel {worst.channel!r}; cost {initial_cost:.4g} -> {cost:.4g}")

    settings = {
        "solver": solver,
        "dt": runner.step,
        "settle": settle,
        "elements": list(par.elements),
        "damping": list(dict.fromkeys(damping)) if not isinstance(damping, str) else [d.strip() for d in damping.split(",") if d.strip()],
        "free_linear": bool(free_linear),
        "literature_bounds": bool(literature_bounds),
        "literature_source": LITERATURE_SOURCE if literature_bounds else None,
        "max_ratio": par.max_ratio,
        "weights": dict(weights or {}),
        "starts": starts,
        "seed": seed,
        "tolerance": tolerance,
        "diff_step": diff_step,
        "residual": "sqrt(w) (sim - ref) / (range(ref) sqrt(N)) on the reference grid; cost = 0.5 sum w NRMSE^2",
    }
    cal = Calibration(
        model=fitted,
        initial_model=model,
        parameters=par.parameters,
        values=x_best,
        scores=scores,
        initial_scores=initial_scores,
        cost=cost,
        initial_cost=initial_cost,
        cost_history=history,
        start_costs=tuple(start_costs),
        success=success,
        message=message,
        warnings=tuple(dict.fromkeys(warn)),
        constraints=constraints,
        reach=reach,
        knots=knots,
        cases=tuple(case_list),
        settings=settings,
        runs=runner.runs,
    )
    if out is not None:
        cal.save(out)
    report("done", cost)
    return cal


__all__ = ["Calibration", "FitProgress", "ProgressCallback", "Stage", "fit"]
