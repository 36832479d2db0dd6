"""Calibration of model tables against reference runs, and goodness-of-fit metrics.

The package, one job per module (see ``docs/calibration.md``):

* :mod:`sbhm.calibration.channels` — channel names (``lumbar``, ``head.a``) and what they
  read in a model;
* :mod:`sbhm.calibration.reference` — reference runs (CSV channels in SI units paired with
  their excitation), case specs ``[NAME=]REFERENCE:EXCITATION`` and TOML case files;
* :mod:`sbhm.calibration.parametrisation` — the unknowns of a fit (table ordinates beyond
  the linear range, bounded so the force stays monotonic) and the constraint checks;
* :mod:`sbhm.calibration.scoring` — runs on the reference grid, peak error, NRMSE and the
  ISO/TS 18571 objective rating of :mod:`sbhm.calibration.iso18571`;
* :mod:`sbhm.calibration.fit` — the weighted least-squares fit, its progress reports, and
  the :class:`Calibration` result with its provenance;
* :mod:`sbhm.calibration.plotting` — reference against model figures.
"""

from sbhm.calibration.channels import channel_series
from sbhm.calibration.fit import Calibration, FitProgress, ProgressCallback, fit
from sbhm.calibration.iso18571 import Rating, rate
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
from sbhm.calibration.scoring import ChannelScore, compare

__all__ = [
    "CASE_GRAMMAR",
    "Calibration",
    "CaseSpec",
    "ChannelScore",
    "FitProgress",
    "LITERATURE_DAMPING",
    "LITERATURE_STIFFNESS",
    "Parameter",
    "Parametrisation",
    "ProgressCallback",
    "Rating",
    "ReferenceCase",
    "channel_kind",
    "channel_series",
    "check_constraints",
    "compare",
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
    "plot_scores",
    "rate",
    "read_cases_toml",
    "reference_from_result",
    "refine_table",
]
