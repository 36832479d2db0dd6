"""Base-motion excitations (docs/physics.md §5).

Every excitation gives the base displacement ``u0`` [m], velocity ``v0`` [m/s] and
acceleration ``a0`` [m/s^2] (upward positive, gravity excluded) consistently: the
displacement is the exact integral of the velocity. Window time ``t = 0`` is the start
of the excitation; before it the base is at rest at ``u0 = 0``.

Tabulated motions (upthrow, velocity tables, CSV records) are stored exactly as a
piecewise-linear base acceleration with its exact integrals, so the solver can evaluate
them at any time (``resampled to the solver step exactly``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Union

import numpy as np

from sbhm._checks import finite
from sbhm.errors import InputError
from sbhm.io import read_csv
from sbhm.model import GRAVITY


@dataclass(frozen=True)
class PiecewiseAcceleration:
    """Base acceleration linear in time between knots, with exact integrals.

    On ``[t_j, t_{j+1})`` the acceleration is ``a_j + s_j (t - t_j)``; the last segment
    extends to infinity. Before ``t_0`` the base is at rest. ``v_j, u_j`` are the exact
    velocity and displacement at the knots.
    """

    label: str
    t: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)
    s: np.ndarray = field(repr=False)
    v: np.ndarray = field(init=False, repr=False)
    u: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        a = np.asarray(self.a, dtype=float)
        s = np.asarray(self.s, dtype=float)
        v = np.zeros_like(t)
        u = np.zeros_like(t)
        with np.errstate(all="ignore"):  # overflow is reported below, as one sentence
            for j in range(1, t.size):
                h = t[j] - t[j - 1]
                v[j] = v[j - 1] + h * (a[j - 1] + 0.5 * s[j - 1] * h)
                u[j] = u[j - 1] + h * (v[j - 1] + h * (0.5 * a[j - 1] + s[j - 1] * h / 6.0))
        for name, arr in (("acceleration", a), ("slope of the acceleration", s), ("velocity", v), ("displacement", u)):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"{self.label}: the base {name} is not finite; the input values are too large")
        for name, arr in (("t", t), ("a", a), ("s", s), ("v", v), ("u", u)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(self.t.tolist())

    def evaluate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Base ``(u0, v0, a0)`` at ``times`` [s] (right limits at knots)."""
        shape = np.shape(times)
        tt = np.atleast_1d(np.asarray(times, dtype=float))
        j = np.searchsorted(self.t, tt, side="right") - 1
        before = j < 0
        j = np.clip(j, 0, None)
        tau = tt - self.t[j]
        a, s = self.a[j], self.s[j]
        acc = a + s * tau
        vel = self.v[j] + tau * (a + 0.5 * s * tau)
        disp = self.u[j] + tau * (self.v[j] + tau * (0.5 * a + s * tau / 6.0))
        for arr in (acc, vel, disp):
            arr[before] = 0.0
        return disp.reshape(shape), vel.reshape(shape), acc.reshape(shape)


@dataclass(frozen=True)
class HalfSine:
    """Half-sine acceleration pulse ``peak * sin(pi (t - start) / duration)`` [m/s^2]."""

    peak: float
    duration: float
    start: float = 0.0
    label: str = "half-sine pulse"

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (0.0, self.start, self.start + self.duration)

    def evaluate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tau = np.asarray(times, dtype=float) - self.start
        w = math.pi / self.duration
        inside = (tau > 0) & (tau < self.duration)
        after = tau >= self.duration
        acc = np.where(inside, self.peak * np.sin(w * tau), 0.0)
        vel = np.where(inside, self.peak / w * (1 - np.cos(w * tau)), 0.0)
        disp = np.where(inside, self.peak / w * (tau - np.sin(w * tau) / w), 0.0)
        v_end = 2 * self.peak / w
        vel = np.where(after, v_end, vel)
        disp = np.where(after, self.peak / w * self.duration + v_end * (tau - self.duration), disp)
        return disp, vel, acc


@dataclass(frozen=True)
class Sine:
    """Sinusoidal base acceleration ``amplitude * cos(2 pi f t)`` [m/s^2] from ``t = 0``.

    The base starts at rest and oscillates about ``amplitude / (2 pi f)^2`` without
    drift: ``v0 = A/w sin(w t)``, ``u0 = A/w^2 (1 - cos(w t))``.
    """

    amplitude: float
    frequency: float
    label: str = "sine"

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (0.0,)

    def evaluate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(times, dtype=float)
        w = 2 * math.pi * self.frequency
        on = t >= 0
        acc = np.where(on, self.amplitude * np.cos(w * t), 0.0)
        vel = np.where(on, self.amplitude / w * np.sin(w * t), 0.0)
        disp = np.where(on, self.amplitude / w**2 * (1 - np.cos(w * t)), 0.0)
        return disp, vel, acc


Excitation = Union[PiecewiseAcceleration, HalfSine, Sine]


# --------------------------------------------------------------------------- constructors


def upthrow(
    peak_velocity: float = 10.0,
    rise_time: float = 0.020,
    flight_time: float = 0.050,
    stop_time: float = 0.005,
    restitution: float = 0.3,
    start: float = 0.0,
) -> PiecewiseAcceleration:
    """The paper's accident: the machine is thrown up, stopped by the roof, rebounds, falls.

    Base acceleration by phase (docs/physics.md §5): rest for ``start`` [s]; a ramp of the
    velocity 0 → ``peak_velocity`` [m/s] over ``rise_time`` [s]; ballistic flight
    (``-g``) for ``flight_time`` [s]; a roof stop of ``stop_time`` [s] at constant
    deceleration taking the velocity from ``v_f = V - g*flight_time`` to
    ``-restitution * v_f``; free fall (``-g``) afterwards.
    """
    V = finite("peak_velocity [m/s]", peak_velocity, minimum=0.0, strict=True)
    rise = finite("rise_time [s]", rise_time, minimum=0.0, strict=True)
    flight = finite("flight_time [s]", flight_time, minimum=0.0)
    stop = finite("stop_time [s]", stop_time, minimum=0.0, strict=True)
    e = finite("restitution [-]", restitution, minimum=0.0)
    if e > 1.0:
        raise InputError(f"restitution [-] must be between 0 and 1, got {e:g}")
    t0 = finite("start [s]", start, minimum=0.0)
    v_f = V - GRAVITY * flight
    if v_f <= 0.0:
        raise InputError(
            f"flight_time [s] must be < peak_velocity/g = {V / GRAVITY:.4g} s so that the machine "
            f"still moves up when it meets the roof, got {flight:g}"
        )
    knots = [0.0, t0, t0 + rise, t0 + rise + flight, t0 + rise + flight + stop]
    accel = [0.0, V / rise, -GRAVITY, -(1.0 + e) * v_f / stop, -GRAVITY]
    if flight == 0.0:  # no ballistic phase: drop the flight segment
        del knots[3], accel[2]
    if t0 == 0.0:
        knots, accel = knots[1:], accel[1:]
    return PiecewiseAcceleration(
        f"upthrow {V:g} m/s", np.array(knots), np.array(accel), np.zeros(len(knots))
    )


def velocity_table(times: np.ndarray | list[float], velocities: np.ndarray | list[float]) -> PiecewiseAcceleration:
    """Base velocity [m/s] linear between ``(times [s], velocities)``; constant after the last point.

    The table must start at rest (first velocity 0) with strictly increasing times >= 0.
    """
    t, v = _series("velocity table", times, velocities)
    if abs(v[0]) > 1e-12:
        raise InputError(f"velocity table: the base must start at rest, but the first velocity is {v[0]:g} m/s")
    accel = np.concatenate([np.diff(v) / np.diff(t), [0.0]])
    return PiecewiseAcceleration("velocity table", t, accel, np.zeros_like(accel))


def acceleration_record(times: np.ndarray | list[float], accelerations: np.ndarray | list[float]) -> PiecewiseAcceleration:
    """Measured base acceleration [m/s^2], linear between samples, 0 after the last one."""
    t, a = _series("acceleration record", times, accelerations)
    slopes = np.diff(a) / np.diff(t)
    return PiecewiseAcceleration(
        "acceleration record", t, np.concatenate([a[:-1], [0.0]]), np.concatenate([slopes, [0.0]])
    )


def displacement_record(times: np.ndarray | list[float], displacements: np.ndarray | list[float]) -> PiecewiseAcceleration:
    """Measured base displacement [m], interpolated by a C2 cubic spline that starts and
    ends at rest (clamped), so that the acceleration is piecewise linear; the first
    sample is taken as the reference position (``u0 = 0``)."""
    from scipy.interpolate import CubicSpline

    t, d = _series("displacement record", times, displacements)
    spline = CubicSpline(t, d - d[0], bc_type="clamped")
    a = spline(t, 2)
    slopes = np.diff(a) / np.diff(t)
    return PiecewiseAcceleration(
        "displacement record", t, np.concatenate([a[:-1], [0.0]]), np.concatenate([slopes, [0.0]])
    )


def half_sine(peak: float, duration: float, start: float = 0.0) -> HalfSine:
    """Half-sine shock pulse of peak acceleration ``peak`` [m/s^2] lasting ``duration`` [s]."""
    return HalfSine(
        finite("half-sine peak acceleration [m/s^2]", peak),
        finite("half-sine duration [s]", duration, minimum=0.0, strict=True),
        finite("half-sine start [s]", start, minimum=0.0),
    )


def sine(amplitude: float, frequency: float) -> Sine:
    """Sinusoidal vibration: acceleration amplitude [m/s^2] at ``frequency`` [Hz]."""
    a = finite("sine amplitude [m/s^2]", amplitude, minimum=0.0)
    f = finite("sine frequency [Hz]", frequency, minimum=0.0, strict=True)
    w = 2 * math.pi * f
    if not math.isfinite(a / w / w):  # in two steps: w**2 can underflow to 0
        raise InputError(
            f"sine frequency [Hz] = {f:g} is too low for amplitude {a:g} m/s^2: the base "
            "displacement amplitude A/(2 pi f)^2 is not a finite number"
        )
    return Sine(a, f)


def no_motion() -> PiecewiseAcceleration:
    """The base held at rest (free response from the initial state)."""
    return PiecewiseAcceleration("no excitation", np.array([0.0]), np.array([0.0]), np.array([0.0]))


Quantity = Literal["acceleration", "velocity", "displacement"]
QUANTITIES: tuple[Quantity, ...] = ("acceleration", "velocity", "displacement")


def from_csv(
    path: str | Path,
    quantity: Quantity = "acceleration",
    column: str | None = None,
    unit: str | None = None,
) -> PiecewiseAcceleration:
    """Read a base-motion record: first column time, then the signal (upward positive;
    an acceleration excludes gravity).

    The file is read by :func:`sbhm.io.read_csv`: units from the header (``time [ms]``,
    ``a [g]``, ``a (m/s2)``, ``v_m_s``), else ``unit`` (which must agree with the header
    where both are given), else SI (time s; acceleration m/s², velocity m/s, displacement m).
    A header row is optional; ``column`` picks a named column when there are several.
    """
    if quantity not in QUANTITIES:
        raise InputError(f"quantity must be acceleration, velocity or displacement, got {quantity!r}")
    table = read_csv(path, quantity, columns=column, units=unit, single=True)
    t, y = table.time, table.signal.values
    if quantity == "acceleration":
        return acceleration_record(t, y)
    if quantity == "velocity":
        return velocity_table(t, y)
    return displacement_record(t, y)


def read_signal_csv(path: str | Path, column: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(time [s], signal)`` of a one-signal CSV file, the signal as the numbers written.

    For callers that convert the signal themselves: the time column's header unit
    (``time [ms]``) is applied, and a header unit on the signal must be an SI unit (it
    cannot be applied without the signal's quantity). New code should call
    :func:`sbhm.io.read_csv` with the signal's quantity, which applies every header unit.
    """
    table = read_csv(path, None, columns=column, single=True)
    return table.time.copy(), np.array(table.signal.values)


def _series(what: str, times: object, values: object) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(times, dtype=float).ravel()
    y = np.asarray(values, dtype=float).ravel()
    if t.size != y.size:
        raise InputError(f"{what}: {t.size} times but {y.size} values")
    if t.size < 2:
        raise InputError(f"{what}: at least 2 samples are needed, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise InputError(f"{what}: times and values must be finite (no NaN or inf)")
    if t[0] < 0:
        raise InputError(f"{what}: times must be >= 0 s, got {t[0]:g}")
    if np.any(np.diff(t) <= 0):
        raise InputError(f"{what}: times must be strictly increasing")
    return t, y
