"""ISO/TS 18571:2014 objective rating of a computed curve against a reference curve.

Source: ISO/TS 18571:2014, *Road vehicles — Objective rating metric for non-ambiguous
signals*, clause 6 (6.1 overall ISO rating, 6.2 corridor score, 6.3 phase, magnitude and
slope scores). The parameter values below are the standard's defaults. The text of the
standard was not available while this module was written. The formulas come from its
published structure and generally known content, checked against a public open-source
implementation that was read, not copied. Where a detail is uncertain it is marked
**interpretation** below. No third-party code is used.

Notation: ``T`` is the reference ("test") curve, ``C`` the computed ("CAE") curve, both
with ``N`` samples on one uniform grid of step ``dt``. ``T_norm = max |T|`` over the
whole reference.

Corridor score ``Z`` (on the unshifted curves)
    Inner and outer corridor half-widths ``d_i = a0 * T_norm``, ``d_o = b0 * T_norm``
    (``a0 = 0.05``, ``b0 = 0.5``). For each sample, with ``d = |C - T|``::

        z = 1                                    if d <= d_i
        z = ((d_o - d) / (d_o - d_i)) ** kz      if d_i < d < d_o       (kz = 2)
        z = 0                                    if d >= d_o

    and ``Z`` is the mean of ``z`` over all ``N`` samples. ``z`` is continuous, so which
    side of a boundary counts as "inside" makes no difference.

Phase score ``E_P``
    For each integer shift ``n`` with ``|n| <= floor(eps_P * N)`` (``eps_P = 0.2``: at
    least 80 % of the samples must overlap), the overlapping parts are::

        n >= 0:  T_s = T[0 : N-n],   C_s = C[n : N]     (C delayed by n samples)
        n <  0:  T_s = T[|n| : N],   C_s = C[0 : N-|n|] (C early by |n| samples)

    and ``rho(n)`` is the Pearson correlation coefficient of ``T_s`` and ``C_s``. The
    shift ``n_d`` is the ``n`` with the largest ``rho``. With ``K = eps_P * N``::

        E_P = ((K - |n_d|) / K) ** kP   if |n_d| < K,   else 0          (kP = 1)

    so ``E_P = 1`` for no shift. ``Rating.shift_s = n_d * dt`` is positive when the
    computed curve lags the reference.
    **Interpretation** (the standard does not cover these corner cases as far as is known
    here): a shift where either overlapping part is constant has no defined correlation
    and is skipped. If every shift is skipped (for example both curves are constant),
    ``n_d = 0``. Ties within ``1e-12`` go to the smaller ``|n|``, then to ``n > 0``.

Magnitude score ``E_M`` (on the shifted curves ``T_s``, ``C_s``, ``M`` samples)
    Dynamic time warping (DTW) aligns ``C_s`` with ``T_s``. The local cost is
    ``(C_s[i] - T_s[j])**2``. Each step goes from ``(i-1, j)``, ``(i, j-1)`` or
    ``(i-1, j-1)``, all with weight 1. The path runs from ``(0, 0)`` to ``(M-1, M-1)``
    and minimises the summed cost. The warped curves are ``C_w = C_s[path_i]`` and
    ``T_w = T_s[path_j]``. Then::

        eps_mag = sum |C_w - T_w| / sum |T_w|                            (L1 norms)
        E_M = (clip((eps_M - eps_mag) / eps_M, 0, 1)) ** kM      (eps_M = 0.5, kM = 1)

    **Interpretation**: the standard's norm is read as L1 (sum of absolute values). The
    path is held in a Sakoe–Chiba band ``|i - j| <= ceil(dtw_window * M)`` with
    ``dtw_window = 0.1``. Among equal-cost predecessors the diagonal is preferred, then
    ``(i-1, j)``, then ``(i, j-1)``. For piecewise-constant curves such as a scaled
    rectangular pulse, the diagonal is optimal and ``eps_mag`` is the pointwise relative
    difference (0.2 for a factor of 1.2). For smooth curves, DTW can align a scaled
    curve's flanks with higher points of the reference, so ``eps_mag`` can be smaller
    than the pointwise relative difference (about 0.055 for a half-sine times 1.2). That
    is how the metric works.

Slope score ``E_S`` (on the shifted curves)
    ``C'``, ``T'`` are the derivatives of ``C_s``, ``T_s``: central differences inside,
    one-sided differences at the two ends (``numpy.gradient`` with spacing ``dt``). Each
    is then smoothed by a centred moving average over ``slope_window = 9`` samples. Near
    the ends the window is cut down symmetrically to 1, 3, 5, 7 samples, so the first and
    last values are left as they are. Then::

        eps_slope = sum |C' - T'| / sum |T'|
        E_S = (clip((eps_S - eps_slope) / eps_S, 0, 1)) ** kS    (eps_S = 2.0, kS = 1)

    **Interpretation**: the choice of central differences and the symmetric end windows.
    When ``sum |T'| == 0`` (a constant reference part), ``eps_slope = 0`` if
    ``sum |C'|`` is also 0, else ``inf`` (score 0). The same rule covers
    ``sum |T_w| == 0`` in the magnitude error.

Overall rating and grade
    ``R = wZ*Z + wP*E_P + wM*E_M + wS*E_S`` with weights ``(0.4, 0.2, 0.2, 0.2)``. The
    grade (:func:`grade`) is ``excellent`` for ``R > 0.94``, ``good`` for
    ``0.80 < R <= 0.94``, ``fair`` for ``0.58 < R <= 0.80`` and ``poor`` for
    ``R <= 0.58``.

Sampling: the reference fixes the grid. Its time column must be uniform to within
0.1 % of the mean step. The computed curve either has the same length as the reference
(the same grid is assumed) or comes with its own ``computed_time``. In that case it is
linearly interpolated onto the reference grid, which its time range must cover (no
extrapolation). The standard's data requirements prescribe a sampling rate and an
evaluation interval. This module rates the grid it is given. The DTW band and the slope
window are counted in samples, so for strict conformance resample to the standard's rate
and trim to the evaluation interval first.

Cost: the phase search is ``O(N * eps_P * N)``. DTW is ``O(M * dtw_window * M)`` time
and ``M * (2 ceil(dtw_window M) + 1)`` bytes of back-pointers, vectorised along
anti-diagonals. A few thousand samples take well under a second.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Sequence

import numpy as np

from sbhm._checks import finite, series
from sbhm.errors import InputError

__all__ = [
    "GRADE_BANDS",
    "ISO18571_WEIGHTS",
    "MIN_SAMPLES",
    "Rating",
    "grade",
    "rate",
]

#: Fewest samples a curve may have. The 9-point slope window and a phase search over
#: ``floor(0.2 N) >= 4`` shifts both need this many.
MIN_SAMPLES = 20

#: Corridor half-widths as fractions of ``max |reference|`` (ISO/TS 18571 6.2).
A0 = 0.05
B0 = 0.5
#: Exponents of the corridor, phase, magnitude and slope scores.
KZ = 2.0
KP = 1.0
KM = 1.0
KS = 1.0
#: Largest allowed time shift as a fraction of the record (at least 80 % overlap).
MAX_SHIFT = 0.2
#: Largest allowed magnitude and slope errors (a score of 0 at or beyond them).
MAX_MAGNITUDE_ERROR = 0.5
MAX_SLOPE_ERROR = 2.0
#: Weights of corridor, phase, magnitude and slope in the overall rating.
ISO18571_WEIGHTS = (0.4, 0.2, 0.2, 0.2)
#: DTW Sakoe–Chiba band half-width as a fraction of the compared length (interpretation).
DTW_WINDOW = 0.1
#: Moving-average length of the slope smoothing [samples].
SLOPE_WINDOW = 9

#: Grade bands, best first: ``(grade, lower bound)``; the grade applies for ``R > bound``.
GRADE_BANDS = (("excellent", 0.94), ("good", 0.8), ("fair", 0.58))

_UNIFORM_RTOL = 1e-3
_TIE_TOL = 1e-12
_CONST_RTOL = 1e-12


@dataclass(frozen=True)
class Rating:
    """ISO/TS 18571 rating of one computed curve against one reference curve.

    Attributes
    ----------
    corridor, phase, magnitude, slope : float
        The scores ``Z``, ``E_P``, ``E_M``, ``E_S``, each in ``[0, 1]``.
    overall : float
        The weighted rating ``R`` in ``[0, 1]``.
    grade : str
        ``"excellent"``, ``"good"``, ``"fair"`` or ``"poor"`` (see :func:`grade`).
    shift_s : float
        The time shift ``n_d * dt`` [s] that maximises the cross-correlation. It is
        positive when the computed curve lags (comes later than) the reference.
    shift_samples : int
        The same shift in samples, ``n_d``.
    correlation : float
        The Pearson cross-correlation at that shift (``nan`` when no shift had a
        defined correlation).
    magnitude_error : float
        ``eps_mag``, the DTW-based relative magnitude error.
    slope_error : float
        ``eps_slope``, the relative slope error.
    """

    corridor: float
    phase: float
    magnitude: float
    slope: float
    overall: float
    grade: str
    shift_s: float
    shift_samples: int = 0
    correlation: float = float("nan")
    magnitude_error: float = 0.0
    slope_error: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON dictionary of every field. Non-finite floats become ``None``."""
        out: dict[str, Any] = {}
        for key, value in asdict(self).items():
            if isinstance(value, float) and not math.isfinite(value):
                value = None
            out[key] = value
        return out


# --------------------------------------------------------------------------- public API


def grade(overall: float) -> str:
    """Grade of an overall ISO/TS 18571 rating ``R``.

    The grade is ``"excellent"`` for ``R > 0.94``, ``"good"`` for ``0.8 < R <= 0.94``,
    ``"fair"`` for ``0.58 < R <= 0.8`` and ``"poor"`` for ``R <= 0.58``. A value exactly
    on a bound gets the lower grade.
    """
    r = finite("overall rating R", overall)
    if not 0.0 <= r <= 1.0:
        raise InputError(f"overall rating R must be in [0, 1], got {r:g}")
    for name, bound in GRADE_BANDS:
        if r > bound:
            return name
    return "poor"


def rate(
    reference: Any,
    computed: Any,
    time: Any,
    *,
    computed_time: Any | None = None,
    a0: float = A0,
    b0: float = B0,
    kz: float = KZ,
    kp: float = KP,
    km: float = KM,
    ks: float = KS,
    max_shift: float = MAX_SHIFT,
    max_magnitude_error: float = MAX_MAGNITUDE_ERROR,
    max_slope_error: float = MAX_SLOPE_ERROR,
    weights: Sequence[float] = ISO18571_WEIGHTS,
    dtw_window: float = DTW_WINDOW,
    slope_window: int = SLOPE_WINDOW,
) -> Rating:
    """Rate ``computed`` against ``reference`` with the ISO/TS 18571 metric.

    Parameters
    ----------
    reference : array
        Reference curve (test, or full-size dummy run), one value per entry of ``time``.
        It must not be identically zero.
    computed : array
        Computed curve in the same unit. It has the same length as ``reference`` (same
        grid), or the length of ``computed_time`` when that is given.
    time : array
        Reference time grid [s], uniform (to 0.1 %) and strictly increasing, at least
        :data:`MIN_SAMPLES` samples.
    computed_time : array, optional
        Time grid [s] of ``computed`` when it differs from ``time``. It must be strictly
        increasing and span ``time``. ``computed`` is linearly interpolated onto ``time``.
    a0, b0 : float
        Inner and outer corridor half-widths as fractions of ``max |reference|``,
        ``0 <= a0 < b0``.
    kz, kp, km, ks : float
        Exponents of the corridor, phase, magnitude and slope scores (> 0).
    max_shift : float
        Largest time shift as a fraction of the record, in ``(0, 1)``.
    max_magnitude_error, max_slope_error : float
        Errors at which the magnitude and slope scores reach 0 (> 0).
    weights : 4 floats
        Weights of corridor, phase, magnitude and slope, each >= 0, summing to 1.
    dtw_window : float
        DTW band half-width as a fraction of the compared length, in ``(0, 1]``.
    slope_window : int
        Odd moving-average length [samples] for the slope smoothing, >= 1.

    Returns
    -------
    Rating
        The four scores, the overall rating and grade, and the shift. The module
        docstring gives the exact definitions.

    Raises
    ------
    InputError
        On bad curves, time grids or parameters; the message names the field.
    """
    params = _check_params(a0, b0, kz, kp, km, ks, max_shift, max_magnitude_error, max_slope_error,
                           weights, dtw_window, slope_window)
    ref, comp, dt = _check_curves(reference, computed, time, computed_time)

    corridor = _corridor_score(ref, comp, params["a0"], params["b0"], params["kz"])

    n_shift, rho = _best_shift(ref, comp, params["max_shift"])
    limit = params["max_shift"] * ref.size
    phase = _power_score((limit - abs(n_shift)) / limit, params["kp"])

    t_s, c_s = _shifted(ref, comp, n_shift)

    i_path, j_path = _dtw_path(c_s, t_s, params["dtw_window"])
    c_w = c_s[i_path]
    t_w = t_s[j_path]
    magnitude_error = _relative_l1(c_w - t_w, t_w)
    magnitude = _power_score(
        (params["max_magnitude_error"] - magnitude_error) / params["max_magnitude_error"], params["km"]
    )

    dc = _smooth(np.gradient(c_s, dt), params["slope_window"])
    dtr = _smooth(np.gradient(t_s, dt), params["slope_window"])
    slope_error = _relative_l1(dc - dtr, dtr)
    slope = _power_score((params["max_slope_error"] - slope_error) / params["max_slope_error"], params["ks"])

    wz, wp, wm, ws = params["weights"]
    overall = min(1.0, max(0.0, wz * corridor + wp * phase + wm * magnitude + ws * slope))

    return Rating(
        corridor=corridor,
        phase=phase,
        magnitude=magnitude,
        slope=slope,
        overall=overall,
        grade=grade(overall),
        shift_s=n_shift * dt,
        shift_samples=int(n_shift),
        correlation=rho,
        magnitude_error=magnitude_error,
        slope_error=slope_error,
    )


# --------------------------------------------------------------------------- validation


def _check_params(a0, b0, kz, kp, km, ks, max_shift, max_magnitude_error, max_slope_error,
                  weights, dtw_window, slope_window) -> dict[str, Any]:
    p: dict[str, Any] = {}
    p["a0"] = finite("inner corridor width a0", a0, minimum=0.0)
    p["b0"] = finite("outer corridor width b0", b0, minimum=0.0, strict=True)
    if not p["a0"] < p["b0"]:
        raise InputError(
            f"inner corridor width a0 must be smaller than the outer width b0 = {p['b0']:g}, got {p['a0']:g}"
        )
    for key, value, label in (
        ("kz", kz, "corridor exponent kz"),
        ("kp", kp, "phase exponent kp"),
        ("km", km, "magnitude exponent km"),
        ("ks", ks, "slope exponent ks"),
        ("max_magnitude_error", max_magnitude_error, "maximum magnitude error"),
        ("max_slope_error", max_slope_error, "maximum slope error"),
    ):
        p[key] = finite(label, value, minimum=0.0, strict=True)
    p["max_shift"] = finite("maximum time shift fraction", max_shift, minimum=0.0, strict=True)
    if not p["max_shift"] < 1.0:
        raise InputError(f"maximum time shift fraction must be in (0, 1), got {p['max_shift']:g}")
    p["dtw_window"] = finite("DTW window fraction", dtw_window, minimum=0.0, strict=True)
    if not p["dtw_window"] <= 1.0:
        raise InputError(f"DTW window fraction must be in (0, 1], got {p['dtw_window']:g}")
    if isinstance(slope_window, bool) or not isinstance(slope_window, (int, np.integer)):
        raise InputError(f"slope window must be an odd whole number of samples >= 1, got {slope_window!r}")
    if slope_window < 1 or slope_window % 2 == 0:
        raise InputError(f"slope window must be an odd whole number of samples >= 1, got {slope_window}")
    p["slope_window"] = int(slope_window)
    try:
        w = [float(x) for x in weights]
    except (TypeError, ValueError):
        raise InputError("weights must be four numbers (corridor, phase, magnitude, slope)") from None
    if len(w) != 4:
        raise InputError(f"weights must be four numbers (corridor, phase, magnitude, slope), got {len(w)}")
    if not all(math.isfinite(x) and x >= 0.0 for x in w):
        raise InputError(f"weights must be finite and >= 0, got {tuple(w)}")
    if abs(sum(w) - 1.0) > 1e-9:
        raise InputError(f"weights must sum to 1, got {sum(w):g}")
    p["weights"] = tuple(w)
    return p


def _check_curves(reference: Any, computed: Any, time: Any, computed_time: Any) -> tuple[np.ndarray, np.ndarray, float]:
    ref = series("reference curve", reference, min_samples=MIN_SAMPLES)
    t = series("time [s]", time, min_samples=1)
    if t.size != ref.size:
        raise InputError(f"time [s] has {t.size} values but the reference curve has {ref.size}")
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        raise InputError("time [s] must be strictly increasing")
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if np.max(np.abs(steps - dt)) > _UNIFORM_RTOL * dt:
        raise InputError(
            f"time [s] must be uniformly sampled (every step within 0.1 % of the mean step {dt:g} s); "
            "resample the reference first"
        )
    if not np.any(ref != 0.0):
        raise InputError("reference curve must not be identically zero (its peak sets the corridor widths)")

    if computed_time is None:
        comp = series("computed curve", computed, min_samples=1)
        if comp.size != ref.size:
            raise InputError(
                f"computed curve has {comp.size} samples but the reference has {ref.size}; "
                "give computed_time to resample it onto the reference grid"
            )
        return ref, comp, dt

    ct = series("computed_time [s]", computed_time, min_samples=2)
    comp_raw = series("computed curve", computed, min_samples=2)
    if comp_raw.size != ct.size:
        raise InputError(f"computed curve has {comp_raw.size} samples but computed_time has {ct.size}")
    if np.any(np.diff(ct) <= 0.0):
        raise InputError("computed_time [s] must be strictly increasing")
    slack = 1e-9 * max(abs(t[0]), abs(t[-1]), t[-1] - t[0])
    if ct[0] > t[0] + slack or ct[-1] < t[-1] - slack:
        raise InputError(
            f"computed_time [s] must cover the reference time range [{t[0]:g}, {t[-1]:g}] s, "
            f"got [{ct[0]:g}, {ct[-1]:g}] s"
        )
    return ref, np.interp(t, ct, comp_raw), dt


# --------------------------------------------------------------------------- the scores


def _power_score(base: float, exponent: float) -> float:
    """``clip(base, 0, 1) ** exponent``; a non-finite or negative base scores 0."""
    if not base > 0.0:  # also catches nan
        return 0.0
    return float(min(base, 1.0) ** exponent)


def _corridor_score(ref: np.ndarray, comp: np.ndarray, a0: float, b0: float, kz: float) -> float:
    t_norm = float(np.max(np.abs(ref)))
    inner = a0 * t_norm
    outer = b0 * t_norm
    d = np.abs(comp - ref)
    # The clip at 1 gives d <= inner a score of 1; the clip at 0 gives d >= outer 0.
    z = np.clip((outer - d) / (outer - inner), 0.0, 1.0) ** kz
    return float(np.mean(z))


def _shifted(ref: np.ndarray, comp: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping parts ``(T_s, C_s)`` for shift ``n`` (``n > 0``: computed lags)."""
    size = ref.size
    if n >= 0:
        return ref[: size - n], comp[n:]
    m = -n
    return ref[m:], comp[: size - m]


def _best_shift(ref: np.ndarray, comp: np.ndarray, max_shift: float) -> tuple[int, float]:
    """Shift ``n_d`` maximising the Pearson cross-correlation, and that correlation."""
    n_max = int(math.floor(max_shift * ref.size))
    ref_scale = float(np.max(np.abs(ref)))
    comp_scale = float(np.max(np.abs(comp)))
    best_n, best_rho = 0, -math.inf
    order = [0]
    for k in range(1, n_max + 1):
        order.extend((k, -k))
    for n in order:
        t_s, c_s = _shifted(ref, comp, n)
        if np.ptp(t_s) <= _CONST_RTOL * ref_scale or np.ptp(c_s) <= _CONST_RTOL * comp_scale:
            continue  # constant part: no defined correlation
        tc = t_s - t_s.mean()
        cc = c_s - c_s.mean()
        denom = math.sqrt(float(np.dot(tc, tc)) * float(np.dot(cc, cc)))
        if denom <= 0.0:
            continue
        rho = min(1.0, max(-1.0, float(np.dot(tc, cc)) / denom))
        if rho > best_rho + _TIE_TOL:
            best_n, best_rho = n, rho
    if best_rho == -math.inf:
        return 0, float("nan")
    return best_n, best_rho


def _dtw_path(x: np.ndarray, y: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """DTW alignment of equal-length ``x`` (rows ``i``) and ``y`` (columns ``j``).

    Local cost ``(x[i] - y[j])**2``. The steps are (i-1, j), (i, j-1) and (i-1, j-1)
    with unit weights, in the band ``|i - j| <= ceil(window * M)``. Returns the index
    arrays ``(i_path, j_path)`` from ``(0, 0)`` to ``(M-1, M-1)``.

    The accumulated cost is computed one anti-diagonal ``d = i + j`` at a time. A cell
    on ``d`` depends only on ``d - 1`` (up, left) and ``d - 2`` (diagonal), so each
    anti-diagonal is one vectorised step. Arrays indexed by ``i + 1`` hold the last two
    anti-diagonals; index 0 stands for ``i = -1`` and is always ``inf``. The
    back-pointers are int8 in band layout ``[i, j - i + w]``: 0 diagonal, 1 up
    ``(i-1, j)``, 2 left ``(i, j-1)``.
    """
    m = int(x.size)
    if m == 1:
        return np.zeros(1, dtype=int), np.zeros(1, dtype=int)
    w = max(1, int(math.ceil(window * m)))
    w = min(w, m - 1)
    inf = math.inf
    prev2 = np.full(m + 1, inf)  # anti-diagonal d-2, indexed by i+1
    prev1 = np.full(m + 1, inf)  # anti-diagonal d-1
    spare = np.full(m + 1, inf)  # recycled buffer for anti-diagonal d
    filled2 = filled1 = (0, 0)  # index ranges [a, b) written in prev2, prev1
    back = np.zeros((m, 2 * w + 1), dtype=np.int8)
    for d in range(2 * m - 1):
        lo = max(0, d - (m - 1), (d - w + 1) // 2)
        hi = min(m - 1, d, (d + w) // 2)
        cur = spare
        i = np.arange(lo, hi + 1)
        j = d - i
        cost = (x[i] - y[j]) ** 2
        if d == 0:
            cur[1] = cost[0]
        else:
            cand = np.vstack((prev2[i], prev1[i], prev1[i + 1]))  # diag (i-1,j-1), up (i-1,j), left (i,j-1)
            choice = np.argmin(cand, axis=0)
            cur[i + 1] = cost + cand[choice, np.arange(i.size)]
            back[i, j - i + w] = choice
        spare = prev2
        spare[filled2[0]:filled2[1]] = inf
        prev2, prev1 = prev1, cur
        filled2, filled1 = filled1, (lo + 1, hi + 2)
    ip, jp = m - 1, m - 1
    path_i = [ip]
    path_j = [jp]
    while ip > 0 or jp > 0:
        step = back[ip, jp - ip + w]
        if step == 0:
            ip, jp = ip - 1, jp - 1
        elif step == 1:
            ip -= 1
        else:
            jp -= 1
        path_i.append(ip)
        path_j.append(jp)
    return np.asarray(path_i[::-1]), np.asarray(path_j[::-1])


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over ``window`` samples, cut down symmetrically at the ends."""
    size = values.size
    half = window // 2
    csum = np.concatenate(([0.0], np.cumsum(values)))
    idx = np.arange(size)
    h = np.minimum(half, np.minimum(idx, size - 1 - idx))
    return (csum[idx + h + 1] - csum[idx - h]) / (2 * h + 1)


def _relative_l1(diff: np.ndarray, ref: np.ndarray) -> float:
    """``sum |diff| / sum |ref|``; ``0/0 = 0`` and ``x/0 = inf``."""
    num = float(np.sum(np.abs(diff)))
    den = float(np.sum(np.abs(ref)))
    if den == 0.0:
        return 0.0 if num == 0.0 else math.inf
    return num / den
