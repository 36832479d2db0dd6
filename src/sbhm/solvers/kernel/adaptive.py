"""The adaptive solver: Dormand-Prince 5(4) with error control, landing on breakpoints
and law switches, peaks between steps from the method's own 4th-order dense output
(docs/physics.md §6)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sbhm.solvers.kernel.channels import first_bad, record, track, track_chan, track_deflection, track_deflection_between, track_value

# the element loop inlined into the step loop (measured: about a quarter of a run's time)
from sbhm.solvers.kernel.laws import rhs_inlined as rhs
from sbhm.solvers.kernel.laws import switch_values, update_sets
from sbhm.solvers.kernel.motion import base_motion, segment, stage_segment
from sbhm.solvers.layout import EXC_PIECEWISE, LOWER, STATUS_DIVERGED, STATUS_OK, UPPER

# Dormand–Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math. 6, 19–26), FSAL.

_C = np.array([0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ]
)
# dense output of order 4 (Shampine 1986, as in Hairer, Norsett & Wanner 1993, Solving
# Ordinary Differential Equations I, 2nd ed., §II.6): weights of the stages in the
# fifth coefficient of the continuous extension (see dense_coefficients)
_D = np.array(
    [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]
)
# error weights: b(5th) - b(4th)
_E = np.array(
    [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ]
)


@njit(cache=True, error_model="numpy")
def run_adaptive(
    t_start,
    t_end,
    rtol,
    atol,
    h_max,
    h_first,
    event_tol,
    output_dt,
    n_rec,
    breaks,
    minv,
    ei,
    ep,
    tx,
    ty,
    S,
    exc_code,
    exc_p,
    ex_t,
    ex_a,
    ex_s,
    ex_v,
    ex_u,
    u_init,
    v_init,
    p_init,
):
    """Integrate from ``t_start`` (<= 0; settling before 0) to ``t_end`` with error control.

    Steps land exactly on the times in ``breaks`` (sorted: excitation breakpoints and
    0) and on law switches (contacts closing, straps tightening, absorbers starting to
    crush) to within ``event_tol`` [s]. Peaks are taken at every accepted step in the
    window; samples every ``output_dt`` from the dense output of the step that holds them.

    Returns ``(status, fail_time, fail_where, rhs_evals, n_steps, peaks, rec, u, v, pset)``.
    """
    nn = u_init.shape[0]
    ne = ei.shape[0]
    ns = S.shape[0]
    nf = nn - 1
    u = u_init.copy()
    v = v_init.copy()
    pset = p_init.copy()
    peaks = np.zeros((5, ne + ns))
    drange = np.zeros((2, ne))
    d_old = np.zeros(ne)
    r_old = np.zeros(ne)
    d_new = np.zeros(ne)
    r_new = np.zeros(ne)
    all_sections = np.arange(ns)
    rec = np.zeros((n_rec, 3 * nn + 2 * ne + ns))
    chan = np.zeros(ne + ns)
    chan_old = np.zeros(ne + ns)
    chan_mid = np.zeros(ne + ns)
    chan_vtx = np.zeros(ne + ns)
    bm = np.zeros(3)
    ku = np.zeros((7, nn))
    kv = np.zeros((7, nn))
    us = np.zeros(nn)
    vs = np.zeros(nn)
    delta = np.zeros(ne)
    rate = np.zeros(ne)
    force = np.zeros(ne)
    acc = np.zeros(nn)
    sw_old = np.zeros(ne)
    sw_new = np.zeros(ne)
    u_new = np.zeros(nn)
    v_new = np.zeros(nn)
    cu = np.zeros((5, nn))
    cv = np.zeros((5, nn))
    pset_prev = p_init.copy()
    seg_prev = -1
    # records
    ur = np.zeros(nn)
    vr = np.zeros(nn)
    ar = np.zeros(nn)
    dr = np.zeros(ne)
    rr = np.zeros(ne)
    fr = np.zeros(ne)

    t = t_start
    nb = breaks.shape[0]
    ib = 0
    while ib < nb and breaks[ib] <= t:
        ib += 1
    seg = -1
    ttol = 1e-12
    if exc_code == EXC_PIECEWISE:
        seg = segment(t, seg, ex_t, ttol)
    elif t >= 0.0:
        seg = 0
    base_motion(t, seg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, bm)
    u[0] = bm[0]
    v[0] = bm[1]
    rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
    acc[0] = bm[2]
    rhs_evals = 1
    n_steps = 0
    next_rec = 0
    if t >= 0.0:
        track(t, force, S, all_sections, chan, peaks, True)
        track_deflection(delta, drange)
        for e in range(ne):
            d_old[e] = delta[e]
            r_old[e] = rate[e]
        for c in range(ne + ns):
            chan_old[c] = chan[c]
        if n_rec > 0:
            record(rec, 0, u, v, acc, delta, chan)
            next_rec = 1
    for i in range(nn):
        ku[0, i] = v[i]
        kv[0, i] = acc[i]
    h = h_first
    switch_values(u, ei, ep, pset, t, sw_old, tx, ty)
    while t < t_end:
        # clip to the next breakpoint and to the end
        t_stop = t_end
        if ib < nb and breaks[ib] < t_stop:
            t_stop = breaks[ib]
        if h > h_max:
            h = h_max
        lands = False
        if t + h >= t_stop - 1e-14 * (1.0 + abs(t_stop)):
            h = t_stop - t
            lands = True
        retries = 0
        while True:
            # stages 2..7; the segment of the step start is used up to its end
            for stage in range(1, 7):
                ts = t + _C[stage] * h
                sseg = seg
                if exc_code == EXC_PIECEWISE:
                    sseg = stage_segment(ts, seg, ex_t, ttol)
                elif seg < 0 and ts > ttol:
                    sseg = 0
                base_motion(ts, sseg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, bm)
                us[0] = bm[0]
                vs[0] = bm[1]
                for i in range(1, nn):
                    su = 0.0
                    sv = 0.0
                    for j in range(stage):
                        su += _A[stage, j] * ku[j, i]
                        sv += _A[stage, j] * kv[j, i]
                    us[i] = u[i] + h * su
                    vs[i] = v[i] + h * sv
                rhs(ts, us, vs, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
                rhs_evals += 1
                acc[0] = bm[2]
                for i in range(nn):
                    ku[stage, i] = vs[i]
                    kv[stage, i] = acc[i]
            # stage 7 state is the 5th-order solution (FSAL)
            for i in range(nn):
                u_new[i] = us[i]
                v_new[i] = vs[i]
            err = 0.0
            for i in range(1, nn):
                eu = 0.0
                ev = 0.0
                for j in range(7):
                    eu += _E[j] * ku[j, i]
                    ev += _E[j] * kv[j, i]
                eu *= h
                ev *= h
                su = atol + rtol * max(abs(u[i]), abs(u_new[i]))
                sv = atol + rtol * max(abs(v[i]), abs(v_new[i]))
                err += (eu / su) ** 2 + (ev / sv) ** 2
            err = math.sqrt(err / (2.0 * nf))
            if not math.isfinite(err):
                if h > 1e-14:
                    h *= 0.1
                    lands = False
                    retries += 1
                    if retries < 60:
                        continue
                return (STATUS_DIVERGED, t, first_bad(us, vs, acc, force), rhs_evals, n_steps, peaks, rec, u, v, pset,
                        drange)
            if err > 1.0:
                h *= max(0.2, 0.9 * err ** (-0.2))
                lands = False
                continue
            # event location by step clipping: shorten until the switch ends the step
            switch_values(u_new, ei, ep, pset, t + h, sw_new, tx, ty)
            theta = 2.0
            for e in range(ne):
                a_ = sw_old[e]
                b_ = sw_new[e]
                # strict on both sides: a step that starts on the switch (an absorber
                # already crushing, a contact just located) is not a new event
                if (a_ < 0.0 < b_) or (b_ < 0.0 < a_):
                    th = a_ / (a_ - b_)
                    if th < theta:
                        theta = th
            if theta <= 1.0 and (1.0 - theta) * h > event_tol and retries < 60:
                h = theta * h + 0.5 * event_tol
                lands = False
                if t + h >= t_stop - 1e-14 * (1.0 + abs(t_stop)):
                    h = t_stop - t
                    lands = True
                retries += 1
                continue
            break
        # accept
        t_old = t
        t = t_stop if lands else t + h
        n_steps += 1
        hh = t - t_old
        dense_coefficients(hh, u, u_new, ku, cu)
        dense_coefficients(hh, v, v_new, kv, cv)
        # samples inside (t_old, t] from the dense output
        if n_rec > 0:
            while next_rec < n_rec and next_rec * output_dt <= t + 1e-12 and t >= 0.0:
                tr = next_rec * output_dt
                th = min(max((tr - t_old) / hh, 0.0), 1.0)
                _forces_at(th, t_old, hh, cu, cv, seg, pset, minv, ei, ep, tx, ty,
                           S, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr, rr, fr, chan)
                record(rec, next_rec, ur, vr, ar, dr, chan)
                next_rec += 1
        for i in range(nn):
            u[i] = u_new[i]
            v[i] = v_new[i]
            ku[0, i] = ku[6, i]
            kv[0, i] = kv[6, i]
        seg_prev = seg
        for e in range(ne):
            pset_prev[e] = pset[e]
        if lands and ib < nb and t >= breaks[ib]:
            ib += 1
        # segment for the new step start, then refresh the FSAL stage if the
        # excitation or the attached elements switch exactly here
        old_seg = seg
        if exc_code == EXC_PIECEWISE:
            seg = segment(t, seg, ex_t, ttol)
        elif t >= -ttol and seg < 0:
            seg = 0
        update_sets(t, u, ei, ep, pset, tx, ty)
        if lands or seg != old_seg:
            base_motion(t, seg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, bm)
            u[0] = bm[0]
            v[0] = bm[1]
            rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
            acc[0] = bm[2]
            rhs_evals += 1
            for i in range(nn):
                ku[0, i] = v[i]
                kv[0, i] = acc[i]
        # (otherwise the forces at the step end are those of the last stage)
        if t >= 0.0:
            track(t, force, S, all_sections, chan, peaks, t_old < 0.0 and t == 0.0)
            # deflection range: the step end, and between the ends the extremes of the
            # Hermite interpolant of each element's deflection (state values, not stages)
            for e in range(ne):
                d_new[e] = u[ei[e, LOWER]] - u[ei[e, UPPER]]
                r_new[e] = v[ei[e, LOWER]] - v[ei[e, UPPER]]
            if t_old >= 0.0:
                track_deflection_between(d_old, r_old, d_new, r_new, t - t_old, drange)
            track_deflection(d_new, drange)
            for e in range(ne):
                d_old[e] = d_new[e]
                r_old[e] = r_new[e]
            if t_old >= 0.0:
                # peaks between step ends: real forces at the dense-output state at the
                # midpoint, and, wherever the parabola through the three values of a
                # channel has its vertex inside the step and that vertex would raise a
                # peak (rare: local extrema), at that vertex and then at the vertices of
                # successive parabolas through the best three points (at most 3 more)
                rhs_evals += _forces_at(0.5, t_old, hh, cu, cv, seg_prev, pset_prev, minv, ei, ep, tx, ty, S,
                                        exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr,
                                        rr, fr, chan_mid)
                for c in range(ne + ns):
                    track_value(c, chan_mid[c], t_old + 0.5 * hh, peaks)
                for c in range(ne + ns):
                    f0 = chan_old[c]
                    fm = chan_mid[c]
                    f1 = chan[c]
                    qa = 2.0 * (f0 - 2.0 * fm + f1)
                    qb = -3.0 * f0 + 4.0 * fm - f1
                    if qa == 0.0:
                        continue
                    tau = -qb / (2.0 * qa)
                    if not 0.0 < tau < 1.0:
                        continue
                    vertex = f0 - qb * qb / (4.0 * qa)
                    if not ((qa < 0.0 and vertex > peaks[1, c]) or (qa > 0.0 and -vertex > peaks[3, c])):
                        continue
                    sgn = 1.0 if qa < 0.0 else -1.0
                    xa, ya, xb, yb, xc, yc = 0.0, sgn * f0, 0.5, sgn * fm, 1.0, sgn * f1
                    for it in range(4):
                        rhs_evals += _forces_at(tau, t_old, hh, cu, cv, seg_prev, pset_prev, minv, ei, ep, tx, ty,
                                                S, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur,
                                                vr, ar, dr, rr, fr, chan_vtx)
                        for c2 in range(ne + ns):
                            track_value(c2, chan_vtx[c2], t_old + tau * hh, peaks)
                        if it == 3:
                            break
                        xa, ya, xb, yb, xc, yc = _narrow(tau, sgn * chan_vtx[c], xa, ya, xb, yb, xc, yc)
                        tau_next = _vertex(xa, ya, xb, yb, xc, yc)
                        if not xa < tau_next < xc or abs(tau_next - tau) < 1e-6:
                            break
                        tau = tau_next
            for c in range(ne + ns):
                chan_old[c] = chan[c]
        switch_values(u, ei, ep, pset, t, sw_old, tx, ty)
        h *= min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** (-0.2)))
    return (STATUS_OK, t, 0, rhs_evals, n_steps, peaks, rec, u, v, pset, drange)


@njit(cache=True, inline="always", error_model="numpy")
def _narrow(tau, fv, xa, ya, xb, yb, xc, yc):
    """The bracket ``xa < xb < xc`` (values ``y`` signed so that the extremum sought is a
    maximum) after a new point ``(tau, fv)`` inside it: the best point in the middle."""
    if tau < xb:
        if fv >= yb:
            return xa, ya, tau, fv, xb, yb
        return tau, fv, xb, yb, xc, yc
    if fv >= yb:
        return xb, yb, tau, fv, xc, yc
    return xa, ya, xb, yb, tau, fv


@njit(cache=True, inline="always", error_model="numpy")
def _vertex(xa, ya, xb, yb, xc, yc):
    """Abscissa of the vertex of the parabola through three points; ``-1`` if collinear."""
    p = (xb - xa) * (yb - yc)
    q = (xb - xc) * (yb - ya)
    if p == q:
        return -1.0
    return xb - 0.5 * ((xb - xa) * p - (xb - xc) * q) / (p - q)


@njit(cache=True, inline="always", error_model="numpy")
def dense_coefficients(h, y0, y1, k, c):
    """Coefficients ``c[0..4]`` of the dense output of the step of length ``h`` [s] from
    ``y0`` to ``y1`` with stage derivatives ``k[0..6]`` (free nodes only, index >= 1):
    ``y(t0 + theta h) = c0 + theta (c1 + (1-theta) (c2 + theta (c3 + (1-theta) c4)))``,
    of order 4 (exact for solutions polynomial of degree <= 4 in t), equal to ``y0`` at
    ``theta = 0`` and to ``y1`` at 1, with the slopes ``k[0]`` and ``k[6]`` there."""
    for i in range(1, y0.shape[0]):
        dy = y1[i] - y0[i]
        bs = h * k[0, i] - dy
        s = 0.0
        for j in range(7):
            s += _D[j] * k[j, i]
        c[0, i] = y0[i]
        c[1, i] = dy
        c[2, i] = bs
        c[3, i] = dy - h * k[6, i] - bs
        c[4, i] = h * s


@njit(cache=True, inline="always", error_model="numpy")
def dense_value(theta, c, i):
    """Dense output of component ``i`` at ``theta`` in [0, 1] (see :func:`dense_coefficients`)."""
    t1 = 1.0 - theta
    return c[0, i] + theta * (c[1, i] + t1 * (c[2, i] + theta * (c[3, i] + t1 * c[4, i])))


@njit(cache=True, error_model="numpy")
def _forces_at(theta, t_old, hh, cu, cv, seg, pset, minv, ei, ep, tx, ty, S,
               exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr, rr, fr, chan):
    """State, forces and channel values at ``t_old + theta*hh`` from the step's dense
    output (``cu`` for displacements, ``cv`` for velocities: :func:`dense_coefficients`);
    ``seg`` is the excitation segment of the step start. Returns the number of
    evaluations (1)."""
    for i in range(1, ur.shape[0]):
        ur[i] = dense_value(theta, cu, i)
        vr[i] = dense_value(theta, cv, i)
    tm = t_old + theta * hh
    if exc_code == EXC_PIECEWISE:
        seg = stage_segment(tm, seg, ex_t, ttol)
    elif seg < 0 and tm >= 0.0:
        seg = 0
    base_motion(tm, seg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, bm)
    ur[0] = bm[0]
    vr[0] = bm[1]
    rhs(tm, ur, vr, pset, minv, ei, ep, tx, ty, dr, rr, fr, ar)
    ar[0] = bm[2]
    track_chan(fr, S, chan)
    return 1
