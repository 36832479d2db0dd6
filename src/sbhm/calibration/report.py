"""The result of a fit: :class:`Calibration` — the fitted model, its scores, its
validation, the report as data (:meth:`Calibration.to_dict`) and the self-contained
model file with its provenance (:meth:`Calibration.save`). See docs/calibration.md."""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sbhm.calibration.parametrisation import Parameter
from sbhm.calibration.plotting import plot_scores
from sbhm.calibration.scoring import ChannelScore, compare
from sbhm.calibration.targets import TargetScore
from sbhm.calibration.validation import Validation
from sbhm.errors import InputError
from sbhm.io import write_text_atomic
from sbhm.model import Model

METHOD = "weighted least squares, scipy.optimize.least_squares(method='trf'), bounded"


@dataclass(frozen=True, eq=False)
class Calibration:
    """Result of :func:`~sbhm.calibration.fit`.

    ``model`` is the fitted model; ``values`` the fitted parameter values (in the order
    of ``parameters``); ``scores`` / ``initial_scores`` the per case and channel goodness
    of fit of the fitted / starting model on the history cases, ``target_scores`` /
    ``initial_target_scores`` the same for peak targets; ``cost`` = 0.5 |r|² of the
    residuals (histories, peak terms, targets; ``cost_parts`` splits it);
    ``cost_history`` the cost at each accepted point of the best start; ``success`` and
    ``message`` the verdict (the message ends with the validation verdicts); ``warnings``
    what the user should know (knots the data do not reach, parameters ending on a bound,
    runs that diverged); ``constraints`` the checks of
    :func:`~sbhm.calibration.parametrisation.check_constraints`; ``reach`` per fitted
    element the largest compression and tension deflection [m] over all fitted cases
    (fitted model); ``knots`` per fitted element the table as fitted with, per knot,
    whether the data reach it; ``knots_placed`` the knots [m] the automatic placement
    added; ``validation`` / ``cross_validation`` the scores of cases not fitted
    (:class:`~sbhm.calibration.validation.Validation`, None when not asked for).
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
    cases: tuple[Any, ...] = field(default=(), repr=False)
    settings: dict[str, Any] = field(default_factory=dict)
    runs: int = 0
    target_scores: tuple[TargetScore, ...] = field(default=(), repr=False)
    initial_target_scores: tuple[TargetScore, ...] = field(default=(), repr=False)
    cost_parts: dict[str, float] = field(default_factory=dict)
    knots_placed: dict[str, list[float]] = field(default_factory=dict)
    validation: Validation | None = field(default=None, repr=False)
    cross_validation: Validation | None = field(default=None, repr=False)
    validation_cases: tuple[Any, ...] = field(default=(), repr=False)

    def parameter_values(self) -> dict[str, float]:
        """Fitted value of each parameter by name."""
        return {p.name: float(v) for p, v in zip(self.parameters, self.values)}

    def score(self, case: str, channel: str, *, initial: bool = False) -> ChannelScore:
        """The score of one case and channel (fitted model, or the start with ``initial``)."""
        for s in self.initial_scores if initial else self.scores:
            if s.case == case and s.channel == channel:
                return s
        raise InputError(f"no score for case {case!r} channel {channel!r}")

    def target_score(self, case: str, key: str, *, initial: bool = False) -> TargetScore:
        """The score of one target of one case (fitted model, or the start with ``initial``)."""
        for s in self.initial_target_scores if initial else self.target_scores:
            if s.case == case and s.key == key:
                return s
        raise InputError(f"no target score for case {case!r} target {key!r}")

    @property
    def worst_nrmse(self) -> float:
        """Largest NRMSE of the fitted history channels (NaN with target cases only)."""
        return max((s.nrmse for s in self.scores), default=math.nan)

    @property
    def worst_peak_error(self) -> float:
        """Largest relative peak error of the fitted cases (history peaks and targets)."""
        errs = [abs(s.peak_error_relative) for s in self.scores] + [abs(s.error_relative) for s in self.target_scores]
        return max(errs, default=math.nan)

    def _common(self) -> dict[str, Any]:
        return {
            "success": self.success,
            "message": self.message,
            "warnings": list(self.warnings),
            "cost": self.cost,
            "initial_cost": self.initial_cost,
            "cost_parts": dict(self.cost_parts),
            "parameters": [{**p.to_dict(), "value": float(v)} for p, v in zip(self.parameters, self.values)],
            "knots_placed_m": {k: list(v) for k, v in self.knots_placed.items()},
            "scores": [s.to_dict() for s in self.scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "target_scores": [s.to_dict() for s in self.target_scores],
            "initial_target_scores": [s.to_dict() for s in self.initial_target_scores],
            "validation": self.validation.to_dict() if self.validation is not None else None,
            "cross_validation": self.cross_validation.to_dict() if self.cross_validation is not None else None,
            "constraints": self.constraints,
            "reach_m": {k: {"compression": v[0], "tension": v[1]} for k, v in self.reach.items()},
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no arrays): verdict, parameters, tables, scores, validation, checks."""
        return {
            **self._common(),
            "cost_history": list(self.cost_history),
            "start_costs": list(self.start_costs),
            "runs": self.runs,
            "tables": self.knots,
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
            "method": METHOD,
            "settings": self.settings,
            "cases": [c.describe() for c in self.cases],
            "validation_cases": [c.describe() for c in self.validation_cases],
            **self._common(),
        }

    def plot(self, linear_model: Model | None = None) -> Any:
        """Reference vs the starting and the fitted model (and ``linear_model``, e.g.
        ``sbhm.load_model("boileau-rakheja-1998", seat=True)``, if given), one panel per
        history case and channel (validation cases included, marked). Returns the
        matplotlib Figure."""
        fitted = list(self.scores)
        start = list(self.initial_scores)
        if self.validation is not None:
            fitted += [_relabel(s) for s in self.validation.scores]
            start += [_relabel(s) for s in self.validation.initial_scores]
        if not fitted:
            raise InputError("nothing to plot: the calibration has no history case (peak targets only)")
        curves: dict[str, Sequence[ChannelScore]] = {"start": start, "fitted": fitted}
        if linear_model is not None:
            s = self.settings
            hist = [c for c in self.cases if hasattr(c, "channels")]
            lin = list(compare(linear_model, hist, solver=s["solver"], dt=s["dt"], settle=s["settle"])) if hist else []
            vhist = [c for c in self.validation_cases if hasattr(c, "channels")]
            if vhist:
                lin += [_relabel(x) for x in compare(linear_model, vhist, solver=s["solver"], dt=s["dt"], settle=s["settle"])]
            curves = {"linear": lin, **curves}
        return plot_scores(curves)

    def save(self, path: str | Path) -> Path:
        """Write the fitted model as self-contained JSON (``Model.to_dict()`` plus a
        ``"provenance"`` object), completely or not at all; ``sbhm.load_model(path)`` reads
        the model back. An unwritable path is an InputError naming it."""
        data = self.model.to_dict()
        data["provenance"] = jsonable(self.provenance())
        return write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n", "fitted model file")


def _relabel(s: ChannelScore) -> ChannelScore:
    """A validation case's score, its case marked ``(not fitted)`` in figures."""
    import dataclasses

    return dataclasses.replace(s, case=f"{s.case} (not fitted)")


def jsonable(obj: Any) -> Any:
    """Replace non-finite floats by None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    return obj


__all__ = ["Calibration", "METHOD", "jsonable"]
