"""Many runs of one structure in parallel (numba ``prange``), peaks only."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from sbhm.solvers.kernel.adaptive import run_adaptive
from sbhm.solvers.kernel.fixed import run_euler, run_rk4


@njit(cache=True, parallel=True, error_model="numpy")
def run_fixed_batch(
    method, dt, n_settle, n_window, minv, ei, ep, tx, ty, S,
    exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, u_init, v_init, p_init,
):
    """:func:`run_euler` (``method == 0``) or :func:`run_rk4` (``1``), peaks only, over
    runs stacked along the first axis of every per-run array, in parallel. ``ei`` and
    ``S`` are shared (same structure).

    Returns ``(status[R], fail_step[R], fail_where[R], rhs_evals[R], peaks[R, 5, C],
    drange[R, 2, E])``.
    """
    runs = minv.shape[0]
    nc = ei.shape[0] + S.shape[0]
    status = np.zeros(runs, dtype=np.int64)
    fail_step = np.zeros(runs, dtype=np.int64)
    fail_where = np.zeros(runs, dtype=np.int64)
    evals = np.zeros(runs, dtype=np.int64)
    peaks = np.zeros((runs, 5, nc))
    drange = np.zeros((runs, 2, ei.shape[0]))
    for r in prange(runs):
        if method == 0:
            out = run_euler(
                dt, n_settle, n_window, 1, 0, minv[r], ei, ep[r], tx[r], ty[r], S,
                exc_code[r], exc_p[r], ex_t[r], ex_a[r], ex_s[r], ex_v[r], ex_u[r],
                u_init[r], v_init[r], p_init[r],
            )
        else:
            out = run_rk4(
                dt, n_settle, n_window, 1, 0, minv[r], ei, ep[r], tx[r], ty[r], S,
                exc_code[r], exc_p[r], ex_t[r], ex_a[r], ex_s[r], ex_v[r], ex_u[r],
                u_init[r], v_init[r], p_init[r],
            )
        status[r] = out[0]
        fail_step[r] = out[1]
        fail_where[r] = out[2]
        evals[r] = out[3]
        peaks[r] = out[4]
        drange[r] = out[9]
    return status, fail_step, fail_where, evals, peaks, drange


@njit(cache=True, parallel=True, error_model="numpy")
def run_adaptive_batch(
    t_start, t_end, rtol, atol, h_max, h_first, event_tol, breaks, minv, ei, ep, tx, ty, S,
    exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, u_init, v_init, p_init,
):
    """:func:`run_adaptive`, peaks only, over runs stacked along the first axis of every
    per-run array (``breaks`` too: each run's sorted landing times, padded with ``+inf``),
    in parallel; each run takes its own steps. ``ei`` and ``S`` are shared.

    Returns ``(status[R], fail_time[R], fail_where[R], rhs_evals[R], steps[R],
    peaks[R, 5, C], drange[R, 2, E])``.
    """
    runs = minv.shape[0]
    nc = ei.shape[0] + S.shape[0]
    status = np.zeros(runs, dtype=np.int64)
    fail_time = np.zeros(runs)
    fail_where = np.zeros(runs, dtype=np.int64)
    evals = np.zeros(runs, dtype=np.int64)
    steps = np.zeros(runs, dtype=np.int64)
    peaks = np.zeros((runs, 5, nc))
    drange = np.zeros((runs, 2, ei.shape[0]))
    for r in prange(runs):
        out = run_adaptive(
            t_start, t_end, rtol, atol, h_max, h_first, event_tol, 1.0, 0, breaks[r],
            minv[r], ei, ep[r], tx[r], ty[r], S,
            exc_code[r], exc_p[r], ex_t[r], ex_a[r], ex_s[r], ex_v[r], ex_u[r],
            u_init[r], v_init[r], p_init[r],
        )
        status[r] = out[0]
        fail_time[r] = out[1]
        fail_where[r] = out[2]
        evals[r] = out[3]
        steps[r] = out[4]
        peaks[r] = out[5]
        drange[r] = out[10]
    return status, fail_time, fail_where, evals, steps, peaks, drange
