"""Plain-Python reference of the fixed-step explicit Euler solver.

This is a deliberately straightforward loop: one Python step at a time, element forces
from the plain-Python laws (:meth:`sbhm.elements.Element.force`,
:meth:`sbhm.absorbers.Absorber.update_state`), base motion from
``excitation.evaluate(t)``. It is *not* optimised. It serves two purposes:

* the cross-check of the compiled kernel (:func:`sbhm.solvers.kernel.run_euler`): both
  integrate the same equations in the same order, so their peaks agree to rounding
  (``tests/test_reference.py``);
* the "straightforward pure-Python loop" baseline of ``benchmarks/run.py``.

Equations (docs/physics.md §1, §6). Node displacements ``u`` are positive upward, the base
(node 0) is driven kinematically. An element's deflection is
``delta = u[lower] - u[upper]`` (compression positive) and its force ``F`` (compression
positive) pushes its upper node up and its lower node down, so for a free node ``i``::

    m_i a_i = sum(F_e, upper(e) = i) - sum(F_e, lower(e) = i) - m_i g

Explicit (forward) Euler on ``[u, v]`` with step ``dt``, from window time
``t = -n_settle * dt`` (settling: gravity only, base at rest) to ``t = n_window * dt``;
step ``k`` is at ``t = (k - n_settle) * dt``::

    u <- u + dt * v_old,   v <- v + dt * a(t, u_old, v_old)

At every step time ``t`` the loop (exactly as the kernel does):

1. sets the base ``(u0, v0)`` from the excitation at ``t``;
2. computes every element force from ``(delta, rate, set)``; elements built with
   ``after_settle=True`` give no force for ``t < 0``;
3. advances the permanent set of every active crush absorber to the current deflection;
4. in the window (``t >= 0``) updates the peaks of every element and section;
5. unless it is the last step, takes the Euler step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sbhm.absorbers import Absorber
from sbhm.errors import DivergenceError
from sbhm.excitation import Excitation
from sbhm.model import GRAVITY, Model

#: peak rows, as in the kernel's ``_track`` and ``Result.peak_array``
PEAK_ROWS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")


def base_motion(excitation: Excitation, t: float) -> tuple[float, float, float]:
    """Base displacement [m], velocity [m/s] and acceleration [m/s^2] at time ``t`` [s]."""
    u0, v0, a0 = excitation.evaluate(np.asarray(t, dtype=float))
    return float(u0), float(v0), float(a0)


def node_index(model: Model) -> dict[str, int]:
    """Position of every node in the state vectors (base first)."""
    return {name: i for i, name in enumerate(model.node_names)}


def element_forces(
    model: Model, index: dict[str, int], t: float, u: list[float], v: list[float], sets: list[float]
) -> list[float]:
    """Force [N] of every element (model order) at time ``t`` for node states ``u, v``
    (base first, positions ``index``) and absorber sets ``sets`` [m]."""
    forces = []
    for e, element in enumerate(model.elements):
        if element.after_settle and t < 0.0:
            forces.append(0.0)  # not yet attached (roof, belt): acts from t = 0
            continue
        lo, up = index[element.lower], index[element.upper]
        delta = u[lo] - u[up]
        rate = v[lo] - v[up]
        forces.append(element.force(delta, rate, sets[e]))
    return forces


def accelerations(model: Model, index: dict[str, int], forces: list[float]) -> list[float]:
    """Accelerations [m/s^2] of the free nodes (base excluded) from the element forces."""
    net = [0.0] * len(model.node_names)
    for element, f in zip(model.elements, forces):
        net[index[element.upper]] += f  # pushes the upper node up
        net[index[element.lower]] -= f  # and the lower node down
    return [net[i] / node.mass - GRAVITY for i, node in enumerate(model.nodes, start=1)]


def section_forces(model: Model, forces: list[float]) -> list[float]:
    """Force [N] of every section: the sum of its elements' forces."""
    by_name = {element.name: f for element, f in zip(model.elements, forces)}
    return [sum(by_name[name] for name in section.elements) for section in model.sections]


def run_euler_reference(
    model: Model,
    excitation: Excitation,
    *,
    dt: float,
    n_settle: int,
    n_window: int,
    u_init: Any,
    v_init: Any,
    p_init: Any = None,
) -> dict[str, Any]:
    """Integrate ``model`` with explicit Euler in plain Python (see the module docstring).

    Parameters
    ----------
    model : Model
    excitation : Excitation
        Anything with ``evaluate(t) -> (u0, v0, a0)`` (base motion; at rest for ``t < 0``).
    dt : float
        Step [s].
    n_settle, n_window : int
        Steps before ``t = 0`` (settling) and in the window.
    u_init, v_init : array_like
        Initial displacements [m] and velocities [m/s] of all nodes, base first.
    p_init : array_like, optional
        Initial permanent sets [m] per element (crush absorbers; others ignored); default 0.

    Returns
    -------
    dict
        ``peaks``: array (5, elements + sections), rows ``PEAK_ROWS`` (initial force, max
        compression, its time, max tension as a magnitude, its time; compression and
        tension start at 0 at t = 0), columns the elements then the sections, as
        ``Result.peak_array``. ``elements``/``sections``: the same as ``{name: {row: value}}``.
        ``u``, ``v``: final node state (base first); ``pset``: final sets [m];
        ``t``: final time [s]; ``steps``: number of steps taken.

    Raises
    ------
    DivergenceError
        When the state becomes non-finite.
    """
    names = model.node_names
    elements = model.elements
    ne, ns = len(elements), len(model.sections)
    u = [float(x) for x in np.asarray(u_init, dtype=float)]
    v = [float(x) for x in np.asarray(v_init, dtype=float)]
    if len(u) != len(names) or len(v) != len(names):
        raise ValueError(f"u_init and v_init need {len(names)} values (base first: {', '.join(names)})")
    sets = [0.0] * ne if p_init is None else [float(x) for x in np.asarray(p_init, dtype=float)]
    index = node_index(model)
    peaks = np.zeros((5, ne + ns))
    n_total = n_settle + n_window
    t = -n_settle * dt
    for k in range(n_total + 1):
        t = (k - n_settle) * dt
        # 1. base motion (node 0 is driven)
        u[0], v[0], _ = base_motion(excitation, t)
        # 2. forces and accelerations
        forces = element_forces(model, index, t, u, v, sets)
        acc = accelerations(model, index, forces)
        if not all(math.isfinite(x) for x in u + v + acc + forces):
            bad = next((el.name for el, f in zip(elements, forces) if not math.isfinite(f)), "the model state")
            raise DivergenceError(t, bad)
        # 3. crush absorbers: the set follows the deflection (this step's force already
        #    used the return map, so the set is the one that force implied)
        for e, element in enumerate(elements):
            law = element.law
            if isinstance(law, Absorber) and not (element.after_settle and t < 0.0):
                delta = u[index[element.lower]] - u[index[element.upper]]
                sets[e] = law.update_state(delta, sets[e])
        # 4. peaks over the window, at every step
        if k >= n_settle:
            channels = forces + section_forces(model, forces)
            for c, f in enumerate(channels):
                if k == n_settle:
                    peaks[0, c] = f
                if f > peaks[1, c]:
                    peaks[1, c], peaks[2, c] = f, t
                if -f > peaks[3, c]:
                    peaks[3, c], peaks[4, c] = -f, t
        if k == n_total:
            break
        # 5. explicit Euler step of the free nodes, from the old state
        for i in range(1, len(names)):
            u[i], v[i] = u[i] + dt * v[i], v[i] + dt * acc[i - 1]

    def table(columns: range, labels: tuple[str, ...]) -> dict[str, dict[str, float]]:
        return {n: {row: float(peaks[r, c]) for r, row in enumerate(PEAK_ROWS)} for n, c in zip(labels, columns)}

    return {
        "peaks": peaks,
        "elements": table(range(ne), tuple(el.name for el in elements)),
        "sections": table(range(ne, ne + ns), tuple(s.name for s in model.sections)),
        "u": np.array(u),
        "v": np.array(v),
        "pset": np.array(sets),
        "t": t,
        "steps": n_total,
    }


__all__ = ["PEAK_ROWS", "accelerations", "base_motion", "element_forces", "node_index", "run_euler_reference", "section_forces"]
