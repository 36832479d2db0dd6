"""Fit a model's tabulated characteristics to reference runs (the paper's calibration method).

The paper starts from the linear Boileau–Rakheja stiffnesses, makes them functions of
deflection, and chooses the tables so that the 1-D model's spinal forces match a full
dummy for several excitation velocities at once, keeping the small-deflection range
linear (R > 0.9998). :func:`fit` does that by weighted least squares, and checks how the
result predicts cases it was not fitted to.

Knots (:mod:`sbhm.calibration.knots`)
    By default (``knots="auto"``) each fitted table is re-knotted beyond its linear range
    where the cases reach (a run of the starting model gives each element's largest
    compression and extension), so the fit can follow a characteristic that bends where
    the default knots do not. ``knots="table"`` keeps the model's own knots.
Unknowns (:class:`~sbhm.calibration.parametrisation.Parametrisation`)
    The table ordinates beyond each fitted element's linear range (bounded so that every
    point the optimiser visits is a non-decreasing characteristic), optionally a factor
    on the linear range and the damping: see :mod:`sbhm.calibration.parametrisation`.
Cost (:mod:`sbhm.calibration.objective`)
    Whole-history residuals (``0.5 sum w NRMSE**2``), peak terms (value and time of each
    channel's extreme, ``peak_weight``, on by default) and peak targets of target cases,
    all cases at once, every case simulated once per evaluation with ``sbhm.simulate``.
Optimiser
    ``scipy.optimize.least_squares(method="trf")`` with the bounds above, ``x_scale`` the
    parameters' starting magnitudes (not ``"jac"``: a knot the data barely reach has a
    near-zero Jacobian column, which ``"jac"`` scaling turns into huge steps; measured on
    the docs example it took 128 iterations instead of 30), and a finite-difference
    Jacobian computed here: one run per parameter and case, a forward step of
    ``diff_step`` relative (backward at an upper bound). Starting point: the model's
    current tables. ``starts > 1`` adds starts perturbed multiplicatively (log-normal,
    sigma 0.3) by ``numpy.random.default_rng(seed)``, clipped into the bounds; the best is
    kept. Everything is deterministic.
Verdict
    ``Calibration.success`` is true only if the optimiser converged **and** every history
    case and channel ends with NRMSE <= ``tolerance`` (default 0.10) and every peak target
    within ``peak_tolerance`` (default 2 %); otherwise ``message`` says which is off and by
    how much. A run that diverges during the search counts as a large residual, never as a
    crash.
Validation (:mod:`sbhm.calibration.validation`)
    ``validate=`` cases are scored with the fitted model, not fitted; ``cross_validate=True``
    refits leaving each case out in turn and scores the case left out. Each says plainly
    whether its error exceeds the tolerances; the message ends with those verdicts.
"""

from __future__ import annotations

import math
import warnings as _warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sbhm.calibration.knots import DEFAULT_COUNT, DEFAULT_MARGIN, auto_knots, linear_ranges, reach_of
from sbhm.calibration.objective import Objective
from sbhm.calibration.parametrisation import (
    LITERATURE_SOURCE,
    Parametrisation,
    check_constraints,
    table_of,
)
from sbhm.calibration.report import METHOD, Calibration
from sbhm.calibration.scoring import CaseRunner, ChannelScore, prepare_cases, score_cases, score_targets_of
from sbhm.calibration.targets import TargetScore
from sbhm.calibration.validation import Fold, Validation
from sbhm.elements import TabulatedForce, TabulatedStiffness
from sbhm.errors import DivergenceError, InputError
from sbhm.io import check_output_file
from sbhm.model import Model
from sbhm.simulate import DEFAULT_SOLVER

#: default weight of the peak terms (value and time of each channel's extreme) relative to
#: the channel's history weight (project's choice: docs/calibration.md, "The cost")
PEAK_WEIGHT = 1.0
#: default tolerance of a relative peak error (targets, validation, cross-validation)
PEAK_TOLERANCE = 0.02
#: default weight of the roughness penalty of the tables (project's choice)
SMOOTHING = 1e-4

# --------------------------------------------------------------------------- progress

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
    seen over all starts. During a cross-validation, ``fold`` counts the refits from 1 to
    ``folds`` (0 and 0 for the main fit).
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
    fold: int = 0
    folds: int = 0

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
        fold = f"cross-validation fold {self.fold}/{self.folds} · " if self.folds else ""
        return (f"{fold}start {self.start}/{self.starts} {what} · {self.runs} runs · cost {self.cost:.4g} "
                f"(best {self.best_cost:.4g})")


#: the progress callback of :func:`fit`
ProgressCallback = Callable[[FitProgress], None]


# --------------------------------------------------------------------------- one optimisation


@dataclass(frozen=True)
class _Setup:
    """The settings of one fit (shared by the cross-validation refits)."""

    elements: tuple[str, ...] | None
    damping: tuple[str, ...]
    weights: Mapping[str, float] | None
    free_linear: bool
    literature_bounds: bool
    max_ratio: float
    knots: str | int
    knot_margin: float
    peak_weight: float
    smoothing: float
    solver: str
    dt: float | None
    settle: Any
    starts: int
    seed: int
    max_evaluations: int | None
    ftol: float
    xtol: float
    gtol: float
    diff_step: float


@dataclass
class _Search:
    """The running state of one optimisation: the start being run (from 1), its accepted
    points and evaluations, the best cost so far, and failed trial runs."""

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
class _Optimum:
    """What one optimisation leaves: the parametrisation (on the re-knotted start), the
    best point, the optimiser's status and message, costs, runs, and the runs of the
    user's start model on the cases."""

    par: Parametrisation
    x: np.ndarray
    status: int
    message: str
    cost: float
    initial_cost: float
    history: tuple[float, ...]
    start_costs: tuple[float, ...]
    runner: CaseRunner
    objective: Objective
    start_results: list[Any]
    placed: dict[str, list[float]]
    search: _Search
    budget: int


def _optimise(setup: _Setup, model: Model, cases: list[Any], progress: ProgressCallback | None, fold: tuple[int, int]) -> _Optimum:
    from scipy.optimize import least_squares

    runner = CaseRunner(cases, setup.solver, setup.dt, setup.settle)
    try:
        start_results = runner.run(model)
    except DivergenceError as exc:
        raise InputError(f"the starting model cannot run the reference cases: {exc}") from None
    tabulated = [e.name for e in model.elements if isinstance(getattr(e.law, "spring", None), (TabulatedStiffness, TabulatedForce))]
    candidates = list(setup.elements) if setup.elements is not None else tabulated
    for name in candidates:
        table_of(model, name)  # InputError for an unknown element or one without a table
    ranges = linear_ranges(model, candidates)
    start: Model = model
    placed: dict[str, list[float]] = {}
    if setup.knots != "table":
        count = DEFAULT_COUNT if setup.knots == "auto" else int(setup.knots)
        start, placed = auto_knots(model, reach_of(start_results, candidates), count=count, margin=setup.knot_margin,
                                   ranges=ranges)
    chosen: list[str] | None = list(setup.elements) if setup.elements is not None else None
    if chosen is None:
        chosen = []
        for name in candidates:
            x = np.asarray(table_of(start, name).deflection)
            a, b = ranges[name]
            if setup.free_linear or np.any(x < a - 1e-15) or np.any(x > b + 1e-15):
                chosen.append(name)
    par = Parametrisation(start, chosen, setup.damping, free_linear=setup.free_linear,
                          literature_bounds=setup.literature_bounds, max_ratio=setup.max_ratio, linear_ranges=ranges)
    objective = Objective(cases, runner, setup.weights, setup.peak_weight)
    budget = setup.max_evaluations or 100 * par.x0.size
    search = _Search()
    root = math.sqrt(setup.smoothing)

    def with_rough(r: np.ndarray, x: np.ndarray) -> np.ndarray:
        return np.concatenate([r, root * par.roughness(x)]) if root > 0 else r
    cache: dict[bytes, np.ndarray] = {}

    def fun(x: np.ndarray) -> np.ndarray:
        key = np.asarray(x, dtype=float).tobytes()
        hit = cache.get(key)
        if hit is not None:
            return hit
        try:
            r = with_rough(objective.residuals(runner.run(par.model_at(x))), x)
            if not np.all(np.isfinite(r)):
                raise DivergenceError(math.nan, "the residuals")
        except (DivergenceError, InputError, FloatingPointError) as exc:
            search.failures += 1
            search.last_failure = str(exc)
            r = with_rough(objective.failed(), x)
        if len(cache) > 256:
            cache.clear()
        cache[key] = r
        return r

    def counted(x: np.ndarray) -> np.ndarray:  # the optimiser's own evaluations
        search.evaluations += 1
        return fun(x)

    try:
        r_init = with_rough(objective.residuals(runner.run(par.model_at(par.x0))), par.x0)
    except DivergenceError as exc:
        raise InputError(f"the starting model cannot run the reference cases: {exc}") from None
    initial_cost = 0.5 * float(r_init @ r_init)
    cache[np.asarray(par.x0, dtype=float).tobytes()] = r_init
    search.best = initial_cost
    typical = par.typical()

    def report(stage: Stage, cost: float) -> None:
        search.best = min(search.best, cost)
        if progress is not None:
            progress(FitProgress(stage, search.start, setup.starts, search.iteration, search.evaluations, budget,
                                 runner.runs, cost, search.best, *fold))

    def jac(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r0 = fun(x)
        cost = 0.5 * float(r0 @ r0)
        search.iteration += 1
        search.history.append(cost)
        report("iteration", cost)
        J = np.empty((r0.size, x.size))
        for j in range(x.size):
            h = setup.diff_step * max(abs(x[j]), typical[j])
            if x[j] + h > par.upper[j]:
                h = -h
            xp = x.copy()
            xp[j] += h
            J[:, j] = (fun(xp) - r0) / (xp[j] - x[j])
        return J

    rng = np.random.default_rng(setup.seed)
    starts_x = [par.x0]
    for _ in range(setup.starts - 1):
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
                ftol=setup.ftol, xtol=setup.xtol, gtol=setup.gtol, max_nfev=budget,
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
    return _Optimum(par, x_best, int(sol.status), str(sol.message), cost, initial_cost, history, tuple(start_costs),
                    runner, objective, start_results, placed, search, budget)


# --------------------------------------------------------------------------- the fit


def fit(
    model: Model,
    cases: Sequence[Any] | Any,
    *,
    elements: Sequence[str] | None = None,
    damping: Sequence[str] = (),
    channels: Sequence[str] | None = None,
    weights: Mapping[str, float] | None = None,
    free_linear: bool = False,
    literature_bounds: bool = False,
    max_ratio: float = 10.0,
    knots: Literal["auto", "table"] | int = "auto",
    knot_margin: float = DEFAULT_MARGIN,
    peak_weight: float = PEAK_WEIGHT,
    smoothing: float = SMOOTHING,
    validate: Sequence[Any] = (),
    cross_validate: bool = False,
    peak_tolerance: float = PEAK_TOLERANCE,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
    starts: int = 1,
    seed: int = 0,
    tolerance: float = 0.10,
    max_evaluations: int | None = None,
    ftol: float = 1e-6,
    xtol: float = 1e-6,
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
    cases : case or sequence of cases
        Reference runs (:func:`~sbhm.calibration.load_reference`) and peak-target cases
        (:class:`~sbhm.calibration.targets.TargetCase`); all fitted at once.
    elements, damping, free_linear, literature_bounds, max_ratio
        The unknowns and their bounds: see :class:`~sbhm.calibration.parametrisation.Parametrisation`
        (``elements`` default: every tabulated element with knots beyond its linear range
        once the knots are placed).
    channels : sequence of str, optional
        Channels to fit (every history case must have them); default every channel.
    weights : dict, optional
        Weight per channel (``{"lumbar": 1, "cervical": 0.5}``), per case name, or per
        ``"case/channel"`` (a target's key counts as its channel); default 1.
    knots : "auto", "table" or int
        ``"auto"`` (default): re-knot each fitted table where the cases reach,
        :data:`~sbhm.calibration.knots.DEFAULT_COUNT` knots per side reached
        (:func:`~sbhm.calibration.knots.auto_knots`); an integer: that many;
        ``"table"``: the model's own knots.
    knot_margin : float
        The placed knots run to this many times the reach (>= 1).
    peak_weight : float
        Weight of the peak terms (value and time of each history channel's extreme)
        relative to the channel's weight; 0 turns them off.
    validate : sequence of cases
        Cases scored with the fitted model but not fitted (:attr:`Calibration.validation`).
    cross_validate : bool
        Leave one case out: refit without each case in turn and score it
        (:attr:`Calibration.cross_validation`; needs two cases or more).
    peak_tolerance : float
        Largest relative peak error [-] of a target (for ``success``) and of a validated
        or cross-validated peak (for their verdicts).
    solver, dt, settle
        As :func:`sbhm.simulate` (default: its default solver, static start).
    starts, seed
        Number of starts (the first is the model's own tables) and the seed of the others.
    tolerance : float
        Largest NRMSE of any history case and channel for ``success`` (and validation).
    max_evaluations : int, optional
        Limit of residual evaluations per start (default ``100 * parameters``).
    ftol, xtol, gtol : float
        Convergence tolerances of ``least_squares``.
    diff_step : float
        Relative finite-difference step of the Jacobian.
    progress : callable, optional
        Called with a :class:`FitProgress` when each start begins, at each accepted
        point, when each start ends, and at the end (cross-validation refits too).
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
    if out is not None:
        check_output_file(out, "out")
    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model (see sbhm.load_model), got {type(model).__name__}")
    case_list = prepare_cases(model, cases, channels)
    check_list = prepare_cases(model, validate, channels) if _given(validate) else []
    fitted_names = {c.name for c in case_list}
    clash = next((c.name for c in check_list if c.name in fitted_names), None)
    if clash is not None:
        raise InputError(f"validation case {clash!r} has the name of a fitted case; a validation case must be one not fitted")
    for label, value in (("tolerance", tolerance), ("peak_tolerance", peak_tolerance), ("diff_step", diff_step),
                         ("ftol", ftol), ("xtol", xtol), ("gtol", gtol)):
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{label} must be a finite number > 0, got {value!r}")
    for label, value in (("smoothing", smoothing), ("peak_weight", peak_weight)):
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise InputError(f"{label} must be a finite number >= 0, got {value!r}")
    if not (isinstance(starts, int) and starts >= 1):
        raise InputError(f"starts must be an integer >= 1, got {starts!r}")
    if max_evaluations is not None and not (isinstance(max_evaluations, int) and max_evaluations >= 1):
        raise InputError(f"max_evaluations must be an integer >= 1, got {max_evaluations!r}")
    if not (knots in ("auto", "table") or (isinstance(knots, int) and not isinstance(knots, bool) and knots >= 1)):
        raise InputError(f"knots must be 'auto', 'table' or an integer >= 1 (knots per side), got {knots!r}")
    if cross_validate and len(case_list) < 2:
        raise InputError("cross_validate needs two cases or more (each is left out in turn)")
    setup = _Setup(
        elements=None if elements is None else tuple(_names(elements)),
        damping=tuple(dict.fromkeys(_names(damping))),
        weights=dict(weights) if weights else None,
        free_linear=bool(free_linear), literature_bounds=bool(literature_bounds), max_ratio=max_ratio,
        knots=knots, knot_margin=knot_margin, peak_weight=peak_weight, smoothing=smoothing, solver=solver, dt=dt, settle=settle,
        starts=starts, seed=seed, max_evaluations=max_evaluations, ftol=ftol, xtol=xtol, gtol=gtol, diff_step=diff_step,
    )
    opt = _optimise(setup, model, case_list, progress, (0, 0))
    par, runner, search = opt.par, opt.runner, opt.search

    fitted = par.model_at(opt.x)
    fitted = fitted.replace(
        name=name or f"{model.name}-calibrated",
        description=(model.description + " — " if model.description else "")
        + f"tables fitted to {len(case_list)} case(s) by sbhm.calibration",
        citation=model.citation,
    )
    try:
        results: list[Any] | None = runner.run(fitted)
    except DivergenceError as exc:  # cannot happen for a point the optimiser accepted; report, never crash
        results = None
        search.last_failure = str(exc)
    initial_scores = score_cases(runner, opt.start_results, case_list, weights)
    initial_targets = score_targets_of(opt.start_results, case_list, weights)
    if results is not None:
        scores, target_scores = score_cases(runner, results, case_list, weights), score_targets_of(results, case_list, weights)
        r_fit = opt.objective.residuals(results)
    else:
        scores, target_scores, r_fit = initial_scores, initial_targets, opt.objective.failed()

    rough = par.roughness(opt.x)
    parts = {**opt.objective.breakdown(r_fit), "roughness": 0.5 * smoothing * float(rough @ rough)}
    reach, knot_rows, warn = _knot_report(par, fitted, results, free_linear)
    warn = list(par.notes) + list(opt.objective.notes) + warn
    for p, v in zip(par.parameters, opt.x):
        span = max(abs(p.upper - p.lower), 1e-12)
        for side, bound in (("lower", p.lower), ("upper", p.upper)):
            if abs(v - bound) <= 1e-6 * span and abs(p.start - bound) > 1e-6 * span:
                warn.append(f"{p.name} ({p.description}) ended on its {side} bound {bound:.6g}")
    if search.failures:
        warn.append(f"{search.failures} trial point(s) could not be run and counted as large residuals "
                    f"(last: {search.last_failure})")

    success, message = _verdict(results is not None, opt, scores, target_scores, tolerance, peak_tolerance, search.last_failure)

    def predict(m: Model, these: list[Any]) -> tuple[tuple[ChannelScore, ...], tuple[TargetScore, ...], list[Any]]:
        run = CaseRunner(these, solver, dt, settle)
        res = run.run(m)
        return score_cases(run, res, these, weights), score_targets_of(res, these, weights), res

    validation = None
    if check_list:
        v_scores, v_targets, _ = predict(fitted, check_list)
        v0_scores, v0_targets, _ = predict(model, check_list)
        validation = Validation("validation", v_scores, v_targets, v0_scores, v0_targets, tolerance, peak_tolerance)
        message += "; " + validation.message()
    cross = None
    if cross_validate:
        cross = _cross_validate(setup, model, case_list, progress, predict, tolerance, peak_tolerance,
                                initial_scores, initial_targets)
        message += "; " + cross.message()

    settings = {
        "solver": solver,
        "dt": runner.step,
        "settle": settle,
        "elements": list(par.elements),
        "damping": list(setup.damping),
        "free_linear": setup.free_linear,
        "literature_bounds": setup.literature_bounds,
        "literature_source": LITERATURE_SOURCE if literature_bounds else None,
        "max_ratio": par.max_ratio,
        "knots": knots,
        "knot_margin": knot_margin,
        "peak_weight": peak_weight,
        "smoothing": smoothing,
        "weights": dict(weights or {}),
        "starts": starts,
        "seed": seed,
        "tolerance": tolerance,
        "peak_tolerance": peak_tolerance,
        "diff_step": diff_step,
        "method": METHOD,
        "residual": ("history sqrt(w) (sim - ref) / (range(ref) sqrt(N)) on the reference grid; peak terms "
                     "sqrt(w peak_weight) ((peak_sim - peak_ref) / |peak_ref|, (t_sim - t_ref) / rise time); targets "
                     "sqrt(w) (sim - target) / |target|; cost = 0.5 sum r^2"),
    }
    cal = Calibration(
        model=fitted, initial_model=model, parameters=par.parameters, values=opt.x, scores=scores,
        initial_scores=initial_scores, cost=opt.cost, initial_cost=opt.initial_cost, cost_history=opt.history,
        start_costs=opt.start_costs, success=success, message=message, warnings=tuple(dict.fromkeys(warn)),
        constraints=check_constraints(fitted, model, par.elements), reach=reach, knots=knot_rows, cases=tuple(case_list),
        settings=settings, runs=runner.runs, target_scores=target_scores, initial_target_scores=initial_targets,
        cost_parts=parts, knots_placed=opt.placed, validation=validation,
        cross_validation=cross, validation_cases=tuple(check_list),
    )
    if out is not None:
        cal.save(out)
    if progress is not None:
        progress(FitProgress("done", setup.starts, setup.starts, search.iteration, search.evaluations, opt.budget,
                             runner.runs, opt.cost, min(search.best, opt.cost)))
    return cal


def _given(cases: Any) -> bool:
    if cases is None:
        return False
    if isinstance(cases, (list, tuple)):
        return len(cases) > 0
    return True


def _names(names: Sequence[str] | str) -> list[str]:
    if isinstance(names, str):
        return [e.strip() for e in names.split(",") if e.strip()]
    return list(names)


def _verdict(ran: bool, opt: _Optimum, scores: Sequence[ChannelScore], targets: Sequence[TargetScore],
             tolerance: float, peak_tolerance: float, failure: str) -> tuple[bool, str]:
    """``(success, message)`` of a fit (module docstring, "Verdict")."""
    worst = max(scores, key=lambda s: s.nrmse) if scores else None
    worst_t = max(targets, key=lambda s: abs(s.error_relative)) if targets else None
    parts = []
    if worst is not None:
        parts.append(f"worst NRMSE {worst.nrmse:.3g} in case {worst.case!r} channel {worst.channel!r}")
        pk = max(scores, key=lambda s: abs(s.peak_error_relative))
        parts.append(f"worst peak error {pk.peak_error_relative:+.2%} (case {pk.case!r}, {pk.channel})")
    if worst_t is not None:
        parts.append(f"worst target error {worst_t.error_relative:+.2%} (case {worst_t.case!r}, {worst_t.key}: "
                     f"{worst_t.simulated:.6g} vs {worst_t.target:.6g} {worst_t.unit})")
    summary = "; ".join(parts)
    if not ran:
        return False, f"the fitted model cannot run the reference cases: {failure}"
    if opt.status <= 0:
        return False, f"the optimiser stopped before converging ({opt.message}); {summary}"
    if worst is not None and worst.nrmse > tolerance:
        return False, (f"the model cannot match the reference: the best fit leaves NRMSE {worst.nrmse:.3g} "
                       f"(> tolerance {tolerance:g}) in case {worst.case!r} channel {worst.channel!r} "
                       f"(peak {worst.peak_simulated:.6g} vs {worst.peak_reference:.6g} {worst.unit})")
    if worst_t is not None and abs(worst_t.error_relative) > peak_tolerance:
        return False, (f"the model cannot match the targets: the best fit leaves {worst_t.error_relative:+.2%} "
                       f"(> peak tolerance {peak_tolerance:.2%}) in case {worst_t.case!r} target {worst_t.key} "
                       f"({worst_t.simulated:.6g} vs {worst_t.target:.6g} {worst_t.unit})")
    return True, f"converged ({opt.message}); {summary}; cost {opt.initial_cost:.4g} -> {opt.cost:.4g}"


def _knot_report(par: Parametrisation, fitted: Model, results: list[Any] | None, free_linear: bool
                 ) -> tuple[dict[str, tuple[float, float]], dict[str, list[dict[str, Any]]], list[str]]:
    """Reach of the fitted cases over each fitted element (fitted model), its fitted
    knots with ``fixed`` and ``reached``, and a warning per knot beyond every case's reach."""
    reach: dict[str, tuple[float, float]] = {}
    rows_by: dict[str, list[dict[str, Any]]] = {}
    warn: list[str] = []
    for t in par.tables:
        spring = table_of(fitted, t.element)
        ys = spring.stiffness if isinstance(spring, TabulatedStiffness) else spring.force_values
        if results is not None:
            comp, ext = reach_of(results, [t.element])[t.element]
        else:
            comp = ext = 0.0
        reach[t.element] = (comp, ext)
        dmax, dmin = comp, -ext
        rows = []
        for j, xj in enumerate(t.x):
            fixed = t.lo <= j <= t.hi and not free_linear
            reached = (xj <= dmax) if xj >= 0 else (xj >= dmin)
            row = {"deflection_m": float(xj), "force_N": float(spring.force(float(xj))), "fixed": fixed, "reached": bool(reached)}
            row["stiffness_N_m" if t.law == "stiffness" else "force_table_N"] = float(ys[j])
            rows.append(row)
            if not (t.lo <= j <= t.hi):
                inner = t.x[j - 1] if j > t.hi else t.x[j + 1]
                touched = (dmax > inner) if xj > 0 else (dmin < inner)
                if not touched:
                    warn.append(
                        f"{t.element}: the knot at {xj * 1e3:.4g} mm is beyond the reach of every case "
                        f"(deflection {dmax * 1e3 if xj > 0 else dmin * 1e3:.4g} mm): the data do not constrain it "
                        "(its fitted value is arbitrary)"
                    )
        rows_by[t.element] = rows
    return reach, rows_by, warn


def _cross_validate(setup: _Setup, model: Model, cases: list[Any], progress: ProgressCallback | None,
                    predict: Callable[[Model, list[Any]], tuple[tuple[ChannelScore, ...], tuple[TargetScore, ...], list[Any]]],
                    tolerance: float, peak_tolerance: float, initial_scores: Sequence[ChannelScore],
                    initial_targets: Sequence[TargetScore]) -> Validation:
    """Leave one case out: fit the others with ``setup``, score the one left out."""
    scores: list[ChannelScore] = []
    targets: list[TargetScore] = []
    folds: list[Fold] = []
    for i, held in enumerate(cases):
        train = cases[:i] + cases[i + 1:]
        opt = _optimise(setup, model, train, progress, (i + 1, len(cases)))
        m = opt.par.model_at(opt.x)
        try:
            train_scores, train_targets, _ = predict(m, train)
            ok, why = _verdict(True, opt, train_scores, train_targets, tolerance, peak_tolerance, "")
            s, t, _ = predict(m, [held])
        except DivergenceError as exc:
            raise InputError(f"cross-validation: the model fitted without case {held.name!r} cannot run it: {exc}") from None
        scores += s
        targets += t
        folds.append(Fold(held.name, ok, why, opt.cost, opt.runner.runs))
    held_names = {c.name for c in cases}
    return Validation(
        "cross-validation", tuple(scores), tuple(targets),
        tuple(s for s in initial_scores if s.case in held_names), tuple(s for s in initial_targets if s.case in held_names),
        tolerance, peak_tolerance, tuple(folds),
    )


__all__ = ["Calibration", "FitProgress", "PEAK_TOLERANCE", "PEAK_WEIGHT", "ProgressCallback", "Stage", "fit"]
