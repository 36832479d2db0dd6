"""The fixed-step solvers: forward Euler (the paper's) and classical RK4 (docs/physics.md §6)."""

from __future__ import annotations

import numpy as np
from numba import njit

from sbhm.solvers.kernel.channels import (
    alias_peaks,
    all_finite,
    fill_aliases,
    first_bad,
    own_sections,
    record,
    section_aliases,
    track,
    track_deflection,
)
from sbhm.solvers.kernel.laws import rhs, rhs_inlined, update_sets
from sbhm.solvers.kernel.motion import analytic_motion, piecewise_motion
from sbhm.solvers.layout import EXC_PIECEWISE, KIND, KIND_ABSORBER, STATUS_DIVERGED, STATUS_OK

# Two fixed-step loops with one calling convention:
#     run_euler / run_rk4(dt, n_settle, n_window, stride, n_rec, minv, ei, ep, tx, ty, S,
#                         exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, u_init, v_init, p_init)
# Steps run from window time -n_settle * dt to n_window * dt; peaks are taken at every
# step of the window, samples every `stride` steps (`n_rec` rows, 0 for peaks only).
# Both return (status, fail_step, fail_where, rhs_evals, peaks, rec, u, v, pset); after a
# divergence only the first four are meaningful (the rest hold the failing step's values).
# They are separate entry points, chosen in Python: one compiled function calling both
# took 7 s more to compile than the two together (LLVM optimises the callees again).
#
# The loops are written for the compiler (measured with benchmarks/run.py):
# * Euler inlines ``rhs`` (numba IR ``inline="always"``): a numba call passes every array
#   as a dozen scalars, and that call cost as much as the element loop itself.
# * Nothing inside the Euler loop takes arrays through a helper together with an exit
#   from the loop (the divergence check): numba then kept reference-count updates --
#   atomic instructions -- on every step, which made a step 2 to 6 times slower. The
#   finiteness check is therefore written out where the state is advanced. (RK4 keeps
#   its ``all_finite`` helper and early return: it is not the benchmarked solver.)
# * RK4 keeps ``rhs`` a call: its four copies inlined gained only ~6 % (not the target)
#   for more compile time.
# * Both allocate their working arrays themselves and write the base motion out: the same
#   lines through a helper (a returned tuple of arrays, ``segment`` + ``base_motion``)
#   made the RK4 loop 2-3x slower, again by reference counting.


@njit(cache=True, error_model="numpy")
def any_absorber(ei):
    for e in range(ei.shape[0]):
        if ei[e, KIND] == KIND_ABSORBER:
            return True
    return False


@njit(cache=True, error_model="numpy")
def run_euler(
    dt, n_settle, n_window, stride, n_rec, minv, ei, ep, tx, ty, S,
    exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, u_init, v_init, p_init,
):
    """Forward Euler ``u += dt v``, ``v += dt a(u, v)`` (both from the old state); the
    arguments and the result are described above."""
    nn = u_init.shape[0]
    ne = ei.shape[0]
    ns = S.shape[0]
    u = u_init.copy()
    v = v_init.copy()
    pset = p_init.copy()
    acc = np.zeros(nn)
    delta = np.zeros(ne)
    rate = np.zeros(ne)
    force = np.zeros(ne)
    chan = np.zeros(ne + ns)
    peaks = np.zeros((5, ne + ns))
    drange = np.zeros((2, ne))
    rec = np.zeros((n_rec, 3 * nn + 2 * ne + ns))
    ttol = 1e-6 * dt
    seg = -1
    n_knots = ex_t.shape[0]
    has_absorber = any_absorber(ei)
    alias = section_aliases(S)
    own = own_sections(alias)
    n_total = n_settle + n_window
    status = STATUS_OK
    fail_step = 0
    k = 0
    for k in range(n_total + 1):
        t = (k - n_settle) * dt
        if exc_code == EXC_PIECEWISE:
            while seg + 1 < n_knots and t + ttol >= ex_t[seg + 1]:  # segment, written out
                seg += 1
            u[0], v[0], acc0 = piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
        else:
            if t + ttol >= 0.0:
                seg = 0
            u[0], v[0], acc0 = analytic_motion(t, seg, exc_code, exc_p)
        rhs_inlined(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
        acc[0] = acc0
        # the permanent set of a crush absorber follows the deflection (the law's return
        # map already gave this step's force)
        if has_absorber:
            update_sets(t, u, ei, ep, pset, tx, ty)
        if k >= n_settle:
            w = k - n_settle
            track(t, force, S, own, chan, peaks, w == 0)
            track_deflection(delta, drange)
            if n_rec > 0 and w % stride == 0 and w // stride < n_rec:
                fill_aliases(chan, force, alias)
                record(rec, w // stride, u, v, acc, delta, chan)
        # x * 0.0 is 0 for finite x and NaN otherwise: one sum tests the whole state,
        # the base (node 0, not advanced here) included
        nonfinite = u[0] * 0.0 + v[0] * 0.0 + acc[0] * 0.0
        if k == n_total:
            for i in range(1, nn):
                nonfinite += u[i] * 0.0 + v[i] * 0.0 + acc[i] * 0.0
            if nonfinite != 0.0:
                status = STATUS_DIVERGED
            break
        for i in range(1, nn):
            nonfinite += u[i] * 0.0 + v[i] * 0.0 + acc[i] * 0.0
            u[i] += dt * v[i]
            v[i] += dt * acc[i]
        if nonfinite != 0.0:
            status = STATUS_DIVERGED
            break
    fail_where = 0
    if status == STATUS_DIVERGED:
        # step k's forces and accelerations are intact; u and v have been advanced, and a
        # non-finite u or v stays so (inf and NaN persist under + and *), so this names
        # the element or node of step k -- unless a finite u or v overflowed in the
        # update, when a lower-numbered node can be named (the step is exact either way)
        fail_step = k - n_settle
        fail_where = first_bad(u, v, acc, force)
    alias_peaks(peaks, alias, ne)
    return (status, fail_step, fail_where, k + 1, peaks, rec, u, v, pset, drange)


@njit(cache=True, error_model="numpy")
def run_rk4(
    dt, n_settle, n_window, stride, n_rec, minv, ei, ep, tx, ty, S,
    exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, u_init, v_init, p_init,
):
    """Classical fourth-order Runge-Kutta, arguments and result as :func:`run_euler`. The
    permanent sets of crush absorbers are frozen over a step's stages and updated at its
    start."""
    nn = u_init.shape[0]
    ne = ei.shape[0]
    ns = S.shape[0]
    u = u_init.copy()
    v = v_init.copy()
    pset = p_init.copy()
    acc = np.zeros(nn)
    delta = np.zeros(ne)
    rate = np.zeros(ne)
    force = np.zeros(ne)
    chan = np.zeros(ne + ns)
    peaks = np.zeros((5, ne + ns))
    drange = np.zeros((2, ne))
    rec = np.zeros((n_rec, 3 * nn + 2 * ne + ns))
    us = np.zeros(nn)
    vs = np.zeros(nn)
    ku = np.zeros((4, nn))
    kv = np.zeros((4, nn))
    d2 = np.zeros(ne)
    r2 = np.zeros(ne)
    f2 = np.zeros(ne)
    a2 = np.zeros(nn)
    ttol = 1e-6 * dt
    seg = -1
    n_knots = ex_t.shape[0]
    has_absorber = any_absorber(ei)
    alias = section_aliases(S)
    own = own_sections(alias)
    rhs_evals = 0
    n_total = n_settle + n_window
    for k in range(n_total + 1):
        t = (k - n_settle) * dt
        if exc_code == EXC_PIECEWISE:
            while seg + 1 < n_knots and t + ttol >= ex_t[seg + 1]:  # segment, written out
                seg += 1
            u[0], v[0], acc0 = piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
        else:
            if t + ttol >= 0.0:
                seg = 0
            u[0], v[0], acc0 = analytic_motion(t, seg, exc_code, exc_p)
        rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
        acc[0] = acc0
        rhs_evals += 1
        if not all_finite(u, v, acc):
            return (STATUS_DIVERGED, k - n_settle, first_bad(u, v, acc, force), rhs_evals, peaks, rec, u, v, pset,
                    drange)
        if has_absorber:
            update_sets(t, u, ei, ep, pset, tx, ty)
        if k >= n_settle:
            w = k - n_settle
            track(t, force, S, own, chan, peaks, w == 0)
            track_deflection(delta, drange)
            if n_rec > 0 and w % stride == 0 and w // stride < n_rec:
                fill_aliases(chan, force, alias)
                record(rec, w // stride, u, v, acc, delta, chan)
        if k == n_total:
            break
        for i in range(nn):
            ku[0, i] = v[i]
            kv[0, i] = acc[i]
        for stage in range(1, 4):
            frac = 0.5 if stage < 3 else 1.0
            ts = t + frac * dt
            sseg = seg
            if exc_code == EXC_PIECEWISE:
                while sseg + 1 < n_knots and ts > ex_t[sseg + 1] + ttol:  # stage_segment, written out
                    sseg += 1
                us[0], vs[0], _ = piecewise_motion(ts, sseg, ex_t, ex_a, ex_s, ex_v, ex_u)
            else:
                if seg < 0 and ts > ttol:
                    sseg = 0
                us[0], vs[0], _ = analytic_motion(ts, sseg, exc_code, exc_p)
            for i in range(1, nn):
                us[i] = u[i] + frac * dt * ku[stage - 1, i]
                vs[i] = v[i] + frac * dt * kv[stage - 1, i]
            rhs(ts, us, vs, pset, minv, ei, ep, tx, ty, d2, r2, f2, a2)
            rhs_evals += 1
            for i in range(1, nn):
                ku[stage, i] = vs[i]
                kv[stage, i] = a2[i]
        for i in range(1, nn):
            u[i] += dt / 6.0 * (ku[0, i] + 2.0 * ku[1, i] + 2.0 * ku[2, i] + ku[3, i])
            v[i] += dt / 6.0 * (kv[0, i] + 2.0 * kv[1, i] + 2.0 * kv[2, i] + kv[3, i])
    alias_peaks(peaks, alias, ne)
    return (STATUS_OK, 0, 0, rhs_evals, peaks, rec, u, v, pset, drange)
