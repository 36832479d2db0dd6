"""Compiled integration kernel (numba, cached on disk).

The model arrives packed into plain arrays (:mod:`sbhm.solvers.packing`):

* ``minv[i]``: inverse mass [1/kg] of node ``i``; node 0 is the driven base (``minv = 0``).
* ``ei[e]`` and ``ep[e]``: integer and float columns of element ``e``, by the names of
  :mod:`sbhm.solvers.layout`.
* ``tx, ty``: all lookup tables, concatenated.
* ``S[s, e]``: section membership (section force = ``S @ F``).
* excitation: ``exc_code`` (0 piecewise-linear acceleration, 1 half-sine, 2 sine),
  ``exc_p`` parameters and the piecewise knots ``ex_t, ex_a, ex_s, ex_v, ex_u``.

Nothing is compiled at import; the first call compiles and caches to disk. Every
function uses ``error_model="numpy"``: Python's zero-division checks (a raise path
on every division) made the element loop 3-4x slower; no division here can meet a
zero (tables strictly increasing, stiffnesses > 0, inverse masses precomputed), and a
non-finite state is caught by the divergence check.
Physics and signs: docs/physics.md. Element laws mirror :mod:`sbhm.elements`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sbhm.model import GRAVITY
from sbhm.solvers.layout import (
    BOTTOMING,
    CRUSH_FORCE,
    DAMPING,
    EXC_HALF_SINE,
    EXC_PIECEWISE,
    EXC_SINE,
    KIND,
    KIND_ABSORBER,
    KIND_CONTACT,
    KIND_SPRING_DAMPER,
    KIND_STRAP,
    LOWER,
    OFFSET,
    SPRING,
    SPRING_FORCE_TABLE,
    SPRING_LINEAR,
    SPRING_STIFFNESS_TABLE,
    STATUS_DIVERGED,
    STATUS_OK,
    STIFFNESS,
    STROKE,
    T_ON,
    TABLE_LENGTH,
    TABLE_OFFSET,
    UPPER,
)

G = GRAVITY  # standard gravity [m/s^2]

# --------------------------------------------------------------------------- laws


@njit(cache=True, inline="always", error_model="numpy")
def _update_sets(t, u, ei, ep, pset):
    """Advance the permanent set of every crush absorber to the current deflection."""
    for e in range(ei.shape[0]):
        if ei[e, KIND] == KIND_ABSORBER and t >= ep[e, T_ON]:
            p = u[ei[e, LOWER]] - u[ei[e, UPPER]] - ep[e, CRUSH_FORCE] / ep[e, STIFFNESS]
            if p > pset[e]:
                pset[e] = p if p < ep[e, STROKE] else ep[e, STROKE]


# --------------------------------------------------------------------------- excitation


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
        out[0], out[1], out[2] = _piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
    else:
        out[0], out[1], out[2] = _analytic_motion(t, seg, exc_code, exc_p)


@njit(cache=True, error_model="numpy")
def _piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u):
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
def _analytic_motion(t, seg, exc_code, exc_p):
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
def _segment(t_ref, seg, ex_t, ttol):
    """Advance ``seg`` so that ``ex_t[seg] <= t_ref`` (within ``ttol``) < ``ex_t[seg+1]``."""
    n = ex_t.shape[0]
    while seg + 1 < n and t_ref + ttol >= ex_t[seg + 1]:
        seg += 1
    return seg


@njit(cache=True, inline="always", error_model="numpy")
def _stage_segment(t, seg, ex_t, ttol):
    """Segment for a stage time inside a step that started in ``seg``: stay in ``seg``
    up to its end (left limit at a knot that ends the step), move on past it."""
    n = ex_t.shape[0]
    while seg + 1 < n and t > ex_t[seg + 1] + ttol:
        seg += 1
    return seg


# --------------------------------------------------------------------------- right-hand side


def _rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc):
    """Element deflections, rates, forces and node accelerations at time ``t``.

    ``u, v`` hold all nodes, base (index 0) included and already set; ``acc[0]`` is
    left for the caller (the base acceleration). The element laws are written out in
    this loop on purpose: a call per element costs numba several times the law itself.
    Laws (docs/physics.md §2, mirrored by :mod:`sbhm.elements`):
    spring-damper ``spring(d) + c r``; contact ``max(0, spring(d - gap) + c r)`` while
    ``d > gap``; strap ``min(0, -spring(-d - slack) + c r)`` while ``-d > slack``;
    crush absorber by a return map on its permanent set.
    """
    nn = u.shape[0]
    for i in range(1, nn):
        acc[i] = -G
    for e in range(ei.shape[0]):
        lo = ei[e, LOWER]
        up = ei[e, UPPER]
        d = u[lo] - u[up]
        r = v[lo] - v[up]
        delta[e] = d
        rate[e] = r
        f = 0.0
        if t >= ep[e, T_ON]:
            kind = ei[e, KIND]
            k = ep[e, STIFFNESS]
            c = ep[e, DAMPING]
            if kind == KIND_ABSORBER:
                fc = ep[e, CRUSH_FORCE]
                stroke = ep[e, STROKE]
                p = d - fc / k
                if p < pset[e]:
                    p = pset[e]
                if p <= stroke:
                    f = k * (d - p) + c * r
                else:
                    f = fc + ep[e, BOTTOMING] * (p - stroke) + c * r
            else:
                # argument of the spring law for each kind
                if kind == KIND_SPRING_DAMPER:
                    x = d
                elif kind == KIND_CONTACT:
                    x = d - ep[e, OFFSET]
                else:
                    x = -d - ep[e, OFFSET]
                if kind == KIND_SPRING_DAMPER or x > 0.0:
                    stype = ei[e, SPRING]
                    if stype == SPRING_LINEAR:
                        fs = k * x
                    else:
                        off = ei[e, TABLE_OFFSET]
                        n = ei[e, TABLE_LENGTH]
                        if x <= tx[off]:
                            j = off
                        elif x >= tx[off + n - 1]:
                            j = off + n - 2
                        else:
                            lo_ = off
                            hi_ = off + n - 1
                            while hi_ - lo_ > 1:
                                mid = (lo_ + hi_) // 2
                                if tx[mid] <= x:
                                    lo_ = mid
                                else:
                                    hi_ = mid
                            j = lo_
                        y = ty[j] + (ty[j + 1] - ty[j]) / (tx[j + 1] - tx[j]) * (x - tx[j])
                        fs = y if stype == SPRING_FORCE_TABLE else y * x
                    if kind == KIND_SPRING_DAMPER:
                        f = fs + c * r
                    elif kind == KIND_CONTACT:
                        f = fs + c * r
                        if f < 0.0:
                            f = 0.0
                    else:
                        f = -fs + c * r
                        if f > 0.0:
                            f = 0.0
        force[e] = f
        acc[up] += f * minv[up]
        acc[lo] -= f * minv[lo]


rhs = njit(cache=True, error_model="numpy")(_rhs)
# the same function inlined into the caller's numba IR (the Euler loop, see there)
_rhs_inlined = njit(inline="always", error_model="numpy")(_rhs)


@njit(cache=True, error_model="numpy")
def element_force(delta, rate, pset, t, ei_row, ep_row, tx, ty):
    """Force [N] (compression positive) of one element at deflection ``delta`` [m], rate
    ``rate`` [m/s], permanent set ``pset`` [m] and time ``t`` [s], evaluated by :func:`rhs`
    on a two-node system (the entry point that tests compare with :mod:`sbhm.elements`)."""
    ei1 = ei_row.copy().reshape(1, ei_row.shape[0])
    ei1[0, LOWER] = 0
    ei1[0, UPPER] = 1
    ep1 = ep_row.copy().reshape(1, ep_row.shape[0])
    u = np.array([delta, 0.0])
    v = np.array([rate, 0.0])
    out = np.zeros(1)
    rhs(t, u, v, np.array([pset]), np.zeros(2), ei1, ep1, tx, ty, np.zeros(1), np.zeros(1), out, np.zeros(2))
    return out[0]


@njit(cache=True, error_model="numpy")
def _first_bad(u, v, acc, force):
    """Where a state went non-finite: element index ``e >= 0`` whose force is non-finite,
    else ``-(i + 1)`` for node ``i``, else ``-(len(u) + 1)`` (not found)."""
    for e in range(force.shape[0]):
        if not math.isfinite(force[e]):
            return e
    for i in range(u.shape[0]):
        if not (math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(acc[i])):
            return -(i + 1)
    return -(u.shape[0] + 1)


@njit(cache=True, inline="always", error_model="numpy")
def _all_finite(u, v, acc):
    s = 0.0
    for i in range(u.shape[0]):
        s += u[i] * 0.0 + v[i] * 0.0 + acc[i] * 0.0
    return s == 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _track_value(c, f, t, peaks):
    if f > peaks[1, c]:
        peaks[1, c] = f
        peaks[2, c] = t
    if -f > peaks[3, c]:
        peaks[3, c] = -f
        peaks[4, c] = t


@njit(cache=True, error_model="numpy")
def _section_aliases(S):
    """For each section the element it equals exactly (one coefficient 1, the others 0;
    all sections of the built-in models but Wan-Schimmels' lumbar and thoracic sums),
    else -1. The fixed-step loops track an alias's element only and copy its peaks at the
    end: the same numbers, about half the peak bookkeeping per window step."""
    ns, ne = S.shape
    alias = np.full(ns, -1, dtype=np.int64)
    for s in range(ns):
        only = -1
        for e in range(ne):
            if S[s, e] == 0.0:
                continue
            if S[s, e] == 1.0 and only == -1:
                only = e
            else:
                only = -2
                break
        if only >= 0:
            alias[s] = only
    return alias


@njit(cache=True, error_model="numpy")
def _own_sections(alias):
    """Indices of the sections that alias no element (those the loops sum and track)."""
    return np.nonzero(alias < 0)[0]


@njit(cache=True, inline="always", error_model="numpy")
def _track(t, force, S, sections, chan, peaks, first):
    """Channel values and peaks at time ``t``: every element, and the sections listed in
    ``sections`` (``S @ F``; the fixed-step loops leave out aliased sections, see
    :func:`_fill_aliases` and :func:`_alias_peaks`).

    ``peaks`` rows: 0 initial, 1 max compression, 2 its time, 3 max tension (magnitude),
    4 its time. Compression and tension start at 0 at t = 0.
    """
    ne = force.shape[0]
    for e in range(ne):
        f = force[e]
        chan[e] = f
        if first:
            peaks[0, e] = f
        _track_value(e, f, t, peaks)
    for i in range(sections.shape[0]):
        s = sections[i]
        a = 0.0
        for e in range(ne):
            a += S[s, e] * force[e]
        chan[ne + s] = a
        if first:
            peaks[0, ne + s] = a
        _track_value(ne + s, a, t, peaks)


@njit(cache=True, inline="always", error_model="numpy")
def _track_deflection(delta, drange):
    """Deflection range of every element: ``drange[0]`` the largest compression
    ``max(0, delta)`` [m], ``drange[1]`` the largest extension ``max(0, -delta)`` [m]
    (an absorber's used stroke is its largest compression)."""
    for e in range(delta.shape[0]):
        d = delta[e]
        if d > drange[0, e]:
            drange[0, e] = d
        if -d > drange[1, e]:
            drange[1, e] = -d


@njit(cache=True, error_model="numpy")
def _track_deflection_between(d0, r0, d1, r1, hh, drange):
    """Deflection extremes inside a step of length ``hh`` [s] from the cubic Hermite
    interpolant of each element's deflection (ends ``d0``, ``d1`` [m], rates ``r0``,
    ``r1`` [m/s]): the roots in (0, 1) of its derivative, a quadratic in theta."""
    for e in range(d0.shape[0]):
        p0 = d0[e]
        p1 = d1[e]
        m0 = hh * r0[e]
        m1 = hh * r1[e]
        qa = 6.0 * p0 + 3.0 * m0 - 6.0 * p1 + 3.0 * m1
        qb = -6.0 * p0 - 4.0 * m0 + 6.0 * p1 - 2.0 * m1
        qc = m0
        roots = 0
        th1 = -1.0
        th2 = -1.0
        if qa == 0.0:
            if qb != 0.0:
                th1 = -qc / qb
                roots = 1
        else:
            disc = qb * qb - 4.0 * qa * qc
            if disc >= 0.0:
                sq = math.sqrt(disc)
                th1 = (-qb - sq) / (2.0 * qa)
                th2 = (-qb + sq) / (2.0 * qa)
                roots = 2
        for i in range(roots):
            th = th1 if i == 0 else th2
            if 0.0 < th < 1.0:
                d = ((2 * th**3 - 3 * th**2 + 1) * p0 + (th**3 - 2 * th**2 + th) * m0
                     + (-2 * th**3 + 3 * th**2) * p1 + (th**3 - th**2) * m1)
                if d > drange[0, e]:
                    drange[0, e] = d
                if -d > drange[1, e]:
                    drange[1, e] = -d


@njit(cache=True, inline="always", error_model="numpy")
def _fill_aliases(chan, force, alias):
    """Channel values of the aliased sections: ``0.0 + force`` is bit for bit ``S @ F``
    for a row with a single 1 (a sum of a force and signed zeros)."""
    ne = force.shape[0]
    for s in range(alias.shape[0]):
        if alias[s] >= 0:
            chan[ne + s] = 0.0 + force[alias[s]]


@njit(cache=True, error_model="numpy")
def _alias_peaks(peaks, alias, ne):
    """Copy the peaks of each aliased section from its element (see :func:`_track`)."""
    for s in range(alias.shape[0]):
        e = alias[s]
        if e >= 0:
            peaks[0, ne + s] = 0.0 + peaks[0, e]
            for row in range(1, 5):
                peaks[row, ne + s] = peaks[row, e]


@njit(cache=True, inline="always", error_model="numpy")
def _record(rec, row, u, v, acc, delta, chan):
    nn = u.shape[0]
    col = 0
    for i in range(nn):
        rec[row, col] = u[i]
        rec[row, col + nn] = v[i]
        rec[row, col + 2 * nn] = acc[i]
        col += 1
    col = 3 * nn
    for e in range(delta.shape[0]):
        rec[row, col + e] = delta[e]
    col += delta.shape[0]
    for c in range(chan.shape[0]):
        rec[row, col + c] = chan[c]


# --------------------------------------------------------------------------- fixed-step solvers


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
#   its ``_all_finite`` helper and early return: it is not the benchmarked solver.)
# * RK4 keeps ``rhs`` a call: its four copies inlined gained only ~6 % (not the target)
#   for more compile time.
# * Both allocate their working arrays themselves and write the base motion out: the same
#   lines through a helper (a returned tuple of arrays, ``_segment`` + ``base_motion``)
#   made the RK4 loop 2-3x slower, again by reference counting.


@njit(cache=True, error_model="numpy")
def _has_absorber(ei):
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
    has_absorber = _has_absorber(ei)
    alias = _section_aliases(S)
    own = _own_sections(alias)
    n_total = n_settle + n_window
    status = STATUS_OK
    fail_step = 0
    k = 0
    for k in range(n_total + 1):
        t = (k - n_settle) * dt
        if exc_code == EXC_PIECEWISE:
            while seg + 1 < n_knots and t + ttol >= ex_t[seg + 1]:  # _segment, written out
                seg += 1
            u[0], v[0], acc0 = _piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
        else:
            if t + ttol >= 0.0:
                seg = 0
            u[0], v[0], acc0 = _analytic_motion(t, seg, exc_code, exc_p)
        _rhs_inlined(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
        acc[0] = acc0
        # the permanent set of a crush absorber follows the deflection (the law's return
        # map already gave this step's force)
        if has_absorber:
            _update_sets(t, u, ei, ep, pset)
        if k >= n_settle:
            w = k - n_settle
            _track(t, force, S, own, chan, peaks, w == 0)
            _track_deflection(delta, drange)
            if n_rec > 0 and w % stride == 0 and w // stride < n_rec:
                _fill_aliases(chan, force, alias)
                _record(rec, w // stride, u, v, acc, delta, chan)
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
        fail_where = _first_bad(u, v, acc, force)
    _alias_peaks(peaks, alias, ne)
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
    has_absorber = _has_absorber(ei)
    alias = _section_aliases(S)
    own = _own_sections(alias)
    rhs_evals = 0
    n_total = n_settle + n_window
    for k in range(n_total + 1):
        t = (k - n_settle) * dt
        if exc_code == EXC_PIECEWISE:
            while seg + 1 < n_knots and t + ttol >= ex_t[seg + 1]:  # _segment, written out
                seg += 1
            u[0], v[0], acc0 = _piecewise_motion(t, seg, ex_t, ex_a, ex_s, ex_v, ex_u)
        else:
            if t + ttol >= 0.0:
                seg = 0
            u[0], v[0], acc0 = _analytic_motion(t, seg, exc_code, exc_p)
        rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc)
        acc[0] = acc0
        rhs_evals += 1
        if not _all_finite(u, v, acc):
            return (STATUS_DIVERGED, k - n_settle, _first_bad(u, v, acc, force), rhs_evals, peaks, rec, u, v, pset,
                    drange)
        if has_absorber:
            _update_sets(t, u, ei, ep, pset)
        if k >= n_settle:
            w = k - n_settle
            _track(t, force, S, own, chan, peaks, w == 0)
            _track_deflection(delta, drange)
            if n_rec > 0 and w % stride == 0 and w // stride < n_rec:
                _fill_aliases(chan, force, alias)
                _record(rec, w // stride, u, v, acc, delta, chan)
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
                while sseg + 1 < n_knots and ts > ex_t[sseg + 1] + ttol:  # _stage_segment, written out
                    sseg += 1
                us[0], vs[0], _ = _piecewise_motion(ts, sseg, ex_t, ex_a, ex_s, ex_v, ex_u)
            else:
                if seg < 0 and ts > ttol:
                    sseg = 0
                us[0], vs[0], _ = _analytic_motion(ts, sseg, exc_code, exc_p)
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
    _alias_peaks(peaks, alias, ne)
    return (STATUS_OK, 0, 0, rhs_evals, peaks, rec, u, v, pset, drange)


# --------------------------------------------------------------------------- adaptive solver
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
def _switch_values(u, ei, ep, pset, t, sw):
    """Switching functions whose sign change marks a law changing branch."""
    for e in range(ei.shape[0]):
        kind = ei[e, KIND]
        d = u[ei[e, LOWER]] - u[ei[e, UPPER]]
        if t < ep[e, T_ON] or kind == KIND_SPRING_DAMPER:
            sw[e] = 1.0
        elif kind == KIND_CONTACT:
            sw[e] = d - ep[e, OFFSET]
        elif kind == KIND_STRAP:
            sw[e] = -d - ep[e, OFFSET]
        else:
            sw[e] = d - pset[e] - ep[e, CRUSH_FORCE] / ep[e, STIFFNESS]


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
    window; samples every ``output_dt`` by cubic Hermite interpolation of the state.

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
    u_prev = np.zeros(nn)
    v_prev = np.zeros(nn)
    pset_prev = p_init.copy()
    seg_prev = -1
    acc_old = np.zeros(nn)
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
        seg = _segment(t, seg, ex_t, ttol)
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
        _track(t, force, S, all_sections, chan, peaks, True)
        _track_deflection(delta, drange)
        for e in range(ne):
            d_old[e] = delta[e]
            r_old[e] = rate[e]
        for c in range(ne + ns):
            chan_old[c] = chan[c]
        if n_rec > 0:
            _record(rec, 0, u, v, acc, delta, chan)
            next_rec = 1
    for i in range(nn):
        ku[0, i] = v[i]
        kv[0, i] = acc[i]
    h = h_first
    _switch_values(u, ei, ep, pset, t, sw_old)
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
                    sseg = _stage_segment(ts, seg, ex_t, ttol)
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
                return (STATUS_DIVERGED, t, _first_bad(us, vs, acc, force), rhs_evals, n_steps, peaks, rec, u, v, pset,
                        drange)
            if err > 1.0:
                h *= max(0.2, 0.9 * err ** (-0.2))
                lands = False
                continue
            # event location by step clipping: shorten until the switch ends the step
            _switch_values(u_new, ei, ep, pset, t + h, sw_new)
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
        for i in range(nn):
            acc_old[i] = kv[0, i]
        # samples inside (t_old, t] by cubic Hermite interpolation of u (with v) and v (with a)
        if n_rec > 0:
            while next_rec < n_rec and next_rec * output_dt <= t + 1e-12 and t >= 0.0:
                tr = next_rec * output_dt
                hh = t - t_old
                th = max((tr - t_old) / hh, 0.0)
                _forces_at(th, t_old, hh, u, v, acc_old, u_new, v_new, kv[6], seg, pset, minv, ei, ep, tx, ty,
                           S, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr, rr, fr, chan)
                _record(rec, next_rec, ur, vr, ar, dr, chan)
                next_rec += 1
        for i in range(nn):
            u_prev[i] = u[i]
            v_prev[i] = v[i]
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
            seg = _segment(t, seg, ex_t, ttol)
        elif t >= -ttol and seg < 0:
            seg = 0
        _update_sets(t, u, ei, ep, pset)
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
            _track(t, force, S, all_sections, chan, peaks, t_old < 0.0 and t == 0.0)
            # deflection range: the step end, and between the ends the extremes of the
            # Hermite interpolant of each element's deflection (state values, not stages)
            for e in range(ne):
                d_new[e] = u[ei[e, LOWER]] - u[ei[e, UPPER]]
                r_new[e] = v[ei[e, LOWER]] - v[ei[e, UPPER]]
            if t_old >= 0.0:
                _track_deflection_between(d_old, r_old, d_new, r_new, t - t_old, drange)
            _track_deflection(d_new, drange)
            for e in range(ne):
                d_old[e] = d_new[e]
                r_old[e] = r_new[e]
            if t_old >= 0.0:
                # peaks between step ends: real forces at the Hermite-interpolated state
                # at the midpoint, and at the vertex of the parabola through the three
                # values wherever that vertex would raise a peak (rare: local extrema)
                hh = t - t_old
                rhs_evals += _forces_at(0.5, t_old, hh, u_prev, v_prev, acc_old, u, v, kv[0], seg_prev, pset_prev,
                                        minv, ei, ep, tx, ty, S, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u,
                                        ttol, bm, ur, vr, ar, dr, rr, fr, chan_mid)
                for c in range(ne + ns):
                    _track_value(c, chan_mid[c], t_old + 0.5 * hh, peaks)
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
                    if (qa < 0.0 and vertex > peaks[1, c]) or (qa > 0.0 and -vertex > peaks[3, c]):
                        rhs_evals += _forces_at(tau, t_old, hh, u_prev, v_prev, acc_old, u, v, kv[0], seg_prev,
                                                pset_prev, minv, ei, ep, tx, ty, S, exc_code, exc_p, ex_t, ex_a,
                                                ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr, rr, fr, chan_mid)
                        for c2 in range(ne + ns):
                            _track_value(c2, chan_mid[c2], t_old + tau * hh, peaks)
            for c in range(ne + ns):
                chan_old[c] = chan[c]
        _switch_values(u, ei, ep, pset, t, sw_old)
        h *= min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** (-0.2)))
    return (STATUS_OK, t, 0, rhs_evals, n_steps, peaks, rec, u, v, pset, drange)


@njit(cache=True, error_model="numpy")
def _forces_at(theta, t_old, hh, u0_, v0_, a0_, u1_, v1_, a1_, seg, pset, minv, ei, ep, tx, ty, S,
               exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, ttol, bm, ur, vr, ar, dr, rr, fr, chan):
    """State, forces and channel values at ``t_old + theta*hh`` by cubic Hermite
    interpolation between the step ends (``u`` with ``v``, ``v`` with ``a``); ``seg`` is
    the excitation segment of the step start. Returns the number of evaluations (1)."""
    h00 = 2 * theta**3 - 3 * theta**2 + 1
    h10 = theta**3 - 2 * theta**2 + theta
    h01 = -2 * theta**3 + 3 * theta**2
    h11 = theta**3 - theta**2
    for i in range(1, ur.shape[0]):
        ur[i] = h00 * u0_[i] + h10 * hh * v0_[i] + h01 * u1_[i] + h11 * hh * v1_[i]
        vr[i] = h00 * v0_[i] + h10 * hh * a0_[i] + h01 * v1_[i] + h11 * hh * a1_[i]
    tm = t_old + theta * hh
    if exc_code == EXC_PIECEWISE:
        seg = _stage_segment(tm, seg, ex_t, ttol)
    elif seg < 0 and tm >= 0.0:
        seg = 0
    base_motion(tm, seg, exc_code, exc_p, ex_t, ex_a, ex_s, ex_v, ex_u, bm)
    ur[0] = bm[0]
    vr[0] = bm[1]
    rhs(tm, ur, vr, pset, minv, ei, ep, tx, ty, dr, rr, fr, ar)
    ar[0] = bm[2]
    _track_chan(fr, S, chan)
    return 1


@njit(cache=True, inline="always", error_model="numpy")
def _track_chan(force, S, chan):
    ne = force.shape[0]
    for e in range(ne):
        chan[e] = force[e]
    for s in range(S.shape[0]):
        a = 0.0
        for e in range(ne):
            a += S[s, e] * force[e]
        chan[ne + s] = a


# --------------------------------------------------------------------------- batches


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
