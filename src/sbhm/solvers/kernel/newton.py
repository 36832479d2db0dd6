"""Compiled static equilibrium under gravity by Newton's method (docs/physics.md §4)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from sbhm.solvers.kernel.laws import rhs


@njit(cache=True, error_model="numpy")
def static_newton(u_start, minv, ei, ep, tx, ty, tol, max_iter):
    """Static equilibrium under gravity, base at rest, by Newton's method from ``u_start``.

    The residual is the free nodes' net force ``acc / minv`` [N] from :func:`rhs` at rest
    (``v = 0``, ``t = -1`` so that elements attached after settling are inactive; sets 0);
    the Jacobian is a central difference (step 1e-9 m); each Newton step backtracks until
    the largest residual falls. Returns ``(u, converged)``; converged means every
    residual is at most ``tol`` [N].
    """
    nn = u_start.shape[0]
    nf = nn - 1
    ne = ei.shape[0]
    u = u_start.copy()
    v = np.zeros(nn)
    pset = np.zeros(ne)
    d = np.zeros(ne)
    r_ = np.zeros(ne)
    f = np.zeros(ne)
    acc = np.zeros(nn)
    res = np.zeros(nf)
    J = np.zeros((nf, nf))
    h = 1e-9

    def residual(uu, out):
        rhs(-1.0, uu, v, pset, minv, ei, ep, tx, ty, d, r_, f, acc)
        worst = 0.0
        for i in range(nf):
            out[i] = acc[i + 1] / minv[i + 1]
            if abs(out[i]) > worst:
                worst = abs(out[i])
        return worst

    trial = np.zeros(nn)
    rp = np.zeros(nf)
    rm = np.zeros(nf)
    worst = residual(u, res)
    for _ in range(max_iter):
        if worst <= tol:
            return u, True
        for j in range(nf):
            for i in range(nn):
                trial[i] = u[i]
            trial[j + 1] = u[j + 1] + h
            residual(trial, rp)
            trial[j + 1] = u[j + 1] - h
            residual(trial, rm)
            for i in range(nf):
                J[i, j] = (rp[i] - rm[i]) / (2.0 * h)
        du = np.linalg.solve(J, -res)
        step = 1.0
        while True:
            for i in range(nn):
                trial[i] = u[i]
            for i in range(nf):
                trial[i + 1] += step * du[i]
            new = residual(trial, rp)
            if new < worst or step < 1e-6:
                break
            step *= 0.5
        for i in range(nn):
            u[i] = trial[i]
        worst = residual(u, res)
    return u, worst <= tol


@njit(cache=True, parallel=True, error_model="numpy")
def static_newton_batch(u_start, minv, ei, ep, tx, ty, tol, max_iter):
    """:func:`static_newton` for runs stacked along the first axis (``ei``, ``tx`` shared)."""
    runs = minv.shape[0]
    u = np.zeros_like(u_start)
    ok = np.zeros(runs, dtype=np.bool_)
    for r in prange(runs):
        ur, okr = static_newton(u_start[r], minv[r], ei, ep[r], tx, ty[r], tol[r], max_iter)
        u[r] = ur
        ok[r] = okr
    return u, ok
