"""Calibration of model tables against reference runs, and goodness-of-fit metrics.

The package, one job per module (see ``docs/calibration.md``):

* :mod:`sbhm.calibration.channels` — channel names (``lumbar``, ``head.a``) and what they
  read in a model;
* :mod:`sbhm.calibration.reference` — reference runs (CSV channels in SI units paired with
  their excitation), case specs ``[NAME=]REFERENCE:EXCITATION`` and TOML case files;
* :mod:`sbhm.calibration.targets` — peak-target cases (an excitation and target peaks,
  no history) and their scores;
* :mod:`sbhm.calibration.parametrisation` — the unknowns of a fit (table ordinates beyond
  the linear range, bounded so the force stays monotonic) and the constraint checks;
* :mod:`sbhm.calibration.knots` — knots placed where the cases reach;
* :mod:`sbhm.calibration.scoring` — runs on the reference grid, peak error, NRMSE and the
  ISO/TS 18571 objective rating of :mod:`sbhm.calibration.iso18571`;
* :mod:`sbhm.calibration.objective` — the cost: history, peak and target residuals;
* :mod:`sbhm.calibration.fit` — the weighted least-squares fit and its progress reports;
* :mod:`sbhm.calibration.validation` — scores of cases not fitted (validation, leave one
  case out) and their verdict;
* :mod:`sbhm.calibration.report` — the :class:`Calibration` result with its provenance;
* :mod:`sbhm.calibration.plotting` — reference against model figures.
"""

from sbhm.calibration.channels import channel_series
from sbhm.calibration.fit import PEAK_TOLERANCE, PEAK_WEIGHT, FitProgress, ProgressCallback, fit
from sbhm.calibration.iso18571 import Rating, rate
from sbhm.calibration.knots import auto_knots, reach_of
from sbhm.calibration.parametrisation import (
    LITERATURE_DAMPING,
    LITERATURE_STIFFNESS,
    Parameter,
    Parametrisation,
    check_constraints,
    is_monotonic,
    linear_block,
    linearity,
    refine_table,
)
from sbhm.calibration.plotting import plot_scores
from sbhm.calibration.reference import (
    CASE_GRAMMAR,
    CaseSpec,
    ReferenceCase,
    channel_kind,
    default_names,
    describe_excitation,
    load_case,
    load_cases,
    load_cases_toml,
    load_reference,
    parse_case,
    parse_case_spec,
    read_cases_toml,
    reference_from_result,
)
from sbhm.calibration.report import Calibration
from sbhm.calibration.scoring import ChannelScore, compare, compare_targets
from sbhm.calibration.targets import TargetCase, TargetScore, peak_column_names, peak_columns
from sbhm.calibration.validation import Fold, Validation

__all__ = [
    "CASE_GRAMMAR",
    "Calibration",
    "CaseSpec",
    "ChannelScore",
    "FitProgress",
    "Fold",
    "LITERATURE_DAMPING",
    "LITERATURE_STIFFNESS",
    "PEAK_TOLERANCE",
    "PEAK_WEIGHT",
    "Parameter",
    "Parametrisation",
    "ProgressCallback",
    "Rating",
    "ReferenceCase",
    "TargetCase",
    "TargetScore",
    "Validation",
    "auto_knots",
    "channel_kind",
    "channel_series",
    "check_constraints",
    "compare",
    "compare_targets",
    "default_names",
    "describe_excitation",
    "fit",
    "is_monotonic",
    "linear_block",
    "linearity",
    "load_case",
    "load_cases",
    "load_cases_toml",
    "load_reference",
    "parse_case",
    "parse_case_spec",
    "peak_column_names",
    "peak_columns",
    "plot_scores",
    "rate",
    "reach_of",
    "read_cases_toml",
    "reference_from_result",
    "refine_table",
]
