"""Tangent stiffness and damping matrices from packed arrays, for one run or many.

The one implementation of linearisation (docs/physics.md §2 laws, differentiated exactly by
each law's ``packed_tangent`` declaration):
:func:`sbhm.solvers.static.tangent_matrices` uses it for one model, and
:func:`sbhm.simulate_batch` for many parameter variants at once (rows = runs).
"""

from __future__ import annotations

import numpy as np

from sbhm.elements import LAW_BY_KIND, SPRING_BY_CODE
from sbhm.solvers import layout as L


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

    ``ep`` (runs, elements, columns), ``ty`` (runs, table points) and ``u`` (runs, nodes)
    are per run; ``ei`` and ``tx`` are shared. Each element's tangent comes from its law's
    ``packed_tangent`` declaration (:mod:`sbhm.elements`): with ``closed`` every contact
    and strap counts as closed (its spring's tangent at the current penetration, at least
    0); otherwise open ones drop out. ``probe`` shifts the argument at which spring
    tangents are taken. Returns arrays of shape (runs, free nodes, free nodes).
    """
    runs, nn = u.shape
    Kf = np.zeros((runs, nn, nn))
    Cf = np.zeros((runs, nn, nn))
    for e in range(ei.shape[0]):
        lo, up, kind, stype, off, n = (int(ei[e, c]) for c in (L.LOWER, L.UPPER, L.KIND, L.SPRING, L.TABLE_OFFSET,
                                                                L.TABLE_LENGTH))
        if ep[0, e, L.T_ON] >= 0.0 and not include_attachments:  # acts only after settling
            continue
        law = LAW_BY_KIND[kind]
        spring = None if kind == L.KIND_ABSORBER else SPRING_BY_CODE[stype]
        k, c = law.packed_tangent(  # type: ignore[attr-defined]
            u[:, lo] - u[:, up], ep[:, e], spring, tx[off : off + n], ty[:, off : off + n], closed=closed, probe=probe
        )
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
