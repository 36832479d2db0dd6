"""Calibration of model tables against reference runs, and goodness-of-fit metrics.

:mod:`sbhm.calibration.reference` reads reference runs (CSV channels in SI units paired
with their excitation); :mod:`sbhm.calibration.fit` fits a model's tables to them by
weighted least squares and scores a model against them (peak error, NRMSE, and the
ISO/TS 18571 objective rating of :mod:`sbhm.calibration.iso18571`). See ``docs/calibration.md``.
"""

from sbhm.calibration.fit import (
    LITERATURE_DAMPING,
    LITERATURE_STIFFNESS,
    Calibration,
    ChannelScore,
    FitProgress,
    Parameter,
    Parametrisation,
    channel_series,
    check_constraints,
    compare,
    fit,
    is_monotonic,
    linear_block,
    linearity,
    plot_scores,
    refine_table,
)
from sbhm.calibration.iso18571 import Rating, rate
from sbhm.calibration.reference import (
    CASE_GRAMMAR,
    ReferenceCase,
    channel_kind,
    describe_excitation,
    load_case,
    load_cases_toml,
    load_reference,
    parse_case,
    reference_from_result,
)

__all__ = [
    "CASE_GRAMMAR",
    "Calibration",
    "ChannelScore",
    "FitProgress",
    "LITERATURE_DAMPING",
    "LITERATURE_STIFFNESS",
    "Parameter",
    "Parametrisation",
    "Rating",
    "ReferenceCase",
    "channel_kind",
    "channel_series",
    "check_constraints",
    "compare",
    "describe_excitation",
    "fit",
    "is_monotonic",
    "linear_block",
    "linearity",
    "load_case",
    "load_cases_toml",
    "load_reference",
    "plot_scores",
    "parse_case",
    "rate",
    "reference_from_result",
    "refine_table",
]
