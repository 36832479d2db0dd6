"""``simulate(model, excitation, ...) -> Result`` (docs/physics.md §4–7)."""

from __future__ import annotations

import math
import warnings
from typing import Literal

import numpy as np

from sbhm._checks import finite
from sbhm.errors import DivergenceError, InputError
from sbhm.excitation import Excitation, HalfSine, PiecewiseAcceleration, no_motion
from sbhm.model import Model
from sbhm.result import Result, SolverInfo
from sbhm.solvers import kernel as K
from sbhm.solvers import layout as L
from sbhm.solvers.packing import pack_excitation, pack_model
from sbhm.solvers.stability import check_step, floor_digits, reached_bound, run_bound
from sbhm.solvers.static import static_equilibrium

Method = Literal["euler", "rk4", "adaptive"]
METHODS: tuple[str, ...] = ("euler", "rk4", "adaptive")

#: the default solver: error-controlled (measured within 0.1 % of converged peaks on the
#: roof impact, where the paper's Euler at 1e-5 s is 2.4 % off; README "Solvers")
DEFAULT_SOLVER: Method = "adaptive"
#: default fixed steps [s]: the paper's Euler step; RK4 is 4th order and needs fewer
DEFAULT_DT = {"euler": 1e-5, "rk4": 1e-4}
#: the adaptive solver's default step bound [s] (project's own; docs/physics.md §6: with the
#: dense output between steps it bounds the work of a step, not the accuracy of samples or peaks)
ADAPTIVE_MAX_STEP = 5e-3
#: what every Euler result says about itself (``Result.warnings``)
EULER_NOTE = "euler, the paper's method; adaptive is more accurate"
#: the refusal of a fixed step given to the adaptive solver
ADAPTIVE_DT = (
    "dt [s] applies to the fixed-step solvers euler and rk4, but solver is 'adaptive' (the default), "
    "which chooses its own steps: pass solver='euler' or solver='rk4' with dt, or leave dt out"
)
DEFAULT_OUTPUT_DT = 1e-4  # [s]
#: refuse runs beyond these (a mistyped number, not a study): ~10 min of compute
MAX_STEPS = 2_000_000_000
#: and stored time series beyond this many bytes
MAX_RECORD_BYTES = 2 * 1024**3


def simulate(
    model: Model,
    excitation: Excitation | None = None,
    *,
    duration: float = 0.5,
    solver: Method = DEFAULT_SOLVER,
    dt: float | None = None,
    settle: Literal["static"] | float = "static",
    output_dt: float | None = DEFAULT_OUTPUT_DT,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = ADAPTIVE_MAX_STEP,
    event_tol: float = 1e-7,
) -> Result:
    """Integrate ``model`` under base motion ``excitation`` over ``duration`` [s].

    Parameters
    ----------
    model : Model
        e.g. ``sbhm.load_model("sbhm")``.
    excitation : Excitation, optional
        Base motion (``sbhm.upthrow(...)`` etc.); default: the base at rest.
    duration : float
        Window length [s] after settling (default 0.5 s: the paper's 3.5 s less 3 s);
        fixed-step runs take the nearest whole number of steps (and so does ``settle``).
    solver : {"adaptive", "euler", "rk4"}
        ``adaptive`` (default) Dormand–Prince 5(4) with error control (``rtol``, ``atol``
        [SI units], ``max_step`` [s]), landing on excitation breakpoints and law switches
        (within ``event_tol`` [s]); ``euler`` the paper's explicit Euler (default
        ``dt = 1e-5`` s; its result says so in ``Result.warnings``); ``rk4`` classical
        Runge–Kutta (default ``dt = 1e-4`` s).
    dt : float, optional
        Fixed step [s] of ``euler`` and ``rk4`` (refused with ``adaptive``); refused (:class:`InputError`, naming the largest stable step) above
        the stability bound over the whole run (:func:`sbhm.solvers.stability.run_bound`:
        every law at its stiffest slope, contacts open and closed, growth of every mode
        below 1 % over the run's steps). A run whose deflections went past its tables'
        knots, where that bound is exceeded, warns.
    settle : "static" or float
        ``"static"``: start at rest at the static equilibrium. A number ``T`` [s]: start
        unstressed at rest and integrate ``T`` seconds of gravity alone first (paper: 3 s).
    output_dt : float or None
        Sample interval [s] of the stored time series (rounded to a whole number of fixed
        steps); ``None`` stores no series (peaks only). Peaks always come from every step.

    Returns
    -------
    Result
        ``Result.warnings`` holds one sentence per thing to know, each also issued with
        :func:`warnings.warn` (``UserWarning``) except the note on Euler: an excitation
        that moves the base only after the window, a record that ends before it (the base
        keeps its last velocity), a fixed step above the bound of the deflections reached.
    """
    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model (see sbhm.load_model), got {type(model).__name__}")
    if solver not in METHODS:
        raise InputError(f"solver must be one of {', '.join(METHODS)}, got {solver!r}")
    exc = excitation if excitation is not None else no_motion()
    duration = finite("duration [s]", duration, minimum=0.0, strict=True)
    t_settle = settle_seconds(settle)
    if output_dt is not None:
        output_dt = finite("output_dt [s]", output_dt, minimum=0.0, strict=True)
        if output_dt > duration:
            raise InputError(f"output_dt [s] must not exceed duration = {duration:g} s, got {output_dt:g}")

    notes = excitation_warnings(exc, duration)
    packed = pack_model(model)
    pexc = pack_excitation(exc)
    eq = static_equilibrium(model, packed)
    if t_settle is None:
        u0, v0, p0 = eq.u.copy(), np.zeros_like(eq.u), eq.pset.copy()
    else:
        u0, v0, p0 = np.zeros_like(eq.u), np.zeros_like(eq.u), np.zeros(len(model.elements))

    if solver == "adaptive":
        if dt is not None:  # since adaptive became the default, a dt alone must not be dropped unseen
            raise InputError(ADAPTIVE_DT)
        for name, value in (("rtol", rtol), ("atol", atol), ("max_step [s]", max_step), ("event_tol [s]", event_tol)):
            finite(name, value, minimum=0.0, strict=True)
        n_rec = 0 if output_dt is None else int(math.floor(duration / output_dt + 1e-9)) + 1
        _check_size(n_rec, (duration + (t_settle or 0.0)) / max_step, packed, "max_step")
        t_start = -(t_settle or 0.0)
        breaks = np.unique(np.concatenate([pexc.breakpoints, [0.0, duration]]))
        breaks = breaks[(breaks > t_start) & (breaks <= duration)]
        out = K.run_adaptive(
            t_start, duration, rtol, atol, max_step, min(1e-5, max_step), event_tol,
            output_dt or 1.0, n_rec, breaks, *packed.kernel_args(), *pexc.kernel_args(), u0, v0, p0,
        )
        status, fail_t, where, rhs_evals, n_steps, peaks, rec = out[:7]
        drange = out[10]
        times = np.arange(n_rec) * (output_dt or 0.0)
        info = SolverInfo("adaptive", None, int(n_steps), int(rhs_evals))
    else:
        step = DEFAULT_DT[solver] if dt is None else finite("dt [s]", dt, minimum=0.0, strict=True)
        run_time = duration + (t_settle or 0.0)  # the run has at most run_time / step + 1 steps
        check_step(step, run_bound(packed, eq.u, solver, run_time), solver, f"model {model.name!r}", run_time)
        n_window = int(round(duration / step))
        n_settle = 0 if t_settle is None else int(round(t_settle / step))
        if n_window < 1:
            raise InputError(f"duration [s] must be at least one step dt = {step:g} s, got {duration:g}")
        if output_dt is None:
            stride, n_rec = 1, 0
        else:
            stride = max(1, int(round(output_dt / step)))
            n_rec = n_window // stride + 1
        _check_size(n_rec, n_settle + n_window, packed, "dt")
        run = K.run_euler if solver == "euler" else K.run_rk4
        out = run(
            step, n_settle, n_window, stride, n_rec, *packed.kernel_args(), *pexc.kernel_args(), u0, v0, p0,
        )
        status, fail_step, where, rhs_evals, peaks, rec = out[:6]
        drange = out[9]
        fail_t = fail_step * step
        times = np.arange(n_rec) * stride * step
        info = SolverInfo(solver, step, n_settle + n_window, int(rhs_evals))
        if status == L.STATUS_OK:
            reached = reached_bound(packed, eq.u, solver, run_time, np.asarray(drange))
            if step > reached:
                notes.append(
                    f"dt = {step:g} s is above the stability bound of {solver} at the deflections this run reached "
                    f"(past the knots of its tables, where the slopes keep rising): the largest stable step there is "
                    f"{floor_digits(reached):.3g} s, so its results may be wrong; use a smaller dt or solver='adaptive'"
                )

    if status != L.STATUS_OK:
        raise DivergenceError(float(fail_t), packed.where(int(where)))
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)
    if solver == "euler":
        notes.append(EULER_NOTE)

    nn, ne, ns = len(packed.node_names), len(packed.element_names), len(packed.section_names)
    rec = np.asarray(rec)
    return Result(
        model_name=model.name,
        excitation=exc.label,
        solver=info,
        node_names=packed.node_names,
        element_names=packed.element_names,
        section_names=packed.section_names,
        time=times,
        displacement=rec[:, 0:nn],
        velocity=rec[:, nn : 2 * nn],
        acceleration=rec[:, 2 * nn : 3 * nn],
        deflection=rec[:, 3 * nn : 3 * nn + ne],
        element_force=rec[:, 3 * nn + ne : 3 * nn + 2 * ne],
        section_force=rec[:, 3 * nn + 2 * ne : 3 * nn + 2 * ne + ns],
        peak_array=np.asarray(peaks),
        deflection_array=np.asarray(drange),
        roles=model.roles,
        warnings=tuple(notes),
    )


def excitation_warnings(excitation: Excitation, duration: float) -> list[str]:
    """Sentences on an excitation that does not fit the window ``[0, duration]`` [s]: one
    that first moves the base at or after the window's end, and a tabulated record whose
    last sample comes before it (after it the acceleration is 0: the base keeps its last
    velocity, docs/physics.md §5). Empty when the excitation fits."""
    if isinstance(excitation, HalfSine):
        if excitation.start >= duration:
            return [_late(excitation.label, excitation.start, duration)]
        return []
    if not isinstance(excitation, PiecewiseAcceleration):
        return []
    moving = np.flatnonzero((excitation.a != 0.0) | (excitation.s != 0.0))
    if moving.size and excitation.t[moving[0]] >= duration:
        return [_late(excitation.label, float(excitation.t[moving[0]]), duration)]
    t_end = float(excitation.t[-1])
    if excitation.t.size > 1 and excitation.a[-1] == 0.0 and excitation.s[-1] == 0.0 and t_end < duration:
        v_end = float(excitation.v[-1])
        after = (
            "the base stays at rest at its last position"
            if abs(v_end) <= 1e-9 * float(np.max(np.abs(excitation.v)))  # 0 but for round-off
            else f"the base moves on at its last velocity, {v_end:.4g} m/s"
        )
        return [
            f"the {excitation.label} ends at t = {t_end:g} s, before the end of the {duration:g} s window: "
            f"after its last sample {after}; shorten duration or give a longer record"
        ]
    return []


def _late(label: str, start: float, duration: float) -> str:
    return (
        f"the excitation ({label}) first moves the base at t = {start:g} s, not before the end of the "
        f"{duration:g} s window, so the window holds no base motion; lengthen duration or start the excitation earlier"
    )


def _check_size(n_rec: int, n_steps: float, packed, step_name: str) -> None:  # type: ignore[no-untyped-def]
    """Refuse a run whose step count or stored series is out of all proportion."""
    if n_steps > MAX_STEPS:
        raise InputError(
            f"settle + duration need {n_steps:.3g} steps of {step_name}, more than the limit of {MAX_STEPS:.0e}; "
            "shorten the run or enlarge the step"
        )
    width = 3 * len(packed.node_names) + 2 * len(packed.element_names) + len(packed.section_names)
    size = 8.0 * n_rec * width
    if size > MAX_RECORD_BYTES:
        raise InputError(
            f"output_dt [s]: {n_rec} samples would take {size / 1024**3:.3g} GiB; "
            "enlarge output_dt or pass output_dt=None for peaks only"
        )


def settle_seconds(settle: str | float) -> float | None:
    """``None`` for ``"static"``, else the settling time [s] (validated, >= 0)."""
    if isinstance(settle, str):
        if settle != "static":
            raise InputError(f"settle must be 'static' or a number of seconds >= 0, got {settle!r}")
        return None
    return finite("settle [s]", settle, minimum=0.0)
