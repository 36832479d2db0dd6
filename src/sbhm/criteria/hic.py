"""Head Injury Criterion, HIC15 and HIC36 (FMVSS 208; docs/criteria.md).

::

    HIC = max over t1 < t2, t2 - t1 <= W of (t2 - t1) * [ (1/(t2 - t1)) * integral_{t1}^{t2} a dt ]^2.5

with ``a`` the resultant head acceleration in g and ``W`` = 15 ms (HIC15, limit 700) or
36 ms (HIC36, limit 1000), 49 CFR 571.208 S6.2.

Exactness
---------
``t1`` and ``t2`` range over **every pair of sample instants** with ``t2 - t1 <= W``
(no sub-sampling of the windows); the integral is the exact integral of the
piecewise-linear signal (cumulative trapezoid). The search is ``O(n w)`` at worst
(``w`` = samples per window) and vectorised over start samples, one window length at a
time. Start samples whose rigorous upper bound ``S_W(i) * a_max(i)^1.5`` (``S_W`` the
integral over the longest window from ``t_i``, ``a_max`` the largest sample in it) cannot
beat the best value found so far are skipped; the bound holds for every window starting
there (``HIC = S^2.5 / D^1.5`` with ``S <= min(S_W, D a_max)``), so the result is the
same as the full search.

Sign: the acceleration is taken as its magnitude ``|a|`` (for a one-dimensional model,
the resultant of ``a_z``; pass a 3-axis resultant as it is). Filter it first (CFC 1000,
:func:`sbhm.criteria.cfc.filter_channel` with ``"head_acceleration"``).

Note: :class:`sbhm.Result` node accelerations are kinematic (0 at rest, -1 g in free
fall); a dummy's head accelerometer reads that plus 1 g. Over a 15 ms window the
difference is small next to a head strike, but it is the caller's choice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sbhm._checks import finite, series, time_column
from sbhm.criteria.limits import Criterion
from sbhm.errors import InputError

#: HIC15 limit (49 CFR 571.208 S6.2(b), 50th-percentile male).
HIC15_LIMIT = 700.0
#: HIC36 limit (49 CFR 571.208 S6.2(a)).
HIC36_LIMIT = 1000.0
HIC15_SOURCE = "FMVSS 208 (49 CFR 571.208 S6.2): HIC15 <= 700"
HIC36_SOURCE = "FMVSS 208 (49 CFR 571.208 S6.2): HIC36 <= 1000"

#: Relative tolerance on ``t2 - t1 <= W`` so that window lengths that are whole numbers
#: of samples are not lost to rounding of the time column.
_WINDOW_RTOL = 1e-9


@dataclass(frozen=True)
class HicResult:
    """HIC of one head-acceleration history.

    Attributes
    ----------
    value : float
        HIC [-] (acceleration in g, time in s).
    t1, t2 : float
        The maximising window [s]; ``t1 == t2 == time[0]`` when the signal is zero.
    window : float
        The maximum window ``W`` [s] (0.015 for HIC15, 0.036 for HIC36).
    """

    value: float
    t1: float
    t2: float
    window: float

    def criterion(self, limit: float | None = None, source: str | None = None, name: str | None = None) -> Criterion:
        """``Criterion`` named ``hic15`` / ``hic36`` with the FMVSS 208 limit for the window.

        Other windows need ``limit`` (and ideally ``name`` and ``source``).
        """
        if abs(self.window - 0.015) < 1e-12:
            dname, dlimit, dsource = "hic15", HIC15_LIMIT, HIC15_SOURCE
        elif abs(self.window - 0.036) < 1e-12:
            dname, dlimit, dsource = "hic36", HIC36_LIMIT, HIC36_SOURCE
        else:
            if limit is None:
                raise InputError(f"HIC: a window of {self.window:g} s has no standard limit; pass limit=")
            dname, dlimit, dsource = f"hic_{self.window * 1e3:g}ms", limit, "user limit"
        return Criterion.make(
            name or dname,
            self.value,
            dlimit if limit is None else limit,
            "",
            dsource if source is None else source,
            time_s=self.t1,
        )


def _range_max(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``max(x[lo[i] : hi[i] + 1])`` for every ``i`` (sparse table, ``O(n log n)``)."""
    levels = [x]
    span = 1
    length = int(np.max(hi - lo)) + 1
    while 2 * span <= length:
        prev = levels[-1]
        levels.append(np.maximum(prev[:-span], prev[span:]))
        span *= 2
    size = hi - lo + 1
    k = np.floor(np.log2(size)).astype(int)
    out = np.empty(lo.size)
    for level in np.unique(k):
        sel = k == level
        table = levels[level]
        out[sel] = np.maximum(table[lo[sel]], table[hi[sel] - (1 << level) + 1])
    return out


def hic(acceleration_g: Any, time: Any, window: float = 0.036) -> HicResult:
    """HIC over windows up to ``window`` [s], exact over all sample pairs.

    Parameters
    ----------
    acceleration_g : array
        Head acceleration [g] (its magnitude is used), at least 2 samples, linear
        between samples.
    time : array
        Times [s], strictly increasing (uniform or not), same length.
    window : float
        Maximum window ``W`` [s], > 0: 0.015 (HIC15) or 0.036 (HIC36).

    Returns
    -------
    HicResult

    References
    ----------
    49 CFR 571.208 (FMVSS 208) S6.2.
    """
    a = np.abs(series("HIC: head acceleration [g]", acceleration_g, min_samples=2))
    t = time_column(time, a.size, "HIC")
    W = finite("HIC window [s]", window, minimum=0.0, strict=True)
    n = a.size
    # Cumulative integral of the piecewise-linear signal [g s].
    V = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    # Last sample reachable from each start: t[j] - t[i] <= W.
    jmax = np.searchsorted(t, t + W * (1.0 + _WINDOW_RTOL), side="right") - 1
    starts = np.nonzero(jmax > np.arange(n))[0]
    if starts.size == 0:
        raise InputError(f"HIC: the window {W:g} s is shorter than every sample step; no window fits")

    def evaluate(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        d = t[j] - t[i]
        s = V[j] - V[i]
        return d * (np.maximum(s, 0.0) / d) ** 2.5

    # A first candidate: the longest window from every start.
    vals = evaluate(starts, jmax[starts])
    b = int(np.argmax(vals))
    best, bi, bj = float(vals[b]), int(starts[b]), int(jmax[starts[b]])
    if best <= 0.0:
        return HicResult(0.0, float(t[0]), float(t[0]), W)
    # Rigorous bound for every window from start i, then prune.
    amax = _range_max(a, starts, jmax[starts])
    bound = (V[jmax[starts]] - V[starts]) * amax**1.5
    cand = starts[bound > best * (1.0 + 1e-12)]  # ties (and rounding) cannot improve it
    if cand.size:
        # Lags 1 .. reach-1 of each candidate; lag == reach (its longest window) is done.
        reach = jmax[cand] - cand
        for lag in range(1, int(reach.max())):
            keep = reach > lag
            if not np.all(keep):
                cand, reach = cand[keep], reach[keep]
            vals = evaluate(cand, cand + lag)
            m = int(np.argmax(vals))
            if vals[m] > best:
                best, bi, bj = float(vals[m]), int(cand[m]), int(cand[m] + lag)
    return HicResult(best, float(t[bi]), float(t[bj]), W)


def hic15(acceleration_g: Any, time: Any) -> HicResult:
    """HIC with ``W = 15 ms`` (limit 700, FMVSS 208)."""
    return hic(acceleration_g, time, 0.015)


def hic36(acceleration_g: Any, time: Any) -> HicResult:
    """HIC with ``W = 36 ms`` (limit 1000, FMVSS 208)."""
    return hic(acceleration_g, time, 0.036)
