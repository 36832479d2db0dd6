"""Dynamic Response Index, DRI_z (Stech & Payne 1969; docs/criteria.md).

The spine is a single-degree-of-freedom spring-mass-damper driven by the seat::

    x'' + 2 zeta omega x' + omega^2 x = a(t),      omega = 52.9 rad/s, zeta = 0.224
    DRI = omega^2 * x_max / g

Conventions
-----------
* ``a(t)`` [m/s^2] is the **upward** acceleration of the seat (or base, or any body
  point), **gravity excluded**: 0 at rest, ``-g`` in free fall — exactly the node
  accelerations of :class:`sbhm.Result` and the base acceleration of the excitations.
  (A measured accelerometer at rest reads +1 g; remove that offset first.)
* ``x`` [m] is the spinal **compression**, positive when the spine shortens; an upward
  seat acceleration compresses it.
* ``initial="rest"`` (default, the convention of the published limits): ``x(t0) = 0``,
  ``x'(t0) = 0``, and the input is ``a(t)`` as given. A body at rest has DRI 0.
* ``initial="1g"``: the model carries its weight. The input is ``a(t) + g`` and it
  starts from the static compression ``x(t0) = g/omega^2``, ``x'(t0) = 0``, so the
  compression history is the total one (a body at rest stays at ``g/omega^2``, DRI 1;
  free fall unloads it to 0). Because the model is linear, this history is exactly the
  ``"rest"`` one plus ``g/omega^2``, and ``value`` is exactly the ``"rest"`` DRI + 1.
  :meth:`DriResult.criterion` always compares the rest-convention DRI (``value - 1``
  here) with the limit.

Integration
-----------
Exact for a **piecewise-linear** input (first-order hold between the samples): the
equation is written as one complex first-order mode ``z' = p z + a`` with
``p = -zeta omega + i omega_d``, ``omega_d = omega sqrt(1 - zeta^2)``, ``x = Im(z)/omega_d``,
``x' = Im(p z)/omega_d``, and stepped with its exact solution over each interval::

    z_{k+1} = e^{p h} z_k + h (phi1 - phi2) a_k + h phi2 a_{k+1}
    phi1 = (e^{ph} - 1)/(ph),   phi2 = (e^{ph} - 1 - ph)/(ph)^2

(``scipy.signal.lfilter`` for uniform steps, equal to 1e-8 relative; a loop otherwise). The peak is then
refined between the samples next to the largest sample with the same exact solution
(the root of ``x' = 0``), so ``value`` is the maximum of the continuous response, not
only of the samples; ``compression`` holds the samples.

Limits
------
* 17.7 — NATO STANAG 4569 / AEP-55 Vol. 2 (~10 % risk of AIS 2+ spinal injury).
* 18 — MIL-S-9479 (USAF ejection seats, ~5 % risk).

Reference: Stech E.L., Payne P.R. (1969), Dynamic models of the human body,
AMRL-TR-66-157, Aerospace Medical Research Laboratory, Wright-Patterson AFB.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy import optimize as _optimize
from scipy import signal as _signal

from sbhm._checks import finite, series, time_column
from sbhm.criteria.limits import Criterion
from sbhm.errors import InputError

#: Natural frequency of the DRI model [rad/s] (Stech & Payne 1969).
DRI_OMEGA = 52.9
#: Damping ratio of the DRI model [-] (Stech & Payne 1969).
DRI_ZETA = 0.224
#: Standard gravity [m/s^2] (same value as sbhm.GRAVITY).
G = 9.80665

#: DRI limit of NATO STANAG 4569 / AEP-55 Vol. 2 (~10 % risk of serious spinal injury).
DRI_LIMIT_STANAG_4569 = 17.7
DRI_SOURCE_STANAG_4569 = "NATO STANAG 4569 / AEP-55 Vol. 2: DRI 17.7 (~10 % risk of serious spinal injury)"
#: DRI limit of MIL-S-9479 (ejection seats, ~5 % risk).
DRI_LIMIT_MIL_S_9479 = 18.0
DRI_SOURCE_MIL_S_9479 = "MIL-S-9479 (ejection seats): DRI 18 (~5 % risk of spinal injury)"

Initial = Literal["rest", "1g"]


@dataclass(frozen=True, eq=False)
class DriResult:
    """DRI of one acceleration history.

    Attributes
    ----------
    value : float
        ``omega^2 x_max / g`` [-], ``x_max`` the maximum of the continuous response
        (refined between samples). With ``initial="1g"`` it includes the 1 g static part.
    time_s : float
        Time [s] of the maximum compression (refined between samples).
    compression : numpy.ndarray
        Spinal compression ``x`` [m] at the input samples, compression positive.
    time : numpy.ndarray
        The input times [s].
    initial : str
        ``"rest"`` or ``"1g"`` (baseline convention, see the module docstring).
    """

    value: float
    time_s: float
    compression: np.ndarray = field(repr=False)
    time: np.ndarray = field(repr=False)
    initial: str = "rest"

    @property
    def rest_value(self) -> float:
        """The DRI in the rest convention (the one the limits use): ``value`` less 1 for ``"1g"``."""
        return self.value - 1.0 if self.initial == "1g" else self.value

    def criterion(self, limit: float = DRI_LIMIT_STANAG_4569, source: str | None = None) -> Criterion:
        """``Criterion`` named ``dri``: the rest-convention DRI against ``limit``.

        ``limit`` defaults to 17.7 (STANAG 4569 / AEP-55); pass
        :data:`DRI_LIMIT_MIL_S_9479` for ejection seats. ``source`` defaults to the
        matching citation for those two values.
        """
        if source is None:
            if limit == DRI_LIMIT_STANAG_4569:
                source = DRI_SOURCE_STANAG_4569
            elif limit == DRI_LIMIT_MIL_S_9479:
                source = DRI_SOURCE_MIL_S_9479
            else:
                source = "user limit"
        return Criterion.make("dri", self.rest_value, limit, "", source, time_s=self.time_s)


def _phi(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``phi1 = (e^w - 1)/w`` and ``phi2 = (e^w - 1 - w)/w^2`` without cancellation."""
    w = np.asarray(w, dtype=complex)
    phi1 = np.empty_like(w)
    phi2 = np.empty_like(w)
    small = np.abs(w) < 0.1
    ws = w[small]
    # Taylor series: phi1 = sum w^k/(k+1)!, phi2 = sum w^k/(k+2)!; the first omitted
    # term, |w|^14/15!, is < 1e-26 at |w| < 0.1.
    s1 = np.zeros_like(ws)
    s2 = np.zeros_like(ws)
    term = np.ones_like(ws)
    for k in range(14):
        s1 += term / math.factorial(k + 1)
        s2 += term / math.factorial(k + 2)
        term = term * ws
    phi1[small] = s1
    phi2[small] = s2
    wl = w[~small]
    em1 = np.expm1(wl)
    phi1[~small] = em1 / wl
    phi2[~small] = (em1 - wl) / (wl * wl)
    return phi1, phi2


def _modal_state(x0: float, v0: float, zeta_omega: float, omega_d: float) -> complex:
    """Complex mode ``z`` with ``Im(z)/omega_d = x0`` and ``Im(p z)/omega_d = v0``."""
    return complex(v0 + zeta_omega * x0, omega_d * x0)


def dri(
    acceleration: Any,
    time: Any,
    *,
    initial: Initial = "rest",
    omega: float = DRI_OMEGA,
    zeta: float = DRI_ZETA,
) -> DriResult:
    """Dynamic Response Index of an upward acceleration history.

    Parameters
    ----------
    acceleration : array
        Upward acceleration [m/s^2] of the seat (or any point), gravity excluded (0 at
        rest), at least 2 samples. Linear between samples.
    time : array
        Times [s], strictly increasing (uniform or not), same length.
    initial : "rest" or "1g"
        Baseline: start from 0 with the input as given (default), or from the 1 g static
        compression with ``g`` added to the input (see the module docstring).
    omega, zeta : float
        Model constants; the defaults are Stech & Payne's (52.9 rad/s, 0.224).

    Returns
    -------
    DriResult
    """
    a = series("DRI: acceleration [m/s^2]", acceleration, min_samples=2)
    t = time_column(time, a.size, "DRI")
    w = finite("DRI: omega [rad/s]", omega, minimum=0.0, strict=True)
    z = finite("DRI: zeta [-]", zeta)
    if not 0.0 < z < 1.0:
        raise InputError(f"DRI: zeta [-] must be between 0 and 1 (exclusive), got {z:g}")
    if initial == "rest":
        u = a
        x0 = 0.0
    elif initial == "1g":
        u = a + G
        x0 = G / (w * w)
    else:
        raise InputError(f"DRI: initial must be 'rest' or '1g', got {initial!r}")

    zw = z * w
    wd = w * math.sqrt(1.0 - z * z)
    p = complex(-zw, wd)
    h = np.diff(t)
    z0 = _modal_state(x0, 0.0, zw, wd)
    modal = np.empty(t.size, dtype=complex)
    modal[0] = z0
    hmean = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(h - hmean)) <= 1e-8 * hmean:
        # Uniform steps (to the rounding of a time column, 1e-8): one set of coefficients,
        # and the recursion is a first-order IIR filter.
        q1, q2 = _phi(np.array([p * hmean]))
        g1 = hmean * complex(q2[0])
        g0 = hmean * complex(q1[0]) - g1
        e = complex(np.exp(p * hmean))
        f = g0 * u[:-1] + g1 * u[1:]  # forcing of the step k -> k+1
        modal[1:], _ = _signal.lfilter([1.0], [1.0, -e], f, zi=np.array([e * z0]))
    else:
        ph = p * h
        q1, q2 = _phi(ph)
        g1 = h * q2
        g0 = h * q1 - g1
        f = g0 * u[:-1] + g1 * u[1:]
        zk = z0
        out = modal.tolist()
        for k, (ek, fk) in enumerate(zip(np.exp(ph).tolist(), f.tolist()), start=1):
            zk = ek * zk + fk
            out[k] = zk
        modal = np.asarray(out, dtype=complex)
    x = modal.imag / wd
    v = (p * modal).imag / wd

    k = int(np.argmax(x))
    x_max, t_max = float(x[k]), float(t[k])

    def refine(j: int) -> None:
        """Continuous maximum on the step j -> j+1 where x' goes from + to -."""
        nonlocal x_max, t_max
        if not (v[j] > 0.0 > v[j + 1]):
            return
        hj = float(h[j])
        slope = (u[j + 1] - u[j]) / hj
        zj = complex(modal[j])

        def state(tau: float) -> complex:
            q1, q2 = _phi(np.array([p * tau]))
            return cmath.exp(p * tau) * zj + tau * complex(q1[0]) * u[j] + tau * tau * complex(q2[0]) * slope

        def rate(tau: float) -> float:
            return (p * state(tau)).imag

        r0, r1 = rate(0.0), rate(hj)
        if not (r0 > 0.0 > r1):  # rounding at the step ends: the samples already hold the peak
            return
        tau = _optimize.brentq(rate, 0.0, hj, xtol=1e-15 * hj, rtol=8.9e-16)
        xs = state(tau).imag / wd
        if xs > x_max:
            x_max, t_max = xs, float(t[j]) + tau

    if k > 0:
        refine(k - 1)
    if k < t.size - 1:
        refine(k)
    return DriResult(value=w * w * x_max / G, time_s=t_max, compression=x, time=t, initial=initial)
