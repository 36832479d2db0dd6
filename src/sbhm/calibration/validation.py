"""How well a calibrated model predicts cases it was not fitted to.

A fit that matches its own cases says little about others (docs/calibration.md). Two
checks, both reported beside the fitted scores:

* **validation** (``fit(..., validate=[...])``): cases that are *not* fitted are scored
  with the fitted model (and with the start, for comparison): peak errors, NRMSE and the
  ISO/TS 18571 rating of each history channel, the error of each peak target;
* **cross-validation** (``fit(..., cross_validate=True)``): leave one case out — for each
  fitted case, the same fit (same settings, knots placed from the other cases) is made on
  the other cases and predicts the one left out. Its errors are the predictive error to
  expect on a new case like these.

The verdict of each is plain: every peak error within ``peak_tolerance`` (relative) and
every history NRMSE within ``tolerance``, or the worst one named with its size. A model
is to be trusted on new cases only to about its validation (or cross-validation) error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from sbhm.calibration.scoring import ChannelScore
from sbhm.calibration.targets import TargetScore


@dataclass(frozen=True)
class Fold:
    """One fold of a cross-validation: the case left out, and how the fit on the others
    ended (``success``, ``message``, ``cost``, ``runs``)."""

    held_out: str
    success: bool
    message: str
    cost: float
    runs: int

    def to_dict(self) -> dict[str, Any]:
        return {"held_out": self.held_out, "success": self.success, "message": self.message, "cost": self.cost,
                "runs": self.runs}


@dataclass(frozen=True, eq=False)
class Validation:
    """Scores of cases not fitted, and the verdict against the tolerances.

    ``kind`` is ``"validation"`` (``validate=`` cases scored with the fitted model) or
    ``"cross-validation"`` (each fitted case scored with the model fitted without it;
    ``folds`` says how each of those fits ended). ``scores`` / ``target_scores`` are the
    predictions' scores; ``initial_scores`` / ``initial_target_scores`` the starting
    model's on the same cases. ``tolerance`` bounds each history NRMSE [-] and
    ``peak_tolerance`` each relative peak (or target) error [-].
    """

    kind: Literal["validation", "cross-validation"]
    scores: tuple[ChannelScore, ...]
    target_scores: tuple[TargetScore, ...]
    initial_scores: tuple[ChannelScore, ...]
    initial_target_scores: tuple[TargetScore, ...]
    tolerance: float
    peak_tolerance: float
    folds: tuple[Fold, ...] = field(default=())

    def peak_errors(self) -> list[tuple[float, str, str]]:
        """``(relative error, case, channel or target)`` of every peak scored."""
        out = [(s.peak_error_relative, s.case, s.channel) for s in self.scores]
        out += [(s.error_relative, s.case, s.key) for s in self.target_scores]
        return out

    @property
    def worst_peak_error(self) -> tuple[float, str, str]:
        """The peak error of largest magnitude, with its case and channel."""
        return max(self.peak_errors(), key=lambda e: abs(e[0]))

    @property
    def rms_peak_error(self) -> float:
        """Root mean square of the relative peak errors [-]."""
        errs = [e for e, _, _ in self.peak_errors()]
        return math.sqrt(sum(e * e for e in errs) / len(errs))

    @property
    def worst_nrmse(self) -> float:
        """Largest NRMSE of the history channels (NaN when there are none)."""
        return max((s.nrmse for s in self.scores), default=math.nan)

    @property
    def passed(self) -> bool:
        """Every peak error within ``peak_tolerance`` and every NRMSE within ``tolerance``."""
        return all(abs(e) <= self.peak_tolerance for e, _, _ in self.peak_errors()) and all(
            s.nrmse <= self.tolerance for s in self.scores
        )

    def message(self) -> str:
        """One plain sentence: the error to expect, and whether it exceeds the tolerance."""
        err, case, channel = self.worst_peak_error
        what = ("validation" if self.kind == "validation"
                else f"cross-validation (leave one case out, {len(self.folds)} folds)")
        cases = len({s.case for s in self.scores} | {s.case for s in self.target_scores})
        head = (f"{what}: on {cases} case(s) not fitted the predicted peaks are off by up to {err:+.2%} "
                f"(case {case!r}, {channel}; rms {self.rms_peak_error:.2%})")
        if self.scores:
            worst = max(self.scores, key=lambda s: s.nrmse)
            head += f", NRMSE up to {worst.nrmse:.3g} (case {worst.case!r}, {worst.channel})"
        if self.passed:
            return (head + f", within the tolerances (peaks {self.peak_tolerance:.2%}, NRMSE {self.tolerance:g}): "
                    "expect errors of about this size on similar new cases")
        over = [f"peak error {abs(err):.2%} > {self.peak_tolerance:.2%}"] if abs(err) > self.peak_tolerance else []
        if self.scores and self.worst_nrmse > self.tolerance:
            over.append(f"NRMSE {self.worst_nrmse:.3g} > {self.tolerance:g}")
        return (head + f"; this EXCEEDS the tolerance ({', '.join(over)}): do not trust the calibrated model's "
                "predictions beyond the fitted cases to better than this")

    def to_dict(self) -> dict[str, Any]:
        """JSON form: the verdict, the summary errors and every score."""
        err, case, channel = self.worst_peak_error
        return {
            "kind": self.kind,
            "passed": self.passed,
            "message": self.message(),
            "tolerance": self.tolerance,
            "peak_tolerance": self.peak_tolerance,
            "worst_peak_error_relative": err,
            "worst_peak_case": case,
            "worst_peak_channel": channel,
            "rms_peak_error_relative": self.rms_peak_error,
            "worst_nrmse": self.worst_nrmse if self.scores else None,
            "scores": [s.to_dict() for s in self.scores],
            "target_scores": [s.to_dict() for s in self.target_scores],
            "initial_scores": [s.to_dict() for s in self.initial_scores],
            "initial_target_scores": [s.to_dict() for s in self.initial_target_scores],
            "folds": [f.to_dict() for f in self.folds],
        }


__all__ = ["Fold", "Validation"]
