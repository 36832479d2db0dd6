"""Step bounds of the fixed-step solvers over a whole run (docs/physics.md §6).

A fixed step ``h`` multiplies each mode ``lambda`` of the linearised system by the
method's amplification ``R(h lambda)`` per step (``1 + z`` for explicit Euler, the
degree-4 Taylor polynomial for RK4). Over a run of ``n`` steps a mode grows by
``|R|^n``; the bound here is the largest ``h`` with ``|R(h lambda)|^n <= 1 + GROWTH``
(1 %) for every mode, with ``n = T / h + 1`` for a run of ``T`` seconds (settling
included), so that it holds for the run's own number of steps. An undamped mode under
Euler grows by ``(1 + h^2 w^2)^(1/2)`` per step [1]: over ``n`` steps that is
``(1 + h^2 w^2)^(n/2)``, which bounds ``h`` near ``2 ln(1.01) / (T w^2)``, far below the
per-step rule ``h w <= 0.1`` (``e^250`` over 50 000 steps).

The modes come from every configuration the run can reach, not only the static point
(:func:`reach_matrices`): the static linearisation; and every law at the stiffest slope
it can reach (the largest tangent of a table over its knots and the static and unstressed
deflections, end segments extrapolated; an absorber's elastic or bottoming stiffness,
whichever is larger), with each subset of contacts, straps and absorbers open (an open
contact or strap has neither stiffness nor damping; a crushing absorber keeps its
damping), e.g. the seat ringing on its mount after the body has lifted off. A stiffness
table's tangent keeps rising past its last knot, so no a-priori bound covers every
deflection: :func:`reached_bound` takes the deflection ranges a run reached
(``Result.deflection_array``) to check it afterwards.

References
----------
1. E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*,
   2nd ed., Springer 1993, §II.2 and §IV.2 (stability functions of explicit Runge–Kutta
   methods: ``R(z) = 1 + z`` for explicit Euler, ``sum z^k / k!, k <= 4`` for RK4).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from sbhm.elements import SPRING_BY_CODE
from sbhm.errors import InputError
from sbhm.model import Model
from sbhm.solvers import kernel as K
from sbhm.solvers import layout as L
from sbhm.solvers.linear import state_matrices
from sbhm.solvers.packing import PackedModel, pack_model
from sbhm.solvers.static import state_matrix

GROWTH = 0.01  # largest accepted amplitude growth of any mode over a run (1 %)
TOL = 1e-12  # accepted growth per step |R| - 1 of the never-growing bound (round-off level)
#: up to this many contacts, straps and absorbers every open/closed subset is a
#: configuration; beyond it: all closed, all open, and each one open alone
MAX_ENUMERATED = 6


def _rk4_amplification(z: np.ndarray) -> np.ndarray:
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def _mode_steps(lam: np.ndarray, method: str, run_time: float) -> np.ndarray:
    """Largest step [s] of each eigenvalue ``lam`` [1/s] (``inf`` where none bounds it)."""
    mag = np.abs(lam)
    # modes that grow by themselves (a physically unstable model) and rigid-body modes
    # (lambda = 0) bound no step: such a run is reported when it diverges
    counts = (mag >= 1e-9) & (lam.real <= 1e-9 * mag)
    safe = np.where(counts, mag, 1.0)
    re = np.where(counts, lam.real, -1.0)
    log_growth = math.log1p(GROWTH)
    if method == "euler":
        if math.isinf(run_time):
            # |1 + h lambda| <= 1 + TOL: h^2 |lambda|^2 + 2 h Re(lambda) - (2 TOL + TOL^2) <= 0
            allowance = 2.0 * TOL + TOL * TOL
            r = re / safe
            h = (-r + np.sqrt(r * r + allowance)) / safe
        else:
            # n/2 ln|1 + h lambda|^2 <= ln(1 + GROWTH) with n = T/h + 1; since ln(1 + x) <= x
            # it holds when (T + h)(2 Re(lambda) + h |lambda|^2) <= 2 ln(1 + GROWTH): the
            # positive root of m^2 h^2 + B h + C = 0, written without cancellation
            m2 = safe * safe
            b = 2.0 * re + run_time * m2
            c = 2.0 * re * run_time - 2.0 * log_growth  # < 0
            root = np.sqrt(b * b - 4.0 * m2 * c)
            h = np.where(b > 0, -2.0 * c / np.where(b > 0, b + root, 1.0), (root - b) / (2.0 * m2))
    elif method == "rk4":
        lo = np.zeros_like(mag)
        hi = 10.0 / safe
        z = np.where(counts, lam, -1.0) / safe  # unit ray
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            amp = _rk4_amplification(mid * safe * z)
            if math.isinf(run_time):
                ok = amp <= 1.0 + TOL
            else:
                with np.errstate(divide="ignore"):
                    ok = (run_time / mid + 1.0) * np.log(amp) <= log_growth
            lo = np.where(ok, mid, lo)
            hi = np.where(ok, hi, mid)
        h = lo
    else:
        raise InputError(f"method must be euler or rk4 for a step bound, got {method!r}")
    return np.where(counts, np.maximum(h, 0.0), np.inf)


def stable_steps(A: np.ndarray, method: str, run_time: float = math.inf) -> np.ndarray:
    """Largest stable step [s] of each system matrix in ``A`` (..., n, n).

    ``run_time`` [s]: the run's length, settling included; the step keeps every mode's
    growth over the run's ``T / h + 1`` steps below ``GROWTH`` (module docstring). The
    default ``inf`` asks for no growth at all (``|R| <= 1``, to ``TOL``): explicit Euler's
    ``h <= -2 Re(lambda) / |lambda|^2``, 0 on an undamped mode. ``inf`` where no mode
    bounds the step.
    """
    lam = np.linalg.eigvals(A)
    return _mode_steps(lam, method, run_time).min(axis=-1)


def stable_step(model: Model, u_eq: np.ndarray, method: str, run_time: float = math.inf) -> float:
    """Largest stable step [s] of ``model`` linearised at ``u_eq`` only, every contact and
    strap taken as closed (see :func:`stable_steps`; :func:`run_bound` covers a run)."""
    return float(stable_steps(state_matrix(model, u_eq, closed=True)[None], method, run_time)[0])


# --------------------------------------------------------------------------- configurations


def _tangents(
    ei: np.ndarray, ep: np.ndarray, tx: np.ndarray, ty: np.ndarray, u_eq: np.ndarray, ranges: np.ndarray | None, *, stiffest: bool
) -> np.ndarray:
    """Tangent [N/m] of every element (runs, elements): at the static state ``u_eq``
    (contacts and straps taken closed), or with ``stiffest`` the largest it can reach
    over its table's knots, the unstressed and static deflections and ``ranges``."""
    runs = u_eq.shape[0]
    out = np.zeros((runs, ei.shape[0]))
    for e in range(ei.shape[0]):
        lower, upper, kind, stype, off, n = (int(v) for v in ei[e, : L.CALLBACK])
        if kind == K.KIND_ABSORBER:
            k = ep[:, e, L.STIFFNESS]
            out[:, e] = np.maximum(k, ep[:, e, L.BOTTOMING]) if stiffest else k
            continue
        xs = tx[off : off + n]
        knots_lo, knots_hi = (min(xs[0], 0.0), xs[-1]) if n else (0.0, 0.0)
        d_eq = u_eq[:, lower] - u_eq[:, upper]
        if kind == K.KIND_SPRING_DAMPER:
            lo = hi = d_eq
            if stiffest:
                lo = np.minimum(knots_lo, d_eq)
                hi = np.maximum(knots_hi, np.maximum(d_eq, 0.0))
                if ranges is not None:
                    lo = np.minimum(lo, -ranges[:, 1, e])
                    hi = np.maximum(hi, ranges[:, 0, e])
        else:  # contact (x = d - gap) or strap (x = -d - slack): acts for x > 0
            offset = ep[:, e, L.OFFSET]
            x_eq = np.maximum(d_eq - offset if kind == K.KIND_CONTACT else -d_eq - offset, 0.0)
            lo = hi = x_eq
            if stiffest:
                lo = np.zeros(runs)
                hi = np.maximum(knots_hi, x_eq)
                if ranges is not None:
                    reached = ranges[:, 0, e] if kind == K.KIND_CONTACT else ranges[:, 1, e]
                    hi = np.maximum(hi, reached - offset)
        out[:, e] = SPRING_BY_CODE[stype].max_tangent(ep[:, e], xs, ty[:, off : off + n], lo, hi)  # type: ignore[attr-defined]
    return out


def _open_masks(openable: list[int], ne: int) -> np.ndarray:
    """Configurations (configs, elements): True where the element is open."""
    m = len(openable)
    if m <= MAX_ENUMERATED:
        choices = list(itertools.product((False, True), repeat=m))
    else:
        choices = [(False,) * m, (True,) * m] + [tuple(i == j for i in range(m)) for j in range(m)]
    masks = np.zeros((len(choices), ne), dtype=bool)
    for c, choice in enumerate(choices):
        masks[c, openable] = choice
    return masks


def reach_matrices(
    minv: np.ndarray,
    ei: np.ndarray,
    ep: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    u_eq: np.ndarray,
    ranges: np.ndarray | None = None,
) -> np.ndarray:
    """System matrices [1/s] of the configurations a run can reach, (runs, configs, 2n, 2n).

    Packed arrays as :func:`sbhm.solvers.linear.packed_tangents` takes them (``minv``,
    ``ep``, ``ty``, ``u_eq`` per run). The static linearisation (every contact and strap
    closed; left out where it equals the all-closed stiffest configuration, as in linear
    models), and the configurations that put every law at its stiffest reachable slope,
    each subset of contacts, straps and absorbers open (module docstring). ``ranges``
    (runs, 2, elements): the largest compression and extension [m] each element reached,
    added to the deflections over which the slopes are taken.
    """
    runs, nn = u_eq.shape
    ne = ei.shape[0]
    kinds = ei[:, 2]
    k_static = _tangents(ei, ep, tx, ty, u_eq, None, stiffest=False)
    k_max = _tangents(ei, ep, tx, ty, u_eq, ranges, stiffest=True)
    masks = _open_masks([e for e in range(ne) if kinds[e] != K.KIND_SPRING_DAMPER], ne)  # masks[0]: all closed
    keeps_damping = kinds == K.KIND_ABSORBER  # a crushing absorber still damps
    k = np.where(masks[None], 0.0, k_max[:, None, :])
    if not np.array_equal(k_static, k_max):  # else the static point is the all-closed configuration
        masks = np.concatenate([np.zeros((1, ne), bool), masks])
        k = np.concatenate([k_static[:, None, :], k], axis=1)
    c = np.where(masks[None] & ~keeps_damping[None, None], 0.0, ep[:, None, :, 1])
    B = np.zeros((ne, nn))  # incidence: element e pulls its lower node down, its upper up
    B[np.arange(ne), ei[:, 0]] += 1.0
    B[np.arange(ne), ei[:, 1]] -= 1.0
    B = B[:, 1:]  # free nodes only (the base is driven)
    Kc = np.einsum("rce,ei,ej->rcij", k, B, B)
    Cc = np.einsum("rce,ei,ej->rcij", c, B, B)
    configs, n = masks.shape[0], nn - 1
    A = state_matrices(np.repeat(minv, configs, axis=0), Kc.reshape(-1, n, n), Cc.reshape(-1, n, n))
    return A.reshape(runs, configs, 2 * n, 2 * n)


def run_bounds(
    minv: np.ndarray,
    ei: np.ndarray,
    ep: np.ndarray,
    tx: np.ndarray,
    ty: np.ndarray,
    u_eq: np.ndarray,
    method: str,
    run_time: float,
    ranges: np.ndarray | None = None,
) -> np.ndarray:
    """Largest step [s] of each run (runs,) over every configuration of
    :func:`reach_matrices`, the growth over ``run_time`` [s] kept below ``GROWTH``."""
    A = reach_matrices(minv, ei, ep, tx, ty, u_eq, ranges)
    return stable_steps(A, method, run_time).min(axis=1)


def run_bound(
    model: Model | PackedModel, u_eq: np.ndarray, method: str, run_time: float, ranges: np.ndarray | None = None
) -> float:
    """:func:`run_bounds` of one model (or its packed arrays) at its static state ``u_eq``
    (all nodes, base first); ``ranges`` (2, elements) as ``Result.deflection_array``."""
    p = model if isinstance(model, PackedModel) else pack_model(model)
    r = None if ranges is None else np.asarray(ranges, dtype=float)[None]
    return float(run_bounds(p.minv[None], p.ei, p.ep[None], p.tx, p.ty[None], np.asarray(u_eq, float)[None], method, run_time, r)[0])


def reached_bound(packed: PackedModel, u_eq: np.ndarray, method: str, run_time: float, ranges: np.ndarray) -> float:
    """The step bound [s] after a run that reached the deflection ``ranges`` (2, elements;
    ``Result.deflection_array``): :func:`run_bound` with those ranges where they took some
    law to a stiffer slope than the a-priori bound assumed, else ``inf`` (nothing new)."""
    p = packed
    u = np.asarray(u_eq, dtype=float)[None]
    r = np.asarray(ranges, dtype=float)[None]
    before = _tangents(p.ei, p.ep[None], p.tx, p.ty[None], u, None, stiffest=True)
    after = _tangents(p.ei, p.ep[None], p.tx, p.ty[None], u, r, stiffest=True)
    if not np.any(after > before):
        return math.inf
    return float(run_bounds(p.minv[None], p.ei, p.ep[None], p.tx, p.ty[None], u, method, run_time, r)[0])


def floor_digits(x: float, digits: int = 3) -> float:
    """``x`` rounded down to ``digits`` significant digits, so that the printed step bound
    (``f"{value:.3g}"`` for 3 digits) can be passed back without being refused."""
    if not (math.isfinite(x) and x > 0):
        return x
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    value = math.floor(x / scale) * scale
    while float(f"{value:.{digits}g}") > x:
        value -= scale
    return float(f"{value:.{digits}g}")


def check_step(step: float, bound: float, method: str, what: str, run_time: float) -> None:
    """Raise :class:`InputError` if ``step`` [s] exceeds ``bound`` [s] for ``what`` (e.g.
    ``"model 'sbhm'"``) over a run of ``run_time`` [s]."""
    if step > bound:
        raise InputError(
            f"dt = {step:g} s is above the stability bound of {method} for {what} over this {run_time:g} s run "
            f"(every law at its stiffest slope, contacts open and closed, growth below {GROWTH:.0%} over the run): "
            f"the largest stable step is {floor_digits(bound):.3g} s; use a smaller dt or solver='adaptive'"
        )
