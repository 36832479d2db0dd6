"""Base motion ``(u0, v0, a0)`` of the packed excitations, and the segment search of the
piecewise law (docs/physics.md §5)."""

from __future__ import annotations

import math

from numba import njit

from sbhm.solvers.layout import EXC_HALF_SINE, EXC_PIECEWISE


@njit(cache=True, error_model="numpy")
def base_motion(t, seg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, out):
    """Write base ``(u0, v0, a0)`` at time ``t`` into ``out``.

    For the piecewise law ``seg`` is the segment to use (``-1``: before the first knot,
    base at rest); callers choose it so that a step ending on a knot sees the left limit.
    The piecewise law (upthrow, tables, records: the hot case) is a small function the
    compiler inlines; the trigonometric laws live apart, so that their code does not stop
    the step loops from being optimised (measured: the paper run 2.2x faster).
    """
    if exc_code == EXC_PIECEWISE:
        out[0], out[1], out[2] = piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
    else:
        out[0], out[1], out[2] = analytic_motion(t, seg, exc_code, exc_p)


@njit(cache=True, error_model="numpy")
def piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u):
    """``(u0, v0, a0)`` of the piecewise-linear acceleration law in segment ``seg``."""
    if seg < 0:
        return 0.0, 0.0, 0.0
    tau = t - ex_t[seg]
    a = ex_a[seg]
    s = ex_s[seg]
    return (
        ex_u[seg] + tau * (ex_v[seg] + tau * (0.5 * a + s * tau / 6.0)),
        ex_v[seg] + tau * (a + 0.5 * s * tau),
        a + s * tau,
    )


@njit(cache=True, error_model="numpy")
def analytic_motion(t, seg, exc_code, exc_p):
    """``(u0, v0, a0)`` of the half-sine pulse and of the sine."""
    if exc_code == EXC_HALF_SINE:
        amp = exc_p[0]
        dur = exc_p[1]
        tau = t - exc_p[2]
        if tau <= 0.0:
            return 0.0, 0.0, 0.0
        w = math.pi / dur
        if tau < dur:
            return amp / w * (tau - math.sin(w * tau) / w), amp / w * (1.0 - math.cos(w * tau)), amp * math.sin(w * tau)
        v_end = 2.0 * amp / w
        return amp / w * dur + v_end * (tau - dur), v_end, 0.0
    # sine: a0 = A cos(w t) from t = 0, starting at rest with zero mean displacement drift
    if seg < 0:
        return 0.0, 0.0, 0.0
    amp = exc_p[0]
    w = 2.0 * math.pi * exc_p[1]
    return amp / (w * w) * (1.0 - math.cos(w * t)), amp / w * math.sin(w * t), amp * math.cos(w * t)


@njit(cache=True, inline="always", error_model="numpy")
def segment(t_ref, seg, ex_t, ttol):
    """Advance ``seg`` so that ``ex_t[seg] <= t_ref`` (within ``ttol``) < ``ex_t[seg+1]``."""
    n = ex_t.shape[0]
    while seg + 1 < n and t_ref + ttol >= ex_t[seg + 1]:
        seg += 1
    return seg


@njit(cache=True, inline="always", error_model="numpy")
def stage_segment(t, seg, ex_t, ttol):
    """Segment for a stage time inside a step that started in ``seg``: stay in ``seg``
    up to its end (left limit at a knot that ends the step), move on past it."""
    n = ex_t.shape[0]
    while seg + 1 < n and t > ex_t[seg + 1] + ttol:
        seg += 1
    return seg
