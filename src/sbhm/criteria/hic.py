"""Head Injury Criterion, HIC15 and HIC36 (FMVSS 208; docs/criteria.md).

::

    HIC = max over t1 < t2, t2 - t1 <= W of (t2 - t1) * [ (1/(t2 - t1)) * integral_{t1}^{t2} a dt ]^2.5

with ``a`` the resultant head acceleration in g and ``W`` = 15 ms (HIC15, limit 700) or
36 ms (HIC36, limit 1000), 49 CFR 571.208 S6.2.

Exactness
---------
FMVSS 208 takes the maximum over "any two points in time", so ``t1`` and ``t2`` range over
the whole record, not only its sample instants: the signal is taken as **linear between
samples** and the result is the supremum over that continuous signal, exact (to rounding) for
piecewise-linear input on any grid, uniform or not. (A search over pairs of sample instants
is low on coarse records: a 10-ms step of 50 g with 1-ms edges sampled at 1 kHz gives 176.8
between samples against the 183.9 of the signal it samples.)

How: with ``V(t) = ∫ a dt`` (piecewise quadratic) and ``f(t1, t2) = S^2.5/D^1.5``,
``S = V(t2) − V(t1)``, ``D = t2 − t1 <= W``, ``f`` has continuous first derivatives
(``∂f/∂t2 = 0 ⇔ a(t2) = 0.6 S/D``, ``∂f/∂t1 = 0 ⇔ a(t1) = 0.6 S/D``), so the maximiser is

* an interior point with ``a(t1) = a(t2) = 0.6 S/D``, or
* on ``D = W`` with ``a(t1) = a(t2)``, or
* on an edge where ``t1`` or ``t2`` is a sample instant (the record's ends among them), with
  the other end stationary or on ``D = W``.

For ``t1`` in segment ``i`` and ``t2`` in segment ``j`` (``a`` linear in each) every one of
these conditions is a linear or quadratic equation, solved in closed form (on the level curve
``a(t1) = a(t2) = c`` the interior condition is ``1.75 p c² + 2.5 (Δ + q) c − 1.5 (ΔV + r) = 0``
with ``p, q, r`` from the two segments' slopes; flat segments have their own linear forms).
The candidates of every segment pair are evaluated with the exact ``V``. Pairs are visited
window length by window length and skipped when a rigorous bound cannot beat the best value
found so far: first per start segment (``S_W · a_max^1.5``), then per pair (``S`` bounded by
the largest sample of each of the two segments, ``f`` quasi-convex along each end's segment,
so the bound is the largest of four corner values); the first best value is the search over
pairs of sample instants. The result is the same as the full search.

Sign: the acceleration is taken as its magnitude ``|a|`` (for a one-dimensional model,
the resultant of ``a_z``; pass a 3-axis resultant as it is). The magnitude of a linear piece
that crosses zero is not linear, so the zero crossings are added as knots first. Filter it first (CFC 1000,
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


def _magnitude_knots(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(t, |a|)`` with the zero crossings of the linear pieces added as knots, so that ``|a|``
    is linear between the returned knots (crossings that round onto a sample are dropped)."""
    k = np.flatnonzero(a[:-1] * a[1:] < 0.0)
    if k.size:
        tc = t[k] + (t[k + 1] - t[k]) * (a[k] / (a[k] - a[k + 1]))
        ok = (tc > t[k]) & (tc < t[k + 1])
        k, tc = k[ok], tc[ok]
        t = np.insert(t, k + 1, tc)
        a = np.insert(a, k + 1, 0.0)
    return t, np.abs(a)


def _sample_pairs(a: np.ndarray, t: np.ndarray, V: np.ndarray, W: float) -> tuple[float, int, int]:
    """Best window over pairs of knots (the first candidate of the continuous search)."""
    n = a.size
    jmax = np.searchsorted(t, t + W * (1.0 + _WINDOW_RTOL), side="right") - 1
    starts = np.nonzero(jmax > np.arange(n))[0]
    if starts.size == 0:
        return 0.0, 0, 0

    def evaluate(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        d = t[j] - t[i]
        s = V[j] - V[i]
        return d * (np.maximum(s, 0.0) / d) ** 2.5

    vals = evaluate(starts, jmax[starts])
    b = int(np.argmax(vals))
    best, bi, bj = float(vals[b]), int(starts[b]), int(jmax[starts[b]])
    if best <= 0.0:
        return 0.0, 0, 0
    amax = _range_max(a, starts, jmax[starts])
    bound = (V[jmax[starts]] - V[starts]) * amax**1.5
    cand = starts[bound > best * (1.0 + 1e-12)]
    if cand.size:
        reach = jmax[cand] - cand
        for lag in range(1, int(reach.max())):
            keep = reach > lag
            if not np.all(keep):
                cand, reach = cand[keep], reach[keep]
            vals = evaluate(cand, cand + lag)
            m = int(np.argmax(vals))
            if vals[m] > best:
                best, bi, bj = float(vals[m]), int(cand[m]), int(cand[m] + lag)
    return best, bi, bj


def _roots(qa: np.ndarray, qb: np.ndarray, qc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real roots of ``qa x² + qb x + qc = 0`` (the linear root when ``qa = 0``); 0 where none
    (0 is a feasible position, so a missing root only adds a harmless candidate)."""
    with np.errstate(all="ignore"):
        disc = qb * qb - 4.0 * qa * qc
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (qb + np.where(qb >= 0.0, sq, -sq))
        r1 = q / qa
        r2 = qc / q
    bad = disc < 0.0
    r1 = np.where(bad | ~np.isfinite(r1), 0.0, r1)
    r2 = np.where(bad | ~np.isfinite(r2), 0.0, r2)
    return r1, r2


class _Segments:
    """The piecewise-linear ``|a|`` as segments: start time, length, start value, slope, ``V``."""

    def __init__(self, a: np.ndarray, t: np.ndarray, V: np.ndarray) -> None:
        self.t, self.a, self.V = t, a, V
        self.h = np.diff(t)
        self.slope = np.diff(a) / self.h
        self.top = np.maximum(a[:-1], a[1:])
        # a segment whose change is below rounding of the largest value is flat
        self.flat = np.abs(self.slope) * self.h <= 1e-12 * max(float(np.max(a)), 1e-300)

    def value(self, i: np.ndarray, j: np.ndarray, tau1: np.ndarray, tau2: np.ndarray, W: float) -> np.ndarray:
        """``f`` at ``t1 = t_i + tau1``, ``t2 = t_j + tau2`` (positions clamped into their
        segments); 0 where the window is empty or longer than ``W``."""
        t, a, V, h, b = self.t, self.a, self.V, self.h, self.slope
        tau1 = np.clip(tau1, 0.0, h[i])
        tau2 = np.clip(tau2, 0.0, h[j])
        d = (t[j] - t[i]) + tau2 - tau1
        s = (V[j] + tau2 * (a[j] + 0.5 * b[j] * tau2)) - (V[i] + tau1 * (a[i] + 0.5 * b[i] * tau1))
        ok = (d > 0.0) & (d <= W * (1.0 + _WINDOW_RTOL)) & (s > 0.0)
        with np.errstate(all="ignore"):
            f = np.where(ok, np.maximum(s, 0.0) ** 2.5 / np.where(ok, d, 1.0) ** 1.5, 0.0)
        return f

    def beats(self, i: np.ndarray, j: np.ndarray, W: float, best: float) -> np.ndarray:
        """Whether the upper bound of ``f`` over the pair (``t1`` in segment ``i``, ``t2`` in
        ``j >= i``) exceeds ``best``: ``S`` is bounded by the largest sample of each end segment
        over the part of it inside the window, and ``f`` is quasi-convex along each end's
        segment, so the bound is the largest of four corner values ``S^2.5/D^1.5``, compared as
        ``S^5 > best^2 D^3`` (no powers)."""
        t, V, h, top = self.t, self.V, self.h, self.top
        thr = best * (1.0 + 1e-12)
        thr2 = thr * thr
        if np.all(j == i):
            return top[i] ** 2.5 * np.minimum(h[i], W) > thr
        nxt = i + 1
        s_core = V[j] - V[nxt]
        d_core = t[j] - t[nxt]
        hi, hj = h[i], h[j]
        si, sj = hi * top[i], hj * top[j]
        out = np.zeros(i.size, dtype=bool)
        for ss, dd in ((s_core, d_core), (s_core + si, d_core + hi), (s_core + sj, d_core + hj), (s_core + si + sj, d_core + hi + hj)):
            ss = np.maximum(ss, 0.0)
            s2 = ss * ss
            out |= (s2 * s2 * ss > thr2 * dd * dd * dd) & (dd > 0.0)
        return out

    def best_in(self, i: np.ndarray, j: np.ndarray, W: float) -> tuple[float, float, float]:
        """The exact maximum of ``f`` over the pairs ``(i, j)``: ``(value, t1, t2)``."""
        t, a, V, h, b = self.t, self.a, self.V, self.h, self.slope
        ai, aj, bi, bj = a[i], a[j], b[i], b[j]
        cands: list[tuple[np.ndarray, np.ndarray]] = []
        zero = np.zeros(i.size)
        # t1 at a knot of segment i, t2 stationary in segment j (or on D = W, or at a knot)
        for tau1 in (zero, h[i]):
            d0 = t[j] - (t[i] + tau1)
            s0 = V[j] - (V[i] + tau1 * (ai + 0.5 * bi * tau1))
            r1, r2 = _roots(0.7 * bj, 0.4 * aj + bj * d0, aj * d0 - 0.6 * s0)
            for tau2 in (r1, r2, W - d0, zero, h[j]):
                cands.append((tau1, tau2))
        # t2 at a knot of segment j, t1 stationary in segment i (or on D = W)
        for tau2 in (zero, h[j]):
            d0 = (t[j] + tau2) - t[i]
            s0 = (V[j] + tau2 * (aj + 0.5 * bj * tau2)) - V[i]
            r1, r2 = _roots(-0.7 * bi, bi * d0 - 0.4 * ai, ai * d0 - 0.6 * s0)
            for tau1 in (r1, r2, d0 - W):
                cands.append((tau1, tau2))
        with np.errstate(all="ignore"):
            # both ends inside sloped segments on a level a(t1) = a(t2) = c
            sloped = ~self.flat[i] & ~self.flat[j]
            inv_i = np.where(sloped, 1.0 / np.where(sloped, bi, 1.0), 0.0)
            inv_j = np.where(sloped, 1.0 / np.where(sloped, bj, 1.0), 0.0)
            p = inv_j - inv_i
            q = ai * inv_i - aj * inv_j
            r = 0.5 * (ai * ai * inv_i - aj * aj * inv_j)
            big_d = t[j] - t[i]
            r1, r2 = _roots(1.75 * p, 2.5 * (big_d + q), -1.5 * (V[j] - V[i] + r))
            c_w = np.where(p != 0.0, (W - big_d - q) / np.where(p != 0.0, p, 1.0), 0.0)
            for c in (r1, r2, c_w):
                cands.append((np.where(sloped, (c - ai) * inv_i, 0.0), np.where(sloped, (c - aj) * inv_j, 0.0)))
            # t1 in a flat segment (level ai), t2 where a = ai in a sloped segment j
            fs = self.flat[i] & ~self.flat[j]
            tau2 = np.where(fs, (ai - aj) / np.where(fs, bj, 1.0), 0.0)
            d0 = t[j] + tau2 - t[i]
            s0 = V[j] + tau2 * (aj + 0.5 * bj * tau2) - V[i]
            tau1 = np.where(fs & (ai > 0.0), (ai * d0 - 0.6 * s0) / np.where(ai > 0.0, 0.4 * ai, 1.0), 0.0)
            cands.append((np.where(fs, tau1, 0.0), tau2))
            cands.append((np.where(fs, d0 - W, 0.0), tau2))
            # t2 in a flat segment (level aj), t1 where a = aj in a sloped segment i
            sf = ~self.flat[i] & self.flat[j]
            tau1 = np.where(sf, (aj - ai) / np.where(sf, bi, 1.0), 0.0)
            d0 = t[j] - t[i] - tau1
            s0 = V[j] - (V[i] + tau1 * (ai + 0.5 * bi * tau1))
            tau2 = np.where(sf & (aj > 0.0), (0.6 * s0 - aj * d0) / np.where(aj > 0.0, 0.4 * aj, 1.0), 0.0)
            cands.append((tau1, np.where(sf, tau2, 0.0)))
            cands.append((tau1, np.where(sf, W - d0, 0.0)))
        best, t1, t2 = 0.0, 0.0, 0.0
        for tau1, tau2 in cands:
            tau1 = np.nan_to_num(tau1, nan=0.0, posinf=0.0, neginf=0.0)
            tau2 = np.nan_to_num(tau2, nan=0.0, posinf=0.0, neginf=0.0)
            v = self.value(i, j, tau1, tau2, W)
            m = int(np.argmax(v))
            if v[m] > best:
                best = float(v[m])
                t1 = float(t[i[m]] + np.clip(tau1[m], 0.0, h[i[m]]))
                t2 = float(t[j[m]] + np.clip(tau2[m], 0.0, h[j[m]]))
        return best, t1, t2


#: Cells per block of the vectorised pair screening in :func:`_continuous` (memory bound).
_BLOCK = 200_000


def _continuous(a: np.ndarray, t: np.ndarray, V: np.ndarray, W: float, best: float, t1: float, t2: float) -> tuple[float, float, float]:
    """The supremum over the piecewise-linear signal, starting from the best value ``best`` found
    at ``(t1, t2)`` (module notes).

    Pairs of segments ``(i, j)`` (``t1`` in ``i``, ``t2`` in ``j``) are screened in three rigorous
    steps, each only on what the previous one kept: per start segment ``S_W·a_max^1.5``; per pair
    ``S_hi^2.5/D_lo^1.5`` (``S_hi = V(t_{j+1}) − V(t_i)``, ``D_lo = t_j − t_{i+1}``, pairs at least
    two segments apart); per pair the four-corner bound of :meth:`_Segments.beats`. The pairs left
    are solved exactly (:meth:`_Segments.best_in`).
    """
    seg = _Segments(a, t, V)
    nseg = t.size - 1
    thr = best * (1.0 + 1e-12)
    reach = W * (1.0 + _WINDOW_RTOL)
    first = np.arange(nseg)
    last = np.minimum(np.searchsorted(t, t[1:] + reach, side="right"), nseg)  # a knot at or after t_{i+1} + W
    coarse = (V[last] - V[first]) * _range_max(a, first, last) ** 1.5
    starts = first[coarse > thr]
    if not starts.size:
        return best, t1, t2
    # the last segment j with t_j - t_{i+1} <= W
    jmax = np.minimum(np.searchsorted(t, t[starts + 1] + reach, side="right") - 1, nseg - 1)
    cells_i = [starts, starts[starts + 1 <= jmax]]
    cells_j = [starts, cells_i[1] + 1]
    thr2 = thr * thr
    span = jmax - starts
    rows = max(1, _BLOCK // max(1, int(span.max())))
    for k in range(0, starts.size, rows):
        i = starts[k:k + rows]
        n_lag = int(span[k:k + rows].max())
        if n_lag < 2:
            continue
        jj = i[:, None] + np.arange(2, n_lag + 1)[None, :]
        ok = jj <= jmax[k:k + rows, None]
        jc = np.minimum(jj, nseg - 1)
        s_hi = V[jc + 1] - V[i, None]
        d_lo = t[jc] - t[i + 1, None]
        s2 = s_hi * s_hi
        ok &= s2 * s2 * s_hi > thr2 * d_lo * d_lo * d_lo
        r, c = np.nonzero(ok)
        cells_i.append(i[r])
        cells_j.append(jj[r, c])
    ci = np.concatenate(cells_i)
    cj = np.concatenate(cells_j)
    for same in (True, False):  # beats() takes one kind at a time
        sel = (ci == cj) if same else (ci != cj)
        bi, bj = ci[sel], cj[sel]
        for k in range(0, bi.size, _BLOCK):
            i, j = bi[k:k + _BLOCK], bj[k:k + _BLOCK]
            live = seg.beats(i, j, W, best)
            if live.any():
                v, c1, c2 = seg.best_in(i[live], j[live], W)
                if v > best:
                    best, t1, t2 = v, c1, c2
    return best, t1, t2


def hic(acceleration_g: Any, time: Any, window: float = 0.036) -> HicResult:
    """HIC over windows up to ``window`` [s]: the supremum over all ``t1 < t2`` of the signal
    taken as linear between samples (module notes).

    Parameters
    ----------
    acceleration_g : array
        Head acceleration [g] (its magnitude is used), at least 2 samples, linear
        between samples.
    time : array
        Times [s], strictly increasing (uniform or not), same length.
    window : float
        Maximum window ``W`` [s], > 0: 0.015 (HIC15) or 0.036 (HIC36). Any length is allowed,
        also one shorter than the sample step.

    Returns
    -------
    HicResult
        ``t1``, ``t2`` anywhere in the record, not only at samples.

    References
    ----------
    49 CFR 571.208 (FMVSS 208) S6.2.
    """
    raw = series("HIC: head acceleration [g]", acceleration_g, min_samples=2)
    t0 = time_column(time, raw.size, "HIC")
    W = finite("HIC window [s]", window, minimum=0.0, strict=True)
    t, a = _magnitude_knots(raw, t0)
    # Cumulative integral of the piecewise-linear signal [g s].
    V = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    best, bi, bj = _sample_pairs(a, t, V, W)
    value, t1, t2 = _continuous(a, t, V, W, best, float(t[bi]), float(t[bj]))
    if value <= 0.0:
        return HicResult(0.0, float(t0[0]), float(t0[0]), W)
    return HicResult(value, t1, t2, W)


def hic15(acceleration_g: Any, time: Any) -> HicResult:
    """HIC with ``W = 15 ms`` (limit 700, FMVSS 208)."""
    return hic(acceleration_g, time, 0.015)


def hic36(acceleration_g: Any, time: Any) -> HicResult:
    """HIC with ``W = 36 ms`` (limit 1000, FMVSS 208)."""
    return hic(acceleration_g, time, 0.036)
