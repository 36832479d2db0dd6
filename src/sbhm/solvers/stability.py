"""Explicit stability bound of the fixed-step solvers for the linearised system."""

from __future__ import annotations

import numpy as np

from sbhm.model import Model
from sbhm.solvers.static import state_matrix

TOL = 1e-12  # accepted growth |R| - 1 per step (round-off level)


def _rk4_amplification(z: np.ndarray) -> np.ndarray:
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def stable_steps(A: np.ndarray, method: str) -> np.ndarray:
    """Largest stable step [s] of each system matrix in ``A`` (runs, n, n).

    The step is the largest ``h`` with ``|R(h lambda)| <= 1`` for every eigenvalue
    ``lambda`` (to ``1 + TOL``, round-off), ``R`` the method's amplification: ``1 + z``
    for Euler, solved in closed form (``h = -2 Re(lambda) / |lambda|^2`` but for ``TOL``);
    the degree-4 Taylor polynomial for RK4, found by bisection along each eigenvalue's ray.
    Explicit Euler is never strictly stable on an undamped mode (damping ratio below
    1e-9, or lost in round-off): it grows its amplitude by ``sqrt(1 + (h w)^2)`` per
    step, so such a mode bounds the step at ``h w <= 0.1`` (at most 0.5 % growth per
    step) instead. Modes that grow by themselves (a physically unstable model) bound no
    step: such a run is reported when it diverges. ``inf`` where nothing bounds the step.
    """
    lam = np.linalg.eigvals(A)  # (runs, n)
    mag = np.abs(lam)
    # modes that grow by themselves (a physically unstable model) bound no step
    counts = (mag >= 1e-9) & (lam.real <= 1e-9 * mag)
    undamped = counts & (lam.real >= -1e-9 * mag) if method == "euler" else np.zeros_like(counts)
    safe = np.where(counts, mag, 1.0)
    if method == "euler":
        # |1 + h lambda| <= 1 + TOL: h^2 |lambda|^2 + 2 h Re(lambda) - (2 TOL + TOL^2) <= 0
        c = 2.0 * TOL + TOL * TOL
        re = lam.real / safe
        lo = (-re + np.sqrt(re * re + c)) / safe
    else:
        lo = np.zeros_like(mag)
        hi = 10.0 / safe
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            ok = _rk4_amplification(mid * lam) <= 1.0 + TOL
            lo = np.where(ok, mid, lo)
            hi = np.where(ok, hi, mid)
    bound = np.where(undamped, 0.1 / safe, lo)
    return np.where(counts, bound, np.inf).min(axis=1)


def stable_step(model: Model, u_eq: np.ndarray, method: str) -> float:
    """Largest stable step [s] of ``model`` linearised at ``u_eq``, every contact and strap
    taken as closed (see :func:`stable_steps`)."""
    return float(stable_steps(state_matrix(model, u_eq, closed=True)[None], method)[0])
