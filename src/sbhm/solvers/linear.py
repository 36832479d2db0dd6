"""Tangent stiffness and damping matrices from packed arrays, for one run or many.

The one implementation of linearisation (docs/physics.md §2 laws, differentiated exactly):
:func:`sbhm.solvers.static.tangent_matrices` uses it for one model, and
:func:`sbhm.simulate_batch` for many parameter variants at once (rows = runs).
"""

from __future__ import annotations

import numpy as np

from sbhm.solvers import kernel as K


def _spring_tangent(x: np.ndarray, stype: int, k: np.ndarray, tx: np.ndarray, ty: np.ndarray, off: int, n: int) -> np.ndarray:
    """dF/dx [N/m] of a spring law at ``x`` (rows: runs); the table segment is chosen as
    the kernel's lookup does (right segment at a knot, end segments extrapolated)."""
    if stype == K.SPRING_LINEAR:
        return k
    xs = tx[off : off + n]
    j = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, n - 2)
    rows = np.arange(x.shape[0])
    y0 = ty[rows, off + j]
    slope = (ty[rows, off + j + 1] - y0) / (xs[j + 1] - xs[j])
    if stype == K.SPRING_FORCE_TABLE:
        return slope
    return y0 + slope * (x - xs[j]) + slope * x  # d/dx [k(x) x] = k(x) + k'(x) x


def packed_tangents(
    ei: np.ndarray,
    ep: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    u: np.ndarray,
    *,
    include_attachments: bool = True,
    probe: float = 0.0,
    closed: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Tangent stiffness ``K`` [N/m] and damping ``C`` [N s/m] of the free nodes.

    ``ep`` (runs, elements, 7), ``ty`` (runs, table points) and ``u`` (runs, nodes) are
    per run; ``ei`` and ``tx`` are shared. With ``closed`` every contact and strap counts
    as closed (its spring's tangent at the current penetration, at least 0); otherwise
    open ones drop out. ``probe`` shifts the deflection at which tangents are taken.
    Returns arrays of shape (runs, free nodes, free nodes).
    """
    runs, nn = u.shape
    Kf = np.zeros((runs, nn, nn))
    Cf = np.zeros((runs, nn, nn))
    for e in range(ei.shape[0]):
        lo, up, kind, stype, off, n = (int(v) for v in ei[e])
        if ep[0, e, 3] >= 0.0 and not include_attachments:  # acts only after settling
            continue
        d = u[:, lo] - u[:, up]
        k_lin, c = ep[:, e, 0], ep[:, e, 1]
        if kind == K.KIND_ABSORBER:
            k = k_lin
        elif kind == K.KIND_SPRING_DAMPER:
            k = _spring_tangent(d + probe, stype, k_lin, tx, ty, off, n)
        else:
            x = d - ep[:, e, 2] if kind == K.KIND_CONTACT else -d - ep[:, e, 2]
            on = np.full(runs, True) if closed else x > 0
            k = np.where(on, _spring_tangent(np.maximum(x, 0.0) + probe, stype, k_lin, tx, ty, off, n), 0.0)
            c = np.where(on, c, 0.0)
        for mat, val in ((Kf, k), (Cf, c)):
            mat[:, lo, lo] += val
            mat[:, up, up] += val
            mat[:, lo, up] -= val
            mat[:, up, lo] -= val
    return Kf[:, 1:, 1:], Cf[:, 1:, 1:]


def state_matrices(minv: np.ndarray, Kt: np.ndarray, Ct: np.ndarray) -> np.ndarray:
    """First-order system matrices ``[[0, I], [-M^-1 K, -M^-1 C]]`` [1/s], rows = runs;
    ``minv`` (runs, nodes) holds inverse masses with the base first."""
    runs, n, _ = Kt.shape
    A = np.zeros((runs, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -minv[:, 1:, None] * Kt
    A[:, n:, n:] = -minv[:, 1:, None] * Ct
    return A
