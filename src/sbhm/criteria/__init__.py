"""Injury criteria and signal processing (docs/criteria.md).

* :mod:`sbhm.criteria.cfc` — SAE J211-1 CFC filters and channel-class defaults.
* :mod:`sbhm.criteria.dri` — Dynamic Response Index (Stech & Payne 1969).
* :mod:`sbhm.criteria.hic` — HIC15 / HIC36 (FMVSS 208).
* :mod:`sbhm.criteria.limits` — lumbar and upper-neck axial force limits, and the shared
  :class:`Criterion`.
* :mod:`sbhm.criteria.iso2631_1` — ISO 2631-1 weightings and metrics (a_w, MTVV, VDV, crest factor).
* :mod:`sbhm.criteria.iso2631_5` — ISO 2631-5 spine model and dose (Dz, Dzd, Sd, R, P).
* :mod:`sbhm.criteria.filtering` — the digital realisation both share.
"""

from sbhm.criteria.cfc import (
    CFC_CLASSES,
    CHANNEL_CFC,
    NOMINAL_F3DB_HZ,
    cfc_coefficients,
    cfc_filter,
    default_cfc,
    filter_channel,
    sample_rate,
)
from sbhm.criteria.dri import (
    DRI_LIMIT_MIL_S_9479,
    DRI_LIMIT_STANAG_4569,
    DRI_OMEGA,
    DRI_ZETA,
    DriResult,
    dri,
)
from sbhm.criteria.hic import HIC15_LIMIT, HIC36_LIMIT, HicResult, hic, hic15, hic36
from sbhm.criteria.iso2631_1 import VibrationMetrics, vibration_metrics, weight, weighting_response
from sbhm.criteria.iso2631_5 import SpineDose, iso2631_5
from sbhm.criteria.limits import (
    LUMBAR_COMPRESSION_LIMIT_N,
    NECK_COMPRESSION_LIMIT_N,
    NECK_TENSION_LIMIT_N,
    Criterion,
    lumbar_compression,
    neck_axial,
)

__all__ = [
    "CFC_CLASSES",
    "CHANNEL_CFC",
    "Criterion",
    "DRI_LIMIT_MIL_S_9479",
    "DRI_LIMIT_STANAG_4569",
    "DRI_OMEGA",
    "DRI_ZETA",
    "DriResult",
    "HIC15_LIMIT",
    "HIC36_LIMIT",
    "HicResult",
    "LUMBAR_COMPRESSION_LIMIT_N",
    "NECK_COMPRESSION_LIMIT_N",
    "NECK_TENSION_LIMIT_N",
    "NOMINAL_F3DB_HZ",
    "SpineDose",
    "VibrationMetrics",
    "cfc_coefficients",
    "cfc_filter",
    "default_cfc",
    "dri",
    "filter_channel",
    "hic",
    "hic15",
    "hic36",
    "iso2631_5",
    "lumbar_compression",
    "neck_axial",
    "sample_rate",
    "vibration_metrics",
    "weight",
    "weighting_response",
]
