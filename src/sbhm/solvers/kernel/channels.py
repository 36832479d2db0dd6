"""Channel bookkeeping of every solver: element and section forces, their peaks, the
elements' deflection ranges, stored samples and the divergence check (docs/physics.md §7)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def first_bad(u, v, acc, force):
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
def all_finite(u, v, acc):
    s = 0.0
    for i in range(u.shape[0]):
        s += u[i] * 0.0 + v[i] * 0.0 + acc[i] * 0.0
    return s == 0.0


@njit(cache=True, inline="always", error_model="numpy")
def track_value(c, f, t, peaks):
    if f > peaks[1, c]:
        peaks[1, c] = f
        peaks[2, c] = t
    if -f > peaks[3, c]:
        peaks[3, c] = -f
        peaks[4, c] = t


@njit(cache=True, error_model="numpy")
def section_aliases(S):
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
def own_sections(alias):
    """Indices of the sections that alias no element (those the loops sum and track)."""
    return np.nonzero(alias < 0)[0]


@njit(cache=True, inline="always", error_model="numpy")
def track(t, force, S, sections, chan, peaks, first):
    """Channel values and peaks at time ``t``: every element, and the sections listed in
    ``sections`` (``S @ F``; the fixed-step loops leave out aliased sections, see
    :func:`fill_aliases` and :func:`alias_peaks`).

    ``peaks`` rows: 0 initial, 1 max compression, 2 its time, 3 max tension (magnitude),
    4 its time. Compression and tension start at 0 at t = 0.
    """
    ne = force.shape[0]
    for e in range(ne):
        f = force[e]
        chan[e] = f
        if first:
            peaks[0, e] = f
        track_value(e, f, t, peaks)
    for i in range(sections.shape[0]):
        s = sections[i]
        a = 0.0
        for e in range(ne):
            a += S[s, e] * force[e]
        chan[ne + s] = a
        if first:
            peaks[0, ne + s] = a
        track_value(ne + s, a, t, peaks)


@njit(cache=True, inline="always", error_model="numpy")
def track_deflection(delta, drange):
    """Deflection range of every element: ``drange[0]`` the largest compression
    ``max(0, delta)`` [m], ``drange[1]`` the largest extension ``max(0, -delta)`` [m]
    (an absorber's used stroke is its largest compression)."""
    for e in range(delta.shape[0]):  # branch-free: max() compiles to one instruction each
        d = delta[e]
        drange[0, e] = max(drange[0, e], d)
        drange[1, e] = max(drange[1, e], -d)


@njit(cache=True, error_model="numpy")
def track_deflection_between(d0, r0, d1, r1, hh, drange):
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
def fill_aliases(chan, force, alias):
    """Channel values of the aliased sections: ``0.0 + force`` is bit for bit ``S @ F``
    for a row with a single 1 (a sum of a force and signed zeros)."""
    ne = force.shape[0]
    for s in range(alias.shape[0]):
        if alias[s] >= 0:
            chan[ne + s] = 0.0 + force[alias[s]]


@njit(cache=True, error_model="numpy")
def alias_peaks(peaks, alias, ne):
    """Copy the peaks of each aliased section from its element (see :func:`track`)."""
    for s in range(alias.shape[0]):
        e = alias[s]
        if e >= 0:
            peaks[0, ne + s] = 0.0 + peaks[0, e]
            for row in range(1, 5):
                peaks[row, ne + s] = peaks[row, e]


@njit(cache=True, inline="always", error_model="numpy")
def record(rec, row, u, v, acc, delta, chan):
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


@njit(cache=True, inline="always", error_model="numpy")
def track_chan(force, S, chan):
    ne = force.shape[0]
    for e in range(ne):
        chan[e] = force[e]
    for s in range(S.shape[0]):
        a = 0.0
        for e in range(ne):
            a += S[s, e] * force[e]
        chan[ne + s] = a
