"""Small-amplitude vibration: linearisation, modes and frequency responses (issue 5).

Everything here works on the model **linearised about its static equilibrium under
gravity** (docs/physics.md §4): tabulated laws contribute their tangent stiffness at the
static deflection, a contact or strap closed at equilibrium linearises, one open at
equilibrium drops out (so do the roof and the lap belt, which are placed after settling
and are open, or just touching, at the seated position). Gravity only sets the static
point; the linear motion about it is

    M x'' + C x' + K x = Kb u_b + Cb u_b'

with ``x`` the free-node displacements from equilibrium [m] and ``u_b`` the motion of the
driven base [m]. Sign conventions are docs/physics.md §1 (upward positive, element forces
compression positive).

Where the base is (``at``)
--------------------------
``at="floor"``: the base node of the model is driven (the cab floor under the seat mount
for a model with a seat DOF). ``at="seat"``: the seat surface is the driving point: a
model's seat DOF (node ``seat``), if it has one, is held rigidly to the base, so the seat
mount and the seat mass drop out and the body sits on a rigid, driven seat, the laboratory
condition under which the published models (which have no seat) were fitted. The default
``at=None`` takes the model as built: ``"floor"`` if it has a seat DOF, else ``"seat"``
(the published models' base *is* the seat surface). ``at="floor"`` on a model without a
seat DOF is refused: it has no floor below its base.

Frequency responses (complex, ``exp(+i w t)`` convention)
---------------------------------------------------------
Under a base motion ``u_b(t) = Re(U_b e^{iwt})`` every linear quantity ``q(t)`` is
``Re(Q e^{iwt})``. A response ``H = Q / U_b`` (or ``Q / A_b``) is reported as its
magnitude ``|H|`` and phase ``angle(H)`` in degrees, wrapped to (-180, 180]: with a base
acceleration ``A cos(wt)`` the response is ``|H| A cos(wt + phase)``; a positive phase
leads the base, a negative one lags.

* ``transmissibility`` (STHT for the head): ``X_node / U_b``, the same for displacement,
  velocity and acceleration (base acceleration to node acceleration) [-].
* ``apparent_mass`` (APMS): ``F_b / A_b`` [kg], ``F_b`` the dynamic upward force the
  driven base exerts on the body: the sum of the forces (compression positive) of the
  elements joining a driven node (below) to a free node (above), less those of elements
  with the driven node above (a closed roof contact). Momentum balance makes it
  ``sum_i m_i X_i / U_b``, so it tends to the supported mass as ``f -> 0``.
* ``impedance`` (DPMI): ``F_b / V_b = i w APMS`` [N s/m].

References for the quantities: ISO 5982:2001, *Mechanical vibration and shock — Range of
idealized values to characterize seated-body biodynamic response under vertical
vibration* (STHT, APMS, DPMI definitions); Boileau & Rakheja (1998), see
:mod:`sbhm.library.boileau_rakheja_1998`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from sbhm._checks import finite
from sbhm.errors import InputError
from sbhm.model import BASE, Model
from sbhm.solvers.static import static_equilibrium, tangent_matrices

#: name of the seat DOF (``sbhm.library.seat.with_seat`` and the SBHM use it)

At = Literal["seat", "floor"]
Quantity = Literal["stht", "apms", "dpmi"]
QUANTITIES: tuple[str, ...] = ("stht", "apms", "dpmi")
UNITS = {"stht": "-", "apms": "kg", "dpmi": "N s/m"}

#: |Im lambda| <= this * |lambda| counts as a real (non-oscillatory) eigenvalue
_REAL_TOL = 1e-9


# --------------------------------------------------------------------------- linearisation


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A model linearised about its static equilibrium, base motion as the input.

    ``M x'' + C x' + K x = Kb u_b + Cb u_b'`` for the free-node displacements ``x`` [m]
    measured from the equilibrium ``u`` and the driven base motion ``u_b`` [m].

    Attributes
    ----------
    model : str
        Name of the source model.
    at : {"seat", "floor"}
        Where the base is (module docstring); ``driven`` lists the nodes that move with it.
    driven : tuple[str, ...]
        ``("base",)``, or ``("base", "seat")`` when a seat DOF is held to the base.
    nodes : tuple[str, ...]
        Free nodes, in the model's order (the rows of every matrix).
    M, K, C : ndarray, shape (n, n)
        Mass [kg] (diagonal), tangent stiffness [N/m] and damping [N s/m] matrices.
    Kb, Cb : ndarray, shape (n,)
        Forces [N] on the free nodes per unit base displacement [m] and velocity [m/s]:
        ``Kb[i]`` (``Cb[i]``) is the summed stiffness (damping) of the linearised elements
        joining free node ``i`` to a driven node.
    u : ndarray, shape (n,)
        Static equilibrium displacement [m] of the free nodes from the unstressed state
        (base at 0).
    head : str or None
        The source model's head node (``roles.head``): the default output of
        :func:`transmissibility`.
    """

    model: str
    at: str
    driven: tuple[str, ...]
    nodes: tuple[str, ...]
    M: np.ndarray = field(repr=False)
    K: np.ndarray = field(repr=False)
    C: np.ndarray = field(repr=False)
    Kb: np.ndarray = field(repr=False)
    Cb: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    head: str | None = None

    @property
    def dof(self) -> int:
        """Number of free degrees of freedom."""
        return len(self.nodes)

    @property
    def masses(self) -> np.ndarray:
        """Free masses [kg], in the order of ``nodes``."""
        return np.diag(self.M).copy()

    @property
    def total_mass(self) -> float:
        """Mass [kg] carried by the driven base: the low-frequency limit of the APMS."""
        return float(np.sum(np.diag(self.M)))

    def index(self, node: str) -> int:
        """Row of ``node``; :class:`InputError` if it is not a free node here."""
        if node in self.nodes:
            return self.nodes.index(node)
        if node in self.driven:
            raise InputError(
                f"node {node!r} moves with the driven base here (at={self.at!r}); "
                f"choose one of the free nodes {', '.join(self.nodes)}"
            )
        raise InputError(f"model {self.model!r} has no node {node!r}; choose one of {', '.join(self.nodes)}")

    def state_matrix(self) -> np.ndarray:
        """First-order system matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` [1/s], base fixed."""
        n = self.dof
        minv = 1.0 / np.diag(self.M)
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -minv[:, None] * self.K
        A[n:, n:] = -minv[:, None] * self.C
        return A

    def receptance(self, frequency_hz: np.ndarray | list[float] | float) -> np.ndarray:
        """Complex ``X_i / U_b`` [-] of every free node, shape (frequencies, nodes).

        Solves ``(K - w^2 M + i w C) X = (Kb + i w Cb) U_b`` at each ``w = 2 pi f``.
        """
        f = _grid(frequency_hz)
        w = 2.0 * math.pi * f
        Z = self.K[None, :, :] - (w**2)[:, None, None] * self.M[None, :, :] + (1j * w)[:, None, None] * self.C[None, :, :]
        rhs = self.Kb[None, :] + (1j * w)[:, None] * self.Cb[None, :]
        try:
            return np.linalg.solve(Z, rhs[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            raise InputError(
                f"model {self.model!r}: the dynamic stiffness is singular on the frequency grid "
                "(an undamped natural frequency); move the grid off it"
            ) from None

    def base_force(self, frequency_hz: np.ndarray | list[float] | float) -> np.ndarray:
        """Complex dynamic base force ``F_b / U_b`` [N/m], shape (frequencies,).

        ``F_b = sum_i (Kb_i + i w Cb_i)(U_b - X_i)``: the upward force the driven base
        exerts on the body through the linearised elements attached to it.
        """
        f = _grid(frequency_hz)
        w = 2.0 * math.pi * f
        X = self.receptance(f)
        return np.sum((self.Kb[None, :] + (1j * w)[:, None] * self.Cb[None, :]) * (1.0 - X), axis=1)


def _seat_node(model: Model) -> str | None:
    """The seat DOF (``roles.seat`` when it is a free node), else None."""
    seat = model.roles.seat
    return seat if seat is not None and seat != BASE else None


def _resolve_at(model: Model, at: str | None) -> str:
    has_seat = _seat_node(model) is not None
    if at is None:
        return "floor" if has_seat else "seat"
    if at not in ("seat", "floor"):
        raise InputError(f"at must be 'seat', 'floor' or None, got {at!r}")
    if at == "floor" and not has_seat:
        raise InputError(
            f"at='floor': model {model.name!r} has no seat DOF, so its base is the seat surface; "
            "use at='seat', or load the model with seat=True (--seat) to drive the cab floor"
        )
    return at


def linearise(model: Model, *, at: At | None = None) -> LinearModel:
    """Linearise ``model`` about its static equilibrium under gravity.

    Parameters
    ----------
    model : Model
        Any model (``sbhm.load_model(...)``).
    at : {"seat", "floor"}, optional
        Where the driven base is (module docstring). Default: the model as built.

    Returns
    -------
    LinearModel
        ``M, K, C`` [kg, N/m, N s/m] of the free nodes and the base coupling ``Kb, Cb``.

    Notes
    -----
    The equilibrium is :func:`sbhm.static_equilibrium` (elements placed ``after_settle``
    excluded). The tangents are those of :func:`sbhm.solvers.static.tangent_matrices` at
    that state with ``closed=False``: a spring law contributes ``dF/d(delta)`` at the
    static deflection (a table at a knot: the mean of the two slopes); a contact or strap
    contributes its spring's tangent and its damping only if it is closed (penetration
    ``> 0``) there; attachments placed after settling (roof, belt) are evaluated at the
    same state, so the default ones, open or just touching, drop out; a crush absorber
    contributes its elastic stiffness (unloading branch). The coupling to the driven
    nodes follows from the free block: every element is a two-node element, so each row
    of the full tangent matrix (base included) sums to zero, and
    ``Kb = K_free @ 1`` over the free nodes of the driven configuration.
    """
    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model (see sbhm.load_model), got {type(model).__name__}")
    where = _resolve_at(model, at)
    eq = static_equilibrium(model)
    K_all, C_all = tangent_matrices(model, eq.u, include_attachments=True, closed=False)
    names = model.node_names[1:]
    seat = _seat_node(model)
    driven = (BASE, seat) if where == "seat" and seat is not None else (BASE,)
    keep = [i for i, n in enumerate(names) if n not in driven]
    K = K_all[np.ix_(keep, keep)].copy()
    C = C_all[np.ix_(keep, keep)].copy()
    # forces on free node i per unit motion of all driven nodes together: every element
    # joins two nodes, so each row of the full tangent matrix sums to zero and
    # -sum_{d driven} K_full[i, d] = sum_{j free} K_full[i, j]
    Kb = _row_sum(K)
    Cb = _row_sum(C)
    M = np.diag([model.nodes[i].mass for i in keep]).astype(float)
    u = eq.u[1:][keep].copy()
    for arr in (M, K, C, Kb, Cb, u):
        arr.setflags(write=False)
    return LinearModel(model.name, where, driven, tuple(names[i] for i in keep), M, K, C, Kb, Cb, u, model.roles.head)


def _row_sum(A: np.ndarray) -> np.ndarray:
    """Row sums of ``A``, with the rounding residue of a cancelled sum (below 1e-12 of the
    row's absolute sum: a node with no element to a driven node) set to exactly 0."""
    s = A.sum(axis=1)
    s[np.abs(s) <= 1e-12 * np.abs(A).sum(axis=1)] = 0.0
    return s


def _linear(model: Model | LinearModel, at: At | None) -> LinearModel:
    if isinstance(model, LinearModel):
        if at is not None and at != model.at:
            raise InputError(f"at={at!r} differs from the linear model's at={model.at!r}; linearise again")
        return model
    return linearise(model, at=at)


# --------------------------------------------------------------------------- modes


@dataclass(frozen=True)
class DampedMode:
    """One eigenvalue ``lambda`` [1/s] of the damped first-order system (base fixed).

    ``frequency_hz = |Im lambda| / 2 pi`` is the damped natural frequency (0 for a real,
    non-oscillatory eigenvalue); ``natural_frequency_hz = |lambda| / 2 pi`` and
    ``damping_ratio = -Re lambda / |lambda|`` are the undamped natural frequency and the
    damping ratio of the equivalent one-degree-of-freedom oscillator
    (``lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2)``). A real eigenvalue reports
    ``damping_ratio = 1`` by this definition (overdamped motion; ``natural_frequency_hz``
    is then its decay rate / 2 pi). ``shape`` is the complex displacement eigenvector
    scaled so that its largest component is 1.
    """

    eigenvalue: complex
    frequency_hz: float
    natural_frequency_hz: float
    damping_ratio: float
    shape: dict[str, complex] = field(repr=False)

    @property
    def oscillatory(self) -> bool:
        """True for a complex pair (``frequency_hz > 0``)."""
        return self.frequency_hz > 0.0


@dataclass(frozen=True, eq=False)
class Modes:
    """Modal analysis of a linearised model, the base held fixed.

    Attributes
    ----------
    model, at : str
        Source model and where the (fixed) base is.
    nodes : tuple[str, ...]
        Free nodes (rows of ``shapes``).
    natural_frequencies_hz : ndarray
        Undamped natural frequencies [Hz], ascending, from ``K phi = w^2 M phi``.
    shapes : ndarray, shape (nodes, modes)
        Mass-normalised mode shapes (``phi^T M phi = I``; [kg^-1/2]), one column per
        mode, each signed so that its largest component is positive.
    damped : tuple[DampedMode, ...]
        One entry per complex-conjugate pair (the one with ``Im > 0``) and per real
        eigenvalue of the damped system: the oscillatory modes first, sorted by their
        damped frequency ``frequency_hz``, then the real (overdamped) roots sorted by
        their decay rate. :attr:`oscillatory` and :attr:`overdamped` split them.
    """

    model: str
    at: str
    nodes: tuple[str, ...]
    natural_frequencies_hz: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)
    damped: tuple[DampedMode, ...] = field(repr=False)

    @property
    def mode_shapes(self) -> dict[str, np.ndarray]:
        """Mode-shape components by node name: ``mode_shapes["head"][k]`` in mode ``k``."""
        return {n: self.shapes[i].copy() for i, n in enumerate(self.nodes)}

    @property
    def oscillatory(self) -> tuple[DampedMode, ...]:
        """The damped modes that oscillate (one per conjugate pair), by ``frequency_hz``."""
        return tuple(d for d in self.damped if d.oscillatory)

    @property
    def overdamped(self) -> tuple[DampedMode, ...]:
        """The real eigenvalues (overdamped motion, no oscillation), each once, by decay
        rate ``-Re lambda`` [1/s]."""
        return tuple(d for d in self.damped if not d.oscillatory)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``model, at, natural_frequencies_hz, damped, overdamped, mode_shapes``.

        ``damped`` lists the oscillatory modes by frequency (``frequency_hz`` [Hz] damped,
        ``natural_frequency_hz`` [Hz], ``damping_ratio`` [-]); ``overdamped`` the real
        roots by decay rate (``decay_rate_1_s`` = ``-lambda`` [1/s] and
        ``time_constant_s`` = its inverse [s], ``None`` for a zero root)."""
        return {
            "model": self.model,
            "at": self.at,
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "damped": [
                {
                    "frequency_hz": d.frequency_hz,
                    "natural_frequency_hz": d.natural_frequency_hz,
                    "damping_ratio": d.damping_ratio,
                }
                for d in self.oscillatory
            ],
            "overdamped": [
                {
                    "decay_rate_1_s": -d.eigenvalue.real,
                    "time_constant_s": -1.0 / d.eigenvalue.real if d.eigenvalue.real != 0.0 else None,
                }
                for d in self.overdamped
            ],
            "mode_shapes": {n: v.tolist() for n, v in self.mode_shapes.items()},
        }


def modes(model: Model | LinearModel, *, at: At | None = None) -> Modes:
    """Natural frequencies, mode shapes and damped eigenvalues, base held fixed.

    Parameters
    ----------
    model : Model or LinearModel
        A model (linearised about its static equilibrium here) or a linearised one.
    at : {"seat", "floor"}, optional
        With ``"seat"`` a seat DOF is held fixed too (module docstring).

    Returns
    -------
    Modes
    """
    from scipy.linalg import eig, eigh

    lin = _linear(model, at)
    w2, phi = eigh(lin.K, lin.M)
    w2 = np.clip(w2, 0.0, None)  # a semidefinite K may give -1e-12
    for k in range(phi.shape[1]):
        j = int(np.argmax(np.abs(phi[:, k])))
        if phi[j, k] < 0:
            phi[:, k] = -phi[:, k]
    freqs = np.sqrt(w2) / (2.0 * math.pi)
    n = lin.dof
    lam, vec = eig(lin.state_matrix())
    damped = []
    for j, z in enumerate(lam):
        mag = abs(z)
        if abs(z.imag) > _REAL_TOL * mag and z.imag < 0:
            continue  # the conjugate of a kept one
        is_real = abs(z.imag) <= _REAL_TOL * mag
        x = vec[:n, j]
        big = x[int(np.argmax(np.abs(x)))]
        x = x / big if abs(big) > 0 else x
        zr = complex(z.real, 0.0) if is_real else complex(z)
        damped.append(
            DampedMode(
                eigenvalue=zr,
                frequency_hz=0.0 if is_real else float(abs(z.imag)) / (2.0 * math.pi),
                natural_frequency_hz=float(mag) / (2.0 * math.pi),
                damping_ratio=float(-z.real / mag) if mag > 0 else 0.0,
                shape={name: complex(x[i].real, 0.0 if is_real else x[i].imag) for i, name in enumerate(lin.nodes)},
            )
        )
    # oscillatory modes by damped frequency, then the real roots by decay rate
    damped.sort(key=lambda d: (not d.oscillatory, d.frequency_hz if d.oscillatory else -d.eigenvalue.real))
    for arr in (freqs, phi):
        arr.setflags(write=False)
    return Modes(lin.model, lin.at, lin.nodes, freqs, phi, tuple(damped))


# --------------------------------------------------------------------------- responses


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """A complex frequency response to base motion (module docstring for conventions).

    Attributes
    ----------
    frequency_hz : ndarray
        The grid [Hz].
    value : ndarray of complex
        The response [``unit``] at each frequency (``exp(+i w t)`` convention).
    magnitude, phase_deg : ndarray
        ``|value|`` and ``angle(value)`` [deg] wrapped to (-180, 180].
    peak_frequency_hz, peak_magnitude : float
        Grid point of the largest magnitude (no interpolation between points).
    quantity : {"stht", "apms", "dpmi"}
        Base-to-node transmissibility, apparent mass, driving-point impedance.
    model, at : str
        Source model and where the base is.
    node : str or None
        Output node of a transmissibility (``None`` for APMS and DPMI).
    unit : str
        ``-``, ``kg`` or ``N s/m``.
    """

    frequency_hz: np.ndarray
    value: np.ndarray
    magnitude: np.ndarray
    phase_deg: np.ndarray
    peak_frequency_hz: float
    peak_magnitude: float
    quantity: str
    model: str
    at: str
    node: str | None
    unit: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``model, quantity, at, node, unit, frequency_hz, magnitude,
        phase_deg, peak: {frequency_hz, magnitude}``."""
        return {
            "model": self.model,
            "quantity": self.quantity,
            "at": self.at,
            "node": self.node,
            "unit": self.unit,
            "frequency_hz": self.frequency_hz.tolist(),
            "magnitude": self.magnitude.tolist(),
            "phase_deg": self.phase_deg.tolist(),
            "peak": {"frequency_hz": self.peak_frequency_hz, "magnitude": self.peak_magnitude},
        }


#: most points :func:`frequency_grid` makes
MAX_POINTS = 100_000


def frequency_grid(fmin: float, fmax: float, points: int = 200, *, log: bool = False) -> np.ndarray:
    """A frequency grid [Hz] from ``fmin`` to ``fmax`` (both included), ``points`` long,
    evenly spaced (``log=False``) or logarithmically spaced (``log=True``).

    ``0 < fmin < fmax``, both finite; ``2 <= points <=`` :data:`MAX_POINTS`; anything else
    raises :class:`InputError` naming the field."""
    lo = finite("fmin [Hz]", fmin, minimum=0.0, strict=True)
    hi = finite("fmax [Hz]", fmax, minimum=0.0, strict=True)
    if not hi > lo:
        raise InputError(f"fmax [Hz] must be above fmin = {lo:g} Hz, got {hi:g}")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or not 2 <= points <= MAX_POINTS:
        raise InputError(f"points must be a whole number from 2 to {MAX_POINTS}, got {points!r}")
    grid = np.geomspace(lo, hi, int(points)) if log else np.linspace(lo, hi, int(points))
    grid[0], grid[-1] = lo, hi  # exact ends
    return grid


def _grid(frequency_hz: Any) -> np.ndarray:
    """The frequency grid [Hz] as a 1-D float array: finite and > 0, at least 1 point."""
    try:
        f = np.asarray(frequency_hz, dtype=float)
    except (TypeError, ValueError):
        raise InputError("frequency grid [Hz] must be numbers") from None
    if f.ndim > 1:
        raise InputError(f"frequency grid [Hz] must be one-dimensional, got shape {f.shape}")
    f = np.atleast_1d(f)
    if f.size == 0:
        raise InputError("frequency grid [Hz] is empty")
    if not np.all(np.isfinite(f)):
        raise InputError("frequency grid [Hz] must be finite (no NaN or inf)")
    if not np.all(f > 0):
        raise InputError(f"frequency grid [Hz] must be > 0 Hz, got {float(f.min()):g}")
    return f


def _response(lin: LinearModel, f: np.ndarray, value: np.ndarray, quantity: str, node: str | None) -> FrequencyResponse:
    mag = np.abs(value)
    phase = np.degrees(np.angle(value))
    phase = np.where(phase <= -180.0, phase + 360.0, phase)
    k = int(np.argmax(mag))
    for arr in (f, value, mag, phase):
        arr.setflags(write=False)
    return FrequencyResponse(
        frequency_hz=f,
        value=value,
        magnitude=mag,
        phase_deg=phase,
        peak_frequency_hz=float(f[k]),
        peak_magnitude=float(mag[k]),
        quantity=quantity,
        model=lin.model,
        at=lin.at,
        node=node,
        unit=UNITS[quantity],
    )


def transmissibility(
    model: Model | LinearModel, frequency_hz: Any, node: str | None = None, *, at: At | None = None
) -> FrequencyResponse:
    """Base-to-``node`` transmissibility ``X_node / U_b`` [-] (STHT for the head).

    The same ratio holds for displacement, velocity and acceleration: base acceleration to
    node acceleration. Tends to 1 as ``f -> 0`` (the body moves rigidly with the base).

    Parameters
    ----------
    model : Model or LinearModel
    frequency_hz : array_like
        Grid [Hz], finite and > 0.
    node : str, optional
        A free node (default: the model's head, ``roles.head``).
    at : {"seat", "floor"}, optional
        Where the base is (module docstring).
    """
    lin = _linear(model, at)
    f = _grid(frequency_hz)
    if node is None:
        if lin.head is None:
            raise InputError(f"model {lin.model!r} names no head node (roles.head); pass node=NAME")
        node = lin.head
    if not isinstance(node, str):
        raise InputError(f"node must be a node name, got {node!r}")
    i = lin.index(node)
    return _response(lin, f.copy(), lin.receptance(f)[:, i].copy(), "stht", node)


def apparent_mass(model: Model | LinearModel, frequency_hz: Any, *, at: At | None = None) -> FrequencyResponse:
    """Apparent mass APMS ``F_b / A_b`` [kg] at the driven base.

    ``F_b`` is the dynamic upward force the base exerts on the body (the sum of the
    forces, compression positive, of the elements attached to the driven nodes);
    ``A_b = -w^2 U_b`` the base acceleration. Tends to the supported mass
    (:attr:`LinearModel.total_mass`: body and seat with ``at="floor"``, the body alone
    with ``at="seat"``) as ``f -> 0``.
    """
    lin = _linear(model, at)
    f = _grid(frequency_hz)
    w = 2.0 * math.pi * f
    return _response(lin, f.copy(), lin.base_force(f) / (-(w**2)), "apms", None)


def impedance(model: Model | LinearModel, frequency_hz: Any, *, at: At | None = None) -> FrequencyResponse:
    """Driving-point mechanical impedance DPMI ``F_b / V_b = i w APMS`` [N s/m]."""
    lin = _linear(model, at)
    f = _grid(frequency_hz)
    w = 2.0 * math.pi * f
    return _response(lin, f.copy(), lin.base_force(f) / (1j * w), "dpmi", None)


def frequency_response(
    model: Model | LinearModel,
    frequency_hz: Any,
    quantity: Quantity = "stht",
    *,
    node: str | None = None,
    at: At | None = None,
) -> FrequencyResponse:
    """Dispatch on ``quantity``: ``stht`` (:func:`transmissibility` to ``node``),
    ``apms`` (:func:`apparent_mass`) or ``dpmi`` (:func:`impedance`)."""
    if quantity == "stht":
        return transmissibility(model, frequency_hz, node, at=at)
    if quantity == "apms":
        return apparent_mass(model, frequency_hz, at=at)
    if quantity == "dpmi":
        return impedance(model, frequency_hz, at=at)
    raise InputError(f"quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")


__all__ = [
    "DampedMode",
    "FrequencyResponse",
    "LinearModel",
    "MAX_POINTS",
    "Modes",
    "QUANTITIES",
    "apparent_mass",
    "frequency_grid",
    "frequency_response",
    "impedance",
    "linearise",
    "modes",
    "transmissibility",
]
