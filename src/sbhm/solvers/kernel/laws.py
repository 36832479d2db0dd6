"""The element laws in compiled form: the right-hand side (element forces and node
accelerations), the absorbers' permanent sets and the adaptive solver's switching
functions (docs/physics.md §2; the laws' declarations are in :mod:`sbhm.elements` and
:mod:`sbhm.absorbers`)."""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from sbhm.model import GRAVITY as G
from sbhm.solvers.layout import (
    BOTTOMING,
    CALLBACK,
    CRUSH_FORCE,
    CRUSH_TABLE,
    DAMPING,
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
    STIFFNESS,
    STROKE,
    T_ON,
    TABLE_LENGTH,
    TABLE_OFFSET,
    UPPER,
)


@njit(cache=True, inline="always", error_model="numpy")
def crush_table_force(p, off, n, tx, ty):
    """Crush force [N] of a tabulated absorber at set ``p`` [m] (its table at ``off``,
    ``n`` points; the right-hand segment at a knot, as :mod:`sbhm.absorbers`)."""
    j = 0
    while j < n - 2 and tx[off + j + 1] <= p:
        j += 1
    a = off + j
    return ty[a] + (ty[a + 1] - ty[a]) / (tx[a + 1] - tx[a]) * (p - tx[a])


@njit(cache=True, inline="always", error_model="numpy")
def crushed_set(k, d, p0, off, n, tx, ty):
    """Trial set [m] of a tabulated absorber at deflection ``d`` from the stored set
    ``p0``: ``p0`` while ``k (d - p0) <= F_c(p0)``, else the root of
    ``k (d - p) = F_c(p)`` on the first segment that holds it, else (past the stroke)
    ``d - F_c(s_max) / k``, which is above ``s_max`` (bottoming)."""
    j = 0
    while j < n - 2 and tx[off + j + 1] <= p0:
        j += 1
    a = off + j
    if k * (d - p0) <= ty[a] + (ty[a + 1] - ty[a]) / (tx[a + 1] - tx[a]) * (p0 - tx[a]):
        return p0
    while j < n - 1:
        a = off + j
        m = (ty[a + 1] - ty[a]) / (tx[a + 1] - tx[a])
        p = (k * d - ty[a] + m * tx[a]) / (k + m)
        if p <= tx[a + 1]:
            return p
        j += 1
    return d - ty[off + n - 1] / k


@njit(cache=True, inline="always", error_model="numpy")
def update_sets(t, u, ei, ep, pset, tx, ty):
    """Advance the permanent set of every crush absorber to the current deflection."""
    for e in range(ei.shape[0]):
        if ei[e, KIND] == KIND_ABSORBER and t >= ep[e, T_ON]:
            d = u[ei[e, LOWER]] - u[ei[e, UPPER]]
            if ei[e, SPRING] == CRUSH_TABLE:
                off = ei[e, TABLE_OFFSET]
                n = ei[e, TABLE_LENGTH]
                p = crushed_set(ep[e, STIFFNESS], d, pset[e], off, n, tx, ty)
                smax = tx[off + n - 1]
                pset[e] = p if p < smax else smax
            else:
                p = d - ep[e, CRUSH_FORCE] / ep[e, STIFFNESS]
                if p > pset[e]:
                    pset[e] = p if p < ep[e, STROKE] else ep[e, STROKE]


# --------------------------------------------------------------------------- right-hand side


@intrinsic
def registered_spring_force(typingctx, address, x, ep_row):  # type: ignore[no-untyped-def]
    """Force [N] at argument ``x`` [m] of a registered spring law (one the kernel does not
    write out: :func:`sbhm.elements.register_spring_law`), by a call of its compiled
    ``double packed_force(double x, double *ep_row)`` at ``address`` (``ei[e, CALLBACK]``)
    on the element's packed row."""
    sig = types.float64(types.int64, types.float64, ep_row)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        double = ir.DoubleType()
        fnty = ir.FunctionType(double, [double, ir.PointerType(double)])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        data = context.make_array(signature.args[2])(context, builder, args[2]).data
        return builder.call(fn, [args[1], data])

    return sig, codegen


def _rhs(t, u, v, pset, minv, ei, ep, tx, ty, delta, rate, force, acc):
    """Element deflections, rates, forces and node accelerations at time ``t``.

    ``u, v`` hold all nodes, base (index 0) included and already set; ``acc[0]`` is
    left for the caller (the base acceleration). The element laws are written out in
    this loop on purpose: a call per element costs numba several times the law itself.
    Laws (docs/physics.md §2, mirrored by :mod:`sbhm.elements`):
    spring-damper ``spring(d) + c r``; contact ``max(0, spring(d - gap) + c r)`` while
    ``d > gap``; strap ``min(0, -spring(-d - slack) + c r)`` while ``-d > slack``;
    crush absorbers by a return map on their permanent set (a constant crush force, or
    a load-stroke table: :func:`crushed_set`). The spring laws written out are linear and
    the two tables; any other spring code is a registered law, called through
    :func:`registered_spring_force`.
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
                if ei[e, SPRING] == CRUSH_TABLE:
                    off = ei[e, TABLE_OFFSET]
                    n = ei[e, TABLE_LENGTH]
                    p = crushed_set(k, d, pset[e], off, n, tx, ty)
                    stroke = tx[off + n - 1]
                    fc = ty[off + n - 1]
                else:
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
                    elif stype != SPRING_FORCE_TABLE and stype != SPRING_STIFFNESS_TABLE:
                        fs = registered_spring_force(ei[e, CALLBACK], x, ep[e])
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
rhs_inlined = njit(inline="always", error_model="numpy")(_rhs)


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
def switch_values(u, ei, ep, pset, t, sw, tx, ty):
    """Switching functions whose sign change marks a law changing branch (an absorber:
    the onset of crushing from its set, ``d - p - F_c(p)/k``)."""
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
            if ei[e, SPRING] == CRUSH_TABLE:
                fc = crush_table_force(pset[e], ei[e, TABLE_OFFSET], ei[e, TABLE_LENGTH], tx, ty)
            else:
                fc = ep[e, CRUSH_FORCE]
            elastic = fc / ep[e, STIFFNESS]
            s = d - pset[e] - elastic
            # while it crushes the set follows the deflection, so a step starts on the
            # switch: its round-off (either sign, ~1e-17 m) must not read as a new crossing,
            # which would cut every step of the crush to the event tolerance
            if abs(s) <= 1e-12 * (abs(d) + elastic):
                s = 0.0
            sw[e] = s
