"""Scores of a model against reference cases: runs on the reference grid, peak error,
NRMSE and the ISO/TS 18571 rating (docs/calibration.md).

:class:`CaseRunner` simulates the cases of a fit or a comparison with ``sbhm.simulate``
and samples each channel on its reference grid: the output step is chosen so that the
samples fall on the reference grid when it is a multiple of the solver step; otherwise
the channel is interpolated linearly from every step. :func:`compare` scores a model
without fitting, :func:`compare_targets` the same for peak-target cases.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from sbhm.calibration.channels import channel_kind, channel_series
from sbhm.calibration.reference import ReferenceCase
from sbhm.calibration.targets import TargetCase, TargetScore, peak_columns, score_targets
from sbhm.errors import InputError
from sbhm.model import Model
from sbhm.simulate import DEFAULT_DT, DEFAULT_SOLVER, METHODS, settle_seconds

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.calibration.iso18571 import Rating


#: tolerances of the adaptive solver in calibration runs: tighter than :func:`sbhm.simulate`'s
#: defaults (rtol 1e-6, atol 1e-9), because the fit differentiates the residuals by finite
#: differences (a relative step of 1e-4), and the adaptive solver's choice of steps changes
#: with the parameters: at the default tolerances that noise is a visible share of each
#: difference, stops the optimiser early and leaves a fit of an out-of-family dummy 2-3 times
#: worse (docs/calibration.md, "The fit")
ADAPTIVE_TOLERANCES = {"rtol": 1e-9, "atol": 1e-12}


def check_channels(model: Model, case: ReferenceCase) -> None:
    """InputError if a channel of ``case`` names a section, element or node ``model`` lacks."""
    sections = [s.name for s in model.sections]
    elements = [e.name for e in model.elements]
    nodes = list(model.node_names)
    for ch in case.channels:
        kind = channel_kind(ch)
        have = {"section": sections, "element": elements, "node": nodes}[kind.target]
        if kind.name not in have:
            raise InputError(
                f"reference case {case.name!r}: channel {ch!r} names no {kind.target} of model {model.name!r} "
                f"({kind.target}s: {', '.join(have)})"
            )


@dataclass(frozen=True, eq=False)
class ChannelScore:
    """Goodness of fit of one channel of one case (SI units; ``unit`` names them).

    ``time``, ``reference`` and ``simulated`` are on the reference grid. The peak is the
    reference's extremum of largest magnitude; the simulated peak is the extremum of the
    same sign on the same grid. ``peak_error = simulated - reference`` and its relative
    form divides by ``|reference peak|``. ``nrmse = rms(sim - ref) / scale`` with
    ``scale`` the reference's range (max - min).
    """

    case: str
    channel: str
    unit: str
    time: np.ndarray = field(repr=False)
    reference: np.ndarray = field(repr=False)
    simulated: np.ndarray = field(repr=False)
    weight: float
    scale: float
    rmse: float
    nrmse: float
    peak_reference: float
    t_peak_reference: float
    peak_simulated: float
    t_peak_simulated: float

    @property
    def peak_error(self) -> float:
        return self.peak_simulated - self.peak_reference

    @property
    def peak_error_relative(self) -> float:
        return self.peak_error / abs(self.peak_reference) if self.peak_reference else math.inf

    @property
    def peak_time_error(self) -> float:
        return self.t_peak_simulated - self.t_peak_reference

    @functools.cached_property
    def rating(self) -> "Rating | None":
        """ISO/TS 18571 objective rating of the simulated against the reference curve, or
        ``None`` when the curve cannot be rated (see :attr:`rating_note`)."""
        from sbhm.calibration.iso18571 import rate

        try:
            return rate(self.reference, self.simulated, self.time)
        except InputError as exc:
            self.__dict__["rating_note"] = str(exc)
            return None

    @property
    def rating_note(self) -> str:
        """Why :attr:`rating` is ``None`` (empty when it is not)."""
        _ = self.rating
        return self.__dict__.get("rating_note", "")

    def to_dict(self) -> dict[str, Any]:
        """JSON form (no arrays)."""
        return {
            "case": self.case,
            "channel": self.channel,
            "unit": self.unit,
            "weight": self.weight,
            "scale": self.scale,
            "rmse": self.rmse,
            "nrmse": self.nrmse,
            "peak_reference": self.peak_reference,
            "t_peak_reference_s": self.t_peak_reference,
            "peak_simulated": self.peak_simulated,
            "t_peak_simulated_s": self.t_peak_simulated,
            "peak_error": self.peak_error,
            "peak_error_relative": self.peak_error_relative,
            "peak_time_error_s": self.peak_time_error,
            "iso18571": self.rating.to_dict() if self.rating is not None else {"not_rated": self.rating_note},
        }


def channel_scale(values: np.ndarray) -> float:
    """Range of the reference (max - min); its largest magnitude if constant; 1 if zero."""
    v = np.asarray(values)
    span = float(v.max() - v.min())
    if span > 0:
        return span
    top = float(np.max(np.abs(v)))
    return top if top > 0 else 1.0


def score_channel(case: str, channel: str, t: np.ndarray, ref: np.ndarray, sim: np.ndarray, weight: float, scale: float) -> ChannelScore:
    """The :class:`ChannelScore` of ``sim`` against ``ref`` on the grid ``t`` [s]."""
    i = int(np.argmax(np.abs(ref)))
    sign = 1.0 if ref[i] >= 0 else -1.0
    k = int(np.argmax(sign * sim))
    rmse = float(np.sqrt(np.mean((sim - ref) ** 2)))
    return ChannelScore(
        case, channel, channel_kind(channel).si_unit, t, ref, sim, float(weight), float(scale), rmse, rmse / scale,
        float(ref[i]), float(t[i]), float(sim[k]), float(t[k]),
    )


class CaseRunner:
    """Simulates the cases for a model and samples the channels on the reference grids.

    A :class:`~sbhm.calibration.targets.TargetCase` is run over its window with peaks
    only (peaks come from every solver step). ``step`` is the solver's fixed step [s]
    (None for the adaptive solver); ``runs`` counts the simulations made."""

    def __init__(self, cases: Sequence[ReferenceCase | TargetCase], solver: str, dt: float | None, settle: Any) -> None:
        if solver not in METHODS:
            raise InputError(f"solver must be one of {', '.join(METHODS)}, got {solver!r}")
        settle_seconds(settle)
        self.solver, self.settle = solver, settle
        #: the adaptive solver's tolerances in calibration runs (:data:`ADAPTIVE_TOLERANCES`)
        self.tolerances: dict[str, float] = dict(ADAPTIVE_TOLERANCES) if solver == "adaptive" else {}
        self.step = None if solver == "adaptive" else (DEFAULT_DT[solver] if dt is None else float(dt))
        self.dt = dt
        self.plans: list[tuple[Any, float, float | None]] = []
        for case in cases:
            if isinstance(case, TargetCase):  # peaks only, over the case's window
                self.plans.append((case, case.duration, None))
                continue
            t = case.time
            if self.step is None:
                out_dt = float(np.min(np.diff(t))) if t.size > 1 else case.duration
                duration = case.duration if case.duration > 0 else out_dt
                out_dt = min(out_dt, duration)
            else:
                n = t / self.step
                ints = np.round(n)
                if np.all(np.abs(n - ints) <= 1e-6 * np.maximum(1.0, np.abs(n))):
                    stride = int(np.gcd.reduce(ints.astype(np.int64))) or 1
                else:
                    stride = 1
                n_window = max(1, int(math.ceil(t[-1] / (stride * self.step) - 1e-9))) * stride
                duration = n_window * self.step
                out_dt = stride * self.step
            self.plans.append((case, duration, out_dt))
        self.runs = 0

    def run(self, model: Model) -> list[Any]:
        """One :class:`~sbhm.Result` per case (DivergenceError if a run diverges)."""
        from sbhm.simulate import simulate

        results = []
        for case, duration, out_dt in self.plans:
            self.runs += 1
            results.append(simulate(
                model, case.excitation, duration=duration, solver=self.solver, dt=self.dt,  # type: ignore[arg-type]
                settle=self.settle, output_dt=out_dt, **self.tolerances,
            ))
        return results

    @staticmethod
    def sampled(result: Any, case: ReferenceCase, channel: str) -> np.ndarray:
        """``channel`` of ``result`` at the case's sample times (linear interpolation)."""
        return np.interp(case.time, result.time, channel_series(result, channel))


def compare(
    model: Model,
    cases: Sequence[ReferenceCase] | ReferenceCase,
    *,
    channels: Sequence[str] | None = None,
    weights: Mapping[str, float] | None = None,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
) -> tuple[ChannelScore, ...]:
    """Scores of ``model`` against reference cases (peak error, NRMSE), without fitting.

    ``channels`` restricts the channels compared (every case must have them); ``weights``
    (by channel, or ``"case/channel"``) are only recorded. Solver settings as
    :func:`sbhm.simulate`.
    """
    case_list = prepare_cases(model, cases, channels)
    targets = [c.name for c in case_list if isinstance(c, TargetCase)]
    if targets:
        raise InputError(f"compare scores histories; case {targets[0]!r} gives peak targets: score it with compare_targets")
    runner = CaseRunner(case_list, solver, dt, settle)
    return score_cases(runner, runner.run(model), case_list, weights)


def compare_targets(
    model: Model,
    cases: Sequence[TargetCase] | TargetCase,
    *,
    weights: Mapping[str, float] | None = None,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
) -> tuple[TargetScore, ...]:
    """How ``model`` meets the peak targets of target cases
    (:class:`~sbhm.calibration.targets.TargetCase`), without fitting."""
    case_list = prepare_cases(model, cases, None)
    refs = [c.name for c in case_list if not isinstance(c, TargetCase)]
    if refs:
        raise InputError(f"compare_targets scores peak targets; case {refs[0]!r} is a history: score it with compare")
    runner = CaseRunner(case_list, solver, dt, settle)
    return score_targets_of(runner.run(model), case_list, weights)


def score_targets_of(results: Sequence[Any], cases: Sequence[Any], weights: Mapping[str, float] | None) -> tuple[TargetScore, ...]:
    """Target scores of every :class:`TargetCase` among ``cases`` (``results`` in the same order)."""
    out: list[TargetScore] = []
    for case, res in zip(cases, results):
        if isinstance(case, TargetCase):
            w = {key: channel_weight(weights, case.name, key) for key in case.targets}
            out.extend(score_targets(case, peak_columns(res), w))
    return tuple(out)


def prepare_cases(model: Model, cases: Any, channels: Sequence[str] | None) -> list[Any]:
    """The cases (:class:`ReferenceCase` and :class:`~sbhm.calibration.targets.TargetCase`)
    as a list, the histories restricted to ``channels`` if given; InputError for no case,
    a non-case, two cases of one name, or a channel or target the case or the model lacks."""
    if isinstance(cases, (ReferenceCase, TargetCase)):
        cases = [cases]
    case_list = list(cases)
    if not case_list:
        raise InputError("give at least one reference case")
    for c in case_list:
        if not isinstance(c, (ReferenceCase, TargetCase)):
            raise InputError(
                f"cases must be sbhm ReferenceCase or TargetCase objects (see load_reference, load_cases), got {type(c).__name__}"
            )
    names = [c.name for c in case_list]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise InputError(f"two reference cases are named {dup!r}; give them distinct names (name= in load_reference)")
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    if channels is not None:
        case_list = [c.select(list(channels)) if isinstance(c, ReferenceCase) else c for c in case_list]
    for c in case_list:
        if isinstance(c, TargetCase):
            c.check(model)
        else:
            check_channels(model, c)
    return case_list


def channel_weight(weights: Mapping[str, float] | None, case: str, channel: str) -> float:
    """The weight of ``case``/``channel``: by ``"case/channel"``, else by channel, else by
    case, else 1 (InputError unless finite and >= 0)."""
    if not weights:
        return 1.0
    w = weights.get(f"{case}/{channel}", weights.get(channel, weights.get(case, 1.0)))
    w = float(w)
    if not (math.isfinite(w) and w >= 0):
        raise InputError(f"weight for {case}/{channel} must be a finite number >= 0, got {w!r}")
    return w


def score_cases(runner: CaseRunner, results: Sequence[Any], cases: Sequence[Any], weights: Mapping[str, float] | None) -> tuple[ChannelScore, ...]:
    """Scores of every history case and channel, in case order then channel order (target
    cases: :func:`score_targets_of`)."""
    out = []
    for case, res in zip(cases, results):
        if isinstance(case, TargetCase):
            continue
        for ch, ref in case.channels.items():
            sim = runner.sampled(res, case, ch)
            out.append(score_channel(case.name, ch, case.time, ref, sim, channel_weight(weights, case.name, ch), channel_scale(ref)))
    return tuple(out)


__all__ = [
    "ADAPTIVE_TOLERANCES",
    "CaseRunner",
    "ChannelScore",
    "channel_scale",
    "channel_weight",
    "check_channels",
    "compare",
    "compare_targets",
    "prepare_cases",
    "score_cases",
    "score_channel",
    "score_targets_of",
]
