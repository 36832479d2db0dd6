"""Static equilibrium under gravity with the base at rest (docs/physics.md §4), and the
linearisation about it (tangent stiffness and damping matrices)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbhm.elements import ABSORBER_BY_CODE
from sbhm.errors import InputError
from sbhm.model import GRAVITY, Model
from sbhm.solvers import layout as L
from sbhm.solvers.packing import PackedModel, pack_model


@dataclass(frozen=True)
class Equilibrium:
    """Static state: node displacements ``u`` [m] (base first, 0) and absorber sets [m]."""

    u: np.ndarray
    pset: np.ndarray


def _residual(model: Model, u_free: np.ndarray, index: dict[str, int]) -> np.ndarray:
    u = np.concatenate([[0.0], u_free])
    r = np.array([-n.mass * GRAVITY for n in model.nodes])
    for el in model.elements:
        if el.after_settle:
            continue
        lo, up = index[el.lower], index[el.upper]
        f = el.force(u[lo] - u[up], 0.0, 0.0)
        if up > 0:
            r[up - 1] += f
        if lo > 0:
            r[lo - 1] -= f
    return r


def static_equilibrium(model: Model, packed: PackedModel | None = None) -> Equilibrium:
    """Solve the nonlinear static equations (elements attached ``after_settle`` excluded).

    The linear tangent solve at the unstressed state is the start; the compiled Newton
    solve (:func:`sbhm.solvers.kernel.static_newton`, tens of microseconds) finishes, and
    Powell's hybrid method (``scipy.optimize.root``) from several starts is the fallback
    when Newton does not converge; the residual is checked against the weight of the
    model. Raises :class:`InputError` if no equilibrium exists (e.g. a contact that can
    only open under gravity). ``packed`` is the model's :func:`pack_model` when the caller
    has it (a run packs its model once).
    """
    from sbhm.solvers import kernel as K

    index = {name: i for i, name in enumerate(model.node_names)}
    n = model.dof
    weight = model.total_mass * GRAVITY
    p = packed if packed is not None else pack_model(model)
    Kt, _ = tangent_matrices(model, np.zeros(n + 1), include_attachments=False, probe=1e-6, packed=p)
    try:
        guess = np.linalg.solve(Kt, -np.array([nd.mass * GRAVITY for nd in model.nodes]))
    except np.linalg.LinAlgError:
        guess = np.zeros(n)
    u_newton, converged = K.static_newton(np.concatenate([[0.0], guess]), p.minv, p.ei, p.ep, p.tx, p.ty, 1e-12 * weight, 50)
    best = None
    if converged:
        best = (u_newton[1:], float(np.max(np.abs(_residual(model, u_newton[1:], index)))))
    for start in (guess, np.zeros(n), 2 * guess):
        if best is not None and best[1] <= 1e-9 * weight:
            break
        from scipy.optimize import root  # imported here: scipy.optimize costs ~0.4 s at import

        sol = root(lambda x: _residual(model, x, index), start, method="hybr", options={"xtol": 1e-13})
        res = np.max(np.abs(_residual(model, sol.x, index)))
        if best is None or res < best[1]:
            best = (sol.x, res)
    assert best is not None
    if not best[1] <= 1e-7 * weight:
        raise InputError(
            f"model {model.name!r} has no static equilibrium under gravity "
            f"(residual {best[1]:.3g} N); check that every mass is supported"
        )
    u = np.concatenate([[0.0], best[0]])
    return Equilibrium(u, initial_sets(p.ei, p.ep[None], u[None], p.tx, p.ty[None])[0])


def initial_sets(ei: np.ndarray, ep: np.ndarray, u: np.ndarray, tx: np.ndarray, ty: np.ndarray) -> np.ndarray:
    """Permanent sets [m] of the crush absorbers that act at rest, at the static state
    ``u`` (rows: runs; ``ep`` (runs, elements, columns), ``ty`` (runs, table points),
    ``tx`` shared), by each absorber's own return map (``packed_set`` of
    :mod:`sbhm.absorbers`); 0 for every other element."""
    runs = u.shape[0]
    pset = np.zeros((runs, ei.shape[0]))
    for e in np.flatnonzero((ei[:, L.KIND] == L.KIND_ABSORBER) & (ep[0, :, L.T_ON] < 0)):
        d = u[:, ei[e, L.LOWER]] - u[:, ei[e, L.UPPER]]
        off, n = int(ei[e, L.TABLE_OFFSET]), int(ei[e, L.TABLE_LENGTH])
        law = ABSORBER_BY_CODE[int(ei[e, L.SPRING])]
        pset[:, e] = law.packed_set(d, ep[:, e], np.zeros(runs), tx[off : off + n], ty[:, off : off + n])  # type: ignore[attr-defined]
    return pset


def tangent_matrices(
    model: Model,
    u: np.ndarray,
    *,
    include_attachments: bool = True,
    probe: float = 0.0,
    closed: bool = True,
    packed: PackedModel | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Tangent stiffness ``K`` [N/m] and damping ``C`` [N s/m] of the free nodes at ``u``
    (all nodes, base first).

    With ``closed`` every contact and strap counts as closed (its spring's tangent at the
    current penetration, at least 0); otherwise open ones drop out. ``probe`` shifts the
    deflection at which tangents are taken (a compression probe helps unilateral laws
    at the unstressed state). See :func:`sbhm.solvers.linear.packed_tangents`; ``packed``
    as in :func:`static_equilibrium`.
    """
    from sbhm.solvers.linear import packed_tangents

    p = packed if packed is not None else pack_model(model)
    K, C = packed_tangents(
        p.ei, p.ep[None], p.tx, p.ty[None], np.asarray(u, dtype=float)[None],
        include_attachments=include_attachments, probe=probe, closed=closed,
    )
    return K[0], C[0]


def state_matrix(model: Model, u: np.ndarray, *, packed: PackedModel | None = None, **kwargs: bool) -> np.ndarray:
    """First-order system matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` [1/s] at ``u``."""
    from sbhm.solvers.linear import state_matrices

    p = packed if packed is not None else pack_model(model)
    K, C = tangent_matrices(model, u, packed=p, **kwargs)
    return state_matrices(p.minv[None], K[None], C[None])[0]
