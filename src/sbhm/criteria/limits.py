"""Force limits for the spine and neck, and the pieces every criterion shares (docs/criteria.md).

* :class:`Criterion` — one assessed quantity with its limit and source; DRI and HIC
  results turn into one with their ``.criterion()`` methods, and the assessment report
  writes ``"criteria": {NAME: Criterion.to_dict()}``.
* :func:`lumbar_compression` — peak lumbar compression against 6 672 N (1 500 lbf),
  14 CFR 25.562(c)(7) (Hybrid III pelvis-lumbar load cell).
* :func:`neck_axial` — peak upper-neck axial tension and compression against
  4 170 N and 4 000 N, FMVSS 208 (49 CFR 571.208 S6.6, 50th-percentile male Hybrid III).
  A one-dimensional model gives the **axial** force only: there is no shear force and
  no bending moment, so N_ij and the shear limits cannot be assessed.

Forces are **compression positive** [N] (docs/physics.md §1): tension is negative.

Margin convention (all criteria): ``margin = (limit - value) / limit``, a fraction of
the limit. ``margin = 0.25`` means the value is 25 % below the limit; a negative margin
is the fraction by which the limit is exceeded (``-0.1``: 10 % over). ``passed`` is
``value <= limit``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm._checks import series, time_column
from sbhm.errors import InputError

# --------------------------------------------------------------------------- limits

#: Lumbar compression limit [N]: 1 500 lbf, 14 CFR 25.562(c)(7), measured between the
#: pelvis and the lumbar column of a Hybrid III (or FAA Hybrid III) dummy.
LUMBAR_COMPRESSION_LIMIT_N = 6672.0
LUMBAR_SOURCE = "14 CFR 25.562(c)(7): 6 672 N (1 500 lbf) pelvis-lumbar compression"

#: Upper-neck axial tension limit [N], FMVSS 208 (49 CFR 571.208 S6.6), 50th male.
NECK_TENSION_LIMIT_N = 4170.0
#: Upper-neck axial compression limit [N], FMVSS 208 (49 CFR 571.208 S6.6), 50th male.
NECK_COMPRESSION_LIMIT_N = 4000.0
NECK_SOURCE = (
    "FMVSS 208 (49 CFR 571.208 S6.6), 50th-percentile male upper neck: tension 4 170 N, "
    "compression 4 000 N; a 1-D model gives the axial force only (no shear, no moment, no Nij)"
)


# --------------------------------------------------------------------------- criterion


@dataclass(frozen=True)
class Criterion:
    """One assessed quantity against its limit.

    Attributes
    ----------
    name : str
        Key used in the JSON report (``dri``, ``lumbar_compression``, ``neck_tension``,
        ``neck_compression``, ``hic15``, ``hic36``).
    value : float
        The assessed value, in ``unit`` (peak forces are non-negative magnitudes).
    limit : float
        The limit, in ``unit`` (> 0).
    unit : str
        ``"N"`` for forces, ``""`` for the dimensionless DRI and HIC.
    source : str
        Where the limit comes from.
    passed : bool
        ``value <= limit``.
    margin : float
        ``(limit - value) / limit``: positive = reserve as a fraction of the limit,
        negative = fraction by which the limit is exceeded.
    time_s : float or None
        Time [s] at which the value occurs (peak time; HIC: ``t1``), when known. Not part
        of the JSON form.
    """

    name: str
    value: float
    limit: float
    unit: str
    source: str
    passed: bool
    margin: float
    time_s: float | None = None

    @classmethod
    def make(cls, name: str, value: float, limit: float, unit: str, source: str,
             time_s: float | None = None) -> "Criterion":
        """Build a criterion, computing ``passed`` and ``margin`` from ``value`` and ``limit``."""
        v = float(value)
        lim = float(limit)
        if not (math.isfinite(lim) and lim > 0.0):
            raise InputError(f"{name}: the limit must be a finite number > 0, got {lim:g}")
        if not math.isfinite(v):
            raise InputError(f"{name}: the value must be finite, got {v}")
        return cls(name=name, value=v, limit=lim, unit=unit, source=source,
                   passed=bool(v <= lim), margin=(lim - v) / lim,
                   time_s=None if time_s is None else float(time_s))

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: ``{"value", "limit", "unit", "source", "passed", "margin"}``."""
        return {
            "value": self.value,
            "limit": self.limit,
            "unit": self.unit,
            "source": self.source,
            "passed": self.passed,
            "margin": self.margin,
        }


# --------------------------------------------------------------------------- validation
# Shared by cfc, dri and hic: one sentence naming the field, as InputError requires.




def _force(force_N: Any, time: Any, what: str) -> tuple[np.ndarray, np.ndarray]:
    f = series(f"{what}: force [N]", force_N, min_samples=1)
    return f, time_column(time, f.size, what)


# --------------------------------------------------------------------------- force criteria


def lumbar_compression(force_N: Any, time: Any, *, limit_N: float = LUMBAR_COMPRESSION_LIMIT_N) -> Criterion:
    """Peak lumbar compression against 14 CFR 25.562(c)(7).

    Parameters
    ----------
    force_N : array
        Lumbar (pelvis-lumbar) axial force history [N], compression positive. Filter it
        first if you want crash practice (``filter_channel(..., "lumbar_force")``).
    time : array
        Times [s], strictly increasing, same length.
    limit_N : float
        Limit [N]; default 6 672 N (1 500 lbf).

    Returns
    -------
    Criterion
        ``name="lumbar_compression"``, value = ``max(0, max(force_N))`` [N] (0 when the
        section is never in compression), ``time_s`` its time.
    """
    f, t = _force(force_N, time, "lumbar compression")
    k = int(np.argmax(f))
    value = max(float(f[k]), 0.0)
    return Criterion.make("lumbar_compression", value, limit_N, "N", LUMBAR_SOURCE,
                          time_s=float(t[k]) if f[k] > 0 else float(t[0]))


def neck_axial(
    force_N: Any,
    time: Any,
    *,
    tension_limit_N: float = NECK_TENSION_LIMIT_N,
    compression_limit_N: float = NECK_COMPRESSION_LIMIT_N,
) -> tuple[Criterion, Criterion]:
    """Peak upper-neck axial tension and compression against FMVSS 208.

    A one-dimensional model gives the axial force only; FMVSS 208's shear limits and
    N_ij need shear force and bending moment, which it does not have.

    Parameters
    ----------
    force_N : array
        Upper-neck (cervical section) axial force [N], compression positive, tension
        negative.
    time : array
        Times [s], strictly increasing, same length.

    Returns
    -------
    (Criterion, Criterion)
        ``neck_tension`` (value = ``max(0, -min(force_N))`` [N], a magnitude) and
        ``neck_compression`` (value = ``max(0, max(force_N))`` [N]).
    """
    f, t = _force(force_N, time, "neck axial force")
    kt = int(np.argmin(f))
    kc = int(np.argmax(f))
    tension = Criterion.make("neck_tension", max(-float(f[kt]), 0.0), tension_limit_N, "N", NECK_SOURCE,
                             time_s=float(t[kt]) if f[kt] < 0 else float(t[0]))
    compression = Criterion.make("neck_compression", max(float(f[kc]), 0.0), compression_limit_N, "N",
                                 NECK_SOURCE, time_s=float(t[kc]) if f[kc] > 0 else float(t[0]))
    return tension, compression
