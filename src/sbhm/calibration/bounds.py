"""What no table can do: the least peak force a section must carry under a base motion.

Whatever the characteristics below and above it, the force through a section that carries
a mass ``m`` (the masses above the cut; docs/physics.md §3) must give that mass the base's
velocity change: with ``F`` the section force (compression positive, weight included) and
``v_c`` the velocity of the mass's centre, ``m dv_c/dt = F - m g``. A peak force ``F_max``
lets the mass accelerate at no more than ``a = F_max / m - g``, so the fastest it can follow
the base (velocity ``v_b(t)``, the base at rest before ``t = 0``) is

    v(t) = min over s <= t of [v_b(s) + a (t - s)]

(accelerate at ``a`` whenever it lags, move with the base once it has caught up), and the
base then runs ahead of the mass by at most ``D(a) = max_t of integral_0^t (v_b - v) dt``.
:func:`least_peak_force` inverts this: the least ``F_max`` for which the travel of the base
relative to the mass's centre stays within ``travel``. An ideal force limiter (the force
jumps to ``F_max`` at once and stays there until the mass has caught up) reaches the bound;
any spring–damper chain, whatever its tables, carries more.

For a base accelerating at a constant ``A`` to ``dV`` (then moving on at ``dV``) it gives
``a = dV**2 / (2 D + dV**2 / A)`` in closed form (tested). The bound explains, in
docs/validation.md, why no SBHM table set reaches the published thoracolumbar forces of a
human body model: its lumbar section carries 42.4 kg.
"""

from __future__ import annotations

import math

import numpy as np

from sbhm.errors import InputError
from sbhm.excitation import Excitation
from sbhm.model import GRAVITY


def travel_at(excitation: Excitation, acceleration: float, duration: float, dt: float = 1e-5) -> float:
    """Largest travel [m] of the base ahead of a mass that accelerates at no more than
    ``acceleration`` [m/s²] (gravity excluded) and follows the base as closely as it can,
    over ``[0, duration]`` s sampled every ``dt`` s (module docstring)."""
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    _, vb, _ = excitation.evaluate(t)
    v = acceleration * t + np.minimum.accumulate(vb - acceleration * t)
    v = np.minimum(v, vb)
    gap = np.concatenate([[0.0], np.cumsum(0.5 * ((vb - v)[1:] + (vb - v)[:-1]) * dt)])
    return float(gap.max())


def least_peak_force(excitation: Excitation, mass: float, travel: float, duration: float, dt: float = 1e-5) -> float:
    """The least peak force [N] (weight included) a section carrying ``mass`` [kg] must
    transmit for the base motion to move that mass with the base while the base runs at
    most ``travel`` [m] ahead of its centre, over ``duration`` [s] (module docstring)."""
    if not (math.isfinite(mass) and mass > 0):
        raise InputError(f"mass [kg] must be a finite number > 0, got {mass!r}")
    if not (math.isfinite(travel) and travel > 0):
        raise InputError(f"travel [m] must be a finite number > 0, got {travel!r}")
    lo, hi = 0.0, 1.0
    while travel_at(excitation, hi, duration, dt) > travel:
        hi *= 2.0
        if hi > 1e7:
            raise InputError("least_peak_force: the travel is too small for any acceleration below 1e7 m/s^2")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if travel_at(excitation, mid, duration, dt) > travel:
            lo = mid
        else:
            hi = mid
    return mass * (hi + GRAVITY)


__all__ = ["least_peak_force", "travel_at"]
