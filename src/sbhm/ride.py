"""Ride records: a long measured cab-floor motion through a model, with ISO 2631-1
metrics at the floor, the seat surface and the head, and the r.m.s. spinal forces."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from sbhm._checks import finite
from sbhm.criteria.iso2631_1 import VibrationMetrics, vibration_metrics
from sbhm.errors import InputError
from sbhm.excitation import Excitation, PiecewiseAcceleration
from sbhm.model import BASE, Model
from sbhm.result import SolverInfo
from sbhm.simulate import DEFAULT_SOLVER, simulate


@dataclass(frozen=True)
class SectionForceStats:
    """Force statistics of one section over the record [N], compression positive:
    ``mean_N``, ``rms_N`` (r.m.s. about the mean: the vibration part), and the extremes."""

    mean_N: float
    rms_N: float
    max_compression_N: float
    max_tension_N: float


@dataclass(frozen=True, eq=False)
class RideReport:
    """ISO 2631-1 metrics (weighting ``weighting``) of the floor (``base``), the seat
    surface (node ``seat``, or the base for a model without a seat DOF) and the head, and
    the section-force statistics of one ride record."""

    model: str
    duration_s: float
    sample_rate_hz: float
    weighting: str
    solver: SolverInfo
    floor: VibrationMetrics
    seat: VibrationMetrics
    head: VibrationMetrics
    sections: dict[str, SectionForceStats]

    def to_dict(self) -> dict[str, Any]:
        def metrics(m: VibrationMetrics) -> dict[str, float]:
            return {"a_w_m_s2": m.a_w, "mtvv_m_s2": m.mtvv, "vdv_m_s175": m.vdv, "crest_factor": m.crest_factor}

        return {
            "model": self.model,
            "duration_s": self.duration_s,
            "sample_rate_hz": self.sample_rate_hz,
            "weighting": self.weighting,
            "solver": asdict(self.solver),
            "floor": metrics(self.floor),
            "seat": metrics(self.seat),
            "head": metrics(self.head),
            "sections": {n: asdict(s) for n, s in self.sections.items()},
        }


def ride(
    model: Model,
    excitation: Excitation,
    *,
    duration: float | None = None,
    solver: Literal["euler", "rk4", "adaptive"] = DEFAULT_SOLVER,
    dt: float | None = None,
    sample_rate: float = 1000.0,
    weighting: Literal["k", "d"] = "k",
) -> RideReport:
    """Simulate a ride record and evaluate it.

    Parameters
    ----------
    model : Model
    excitation : Excitation
        Cab-floor motion, typically ``sbhm.from_csv(path)`` (acceleration in m/s²).
    duration : float, optional
        Seconds to simulate; default: to the last sample of a record excitation.
    solver, dt
        As :func:`sbhm.simulate` (default ``adaptive``: on a 60 s band-limited noise record
        at 1 kHz through the SBHM it took 5x fewer right-hand-side evaluations than RK4 at
        1e-4 s, with the same head a_w to 1e-8 relative; measured once, project's own).
    sample_rate : float
        Rate [Hz] at which the responses are stored and evaluated (>= 250 Hz for the
        weighting filters; default 1 kHz). Memory grows with ``duration * sample_rate``.
    weighting : {"k", "d"}
        ISO 2631-1 weighting: ``k`` vertical (seated, z), ``d`` horizontal.
    """
    rate = finite("sample_rate [Hz]", sample_rate, minimum=0.0, strict=True)
    if duration is None:
        if not isinstance(excitation, PiecewiseAcceleration) or excitation.t[-1] <= 0:
            raise InputError("duration [s] is needed unless the excitation is a record with samples after t = 0")
        duration = float(excitation.t[-1])
    res = simulate(model, excitation, duration=duration, solver=solver, dt=dt, output_dt=1.0 / rate)
    fs = 1.0 / (res.time[1] - res.time[0]) if res.time.size > 1 else rate
    seat_node = model.roles.seat or BASE  # no seat role: the base (a note in the docs)
    head_node = model.roles.head
    if head_node is None:
        raise InputError(f"model {model.name!r} names no head node (roles.head) to evaluate")

    def metrics(node: str) -> VibrationMetrics:
        return vibration_metrics(res.node(node, "a"), fs, weighting)

    sections = {}
    for name in res.section_names:
        f = res.section(name)
        sections[name] = SectionForceStats(
            float(f.mean()), float(f.std()), float(max(f.max(), 0.0)), float(max(-f.min(), 0.0))
        )
    return RideReport(
        model=res.model_name,
        duration_s=float(res.time[-1]),
        sample_rate_hz=float(fs),
        weighting=weighting,
        solver=res.solver,
        floor=metrics(BASE),
        seat=metrics(seat_node),
        head=metrics(head_node),
        sections=sections,
    )


__all__ = ["RideReport", "SectionForceStats", "ride"]
