"""Assessment: every injury criterion that applies to a run or to a measured channel.

Channels are filtered first with their SAE J211-1 channel-class defaults
(:data:`sbhm.criteria.CHANNEL_CFC`), as crash practice does; ``filter=False`` turns it off.
Criterion names: ``dri`` (seat, or base, acceleration), ``lumbar_compression``
(section ``lumbar``), ``neck_tension`` and ``neck_compression`` (section ``cervical``:
axial force only in a 1-D model), ``hic15`` and ``hic36`` (head acceleration, kinematic:
0 at rest, in g), and ``iso2631_vdv`` (seat VDV, for records of at least 1 s).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from sbhm.criteria import (
    Criterion,
    DriResult,
    HicResult,
    dri,
    filter_channel,
    hic15,
    hic36,
    lumbar_compression,
    neck_axial,
    sample_rate,
    vibration_metrics,
)
from sbhm.errors import InputError
from sbhm.model import BASE, GRAVITY
from sbhm.result import Result

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

#: ISO 2631-1:1997 Annex B.3.1 (health guidance caution zone): its lower bound for VDV
#: [m/s^1.75], here with the record taken as the whole daily exposure (a screening value).
VDV_CAUTION_LOWER = 8.5
VDV_SOURCE = "ISO 2631-1:1997 Annex B.3.1, lower bound of the health guidance caution zone (record = daily exposure)"


@dataclass(frozen=True, eq=False)
class Channel:
    """One channel as assessed: time [s], raw and filtered values (SI), its CFC (0: none)."""

    name: str
    time: np.ndarray = field(repr=False)
    raw: np.ndarray = field(repr=False)
    filtered: np.ndarray = field(repr=False)
    cfc: int


@dataclass(frozen=True, eq=False)
class Assessment:
    """Criteria by name, with the details the plots need."""

    criteria: dict[str, Criterion]
    channels: dict[str, Channel]
    dri: DriResult | None = None
    hic15: HicResult | None = None
    hic36: HicResult | None = None
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """``{"criteria": {NAME: {"value", "limit", "unit", "source", "passed", "margin"}}}``."""
        return {"criteria": {n: c.to_dict() for n, c in self.criteria.items()}}

    def plot(self) -> "Figure":
        """DRI compression history, filtered vs raw channels, the HIC15 window marked."""
        from sbhm.plotting import plot_assessment

        return plot_assessment(self)


def _filtered(name: str, time: np.ndarray, raw: np.ndarray, kind: str, enabled: bool) -> Channel:
    from sbhm.criteria import default_cfc

    cfc = default_cfc(kind) if enabled else 0
    try:
        values = filter_channel(raw, sample_rate(time), kind, enabled=enabled)
    except InputError as exc:
        hint = "; sample finer (simulate output_dt <= 1e-4 s) or turn filtering off" if enabled else ""
        raise InputError(f"{name}: {exc}{hint}") from None
    return Channel(name, time, np.asarray(raw, dtype=float), np.asarray(values, dtype=float), cfc)


def _acceleration_criteria(
    time: np.ndarray, seat: np.ndarray | None, head: np.ndarray | None, enabled: bool, out: dict, channels: dict, notes: list,
    *, simulated: bool,
) -> tuple[DriResult | None, HicResult | None, HicResult | None]:
    """DRI, HIC and (for 1 s or more) the seat VDV. A simulated run starts at rest by
    construction, so the ISO 2631-1 start-up check is off for it; for a measured record
    its warning becomes a note (and no Python warning is raised twice)."""
    d = h15 = h36 = None
    if seat is not None:
        ch = _filtered("seat acceleration", time, seat, "seat_acceleration", enabled)
        channels["seat_acceleration"] = ch
        d = dri(ch.filtered, time)
        out["dri"] = d.criterion()
        if time[-1] - time[0] >= 1.0:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                metrics = vibration_metrics(ch.raw, sample_rate(time), "k", check_start=not simulated)
            notes.extend(f"iso2631_vdv: {w}" for w in metrics.warnings)
            vdv = metrics.vdv
            out["iso2631_vdv"] = Criterion.make("iso2631_vdv", vdv, VDV_CAUTION_LOWER, "m/s^1.75", VDV_SOURCE)
        else:
            notes.append("iso2631_vdv needs a record of at least 1 s (ISO 2631-1 running r.m.s.)")
    if head is not None:
        ch = _filtered("head acceleration", time, head, "head_acceleration", enabled)
        channels["head_acceleration"] = ch
        g = ch.filtered / GRAVITY
        h15, h36 = hic15(g, time), hic36(g, time)
        out["hic15"] = h15.criterion()
        out["hic36"] = h36.criterion()
    return d, h15, h36


def _force_criteria(time: np.ndarray, lumbar: np.ndarray | None, neck: np.ndarray | None, enabled: bool, out: dict, channels: dict) -> None:
    if lumbar is not None:
        ch = _filtered("lumbar force", time, lumbar, "lumbar_force", enabled)
        channels["lumbar_force"] = ch
        out["lumbar_compression"] = lumbar_compression(ch.filtered, time)
    if neck is not None:
        ch = _filtered("neck force", time, neck, "neck_force", enabled)
        channels["neck_force"] = ch
        tension, compression = neck_axial(ch.filtered, time)
        out["neck_tension"] = tension
        out["neck_compression"] = compression


def assess(result: Result, *, filter: bool = True) -> Assessment:
    """Every criterion that applies to a simulation result (its stored time series).

    The model's roles (:class:`sbhm.Roles`) say which channels to read: the seat
    surface's acceleration (``roles.seat``; the base when the model names none, as the
    published models without a seat DOF) for the DRI, the head's (``roles.head``) for
    HIC, the sections ``roles.lumbar`` and ``roles.neck`` for the force criteria. A role
    the model does not name leaves its criteria out with a note saying so.
    """
    if not isinstance(result, Result):
        raise InputError(f"assess needs a sbhm Result, got {type(result).__name__}")
    if result.time.size < 3:
        raise InputError("assess needs the stored time series: run simulate with output_dt (e.g. 1e-4 s), not None")
    criteria: dict[str, Criterion] = {}
    channels: dict[str, Channel] = {}
    notes: list[str] = []
    roles = result.roles
    seat = result.node(roles.seat or BASE, "a")
    if roles.seat is None:
        notes.append("dri: computed from the base acceleration; the model names no seat-surface node (roles.seat)")
    head = result.node(roles.head, "a") if roles.head is not None else None
    if head is None:
        notes.append("hic15, hic36: not computed; the model names no head node (roles.head)")
    d, h15, h36 = _acceleration_criteria(result.time, seat, head, filter, criteria, channels, notes, simulated=True)
    lumbar = result.section(roles.lumbar) if roles.lumbar is not None else None
    if lumbar is None:
        notes.append("lumbar_compression: not computed; the model names no lumbar section (roles.lumbar)")
    neck = result.section(roles.neck) if roles.neck is not None else None
    if neck is None:
        notes.append("neck_tension, neck_compression: not computed; the model names no neck section (roles.neck)")
    _force_criteria(result.time, lumbar, neck, filter, criteria, channels)
    return Assessment(criteria, channels, d, h15, h36, tuple(notes))


Kind = Literal["acceleration", "force"]


def assess_signal(time: Any, values: Any, kind: Kind, *, filter: bool = True) -> Assessment:
    """The criteria of one measured channel (SI units: m/s^2 upward with gravity excluded,
    or N compression positive): an acceleration gives ``dri``, ``hic15``, ``hic36`` (and
    ``iso2631_vdv`` for 1 s or more); a force gives ``lumbar_compression``, ``neck_tension``
    and ``neck_compression`` (read the ones that match the channel)."""
    from sbhm._checks import series, time_column

    v = series("signal", values, min_samples=3)
    t = time_column(time, v.size, "signal")
    criteria: dict[str, Criterion] = {}
    channels: dict[str, Channel] = {}
    notes: list[str] = []
    d = h15 = h36 = None
    if kind == "acceleration":
        d, h15, h36 = _acceleration_criteria(t, v, v, filter, criteria, channels, notes, simulated=False)
    elif kind == "force":
        _force_criteria(t, v, v, filter, criteria, channels)
    else:
        raise InputError(f"kind must be acceleration or force, got {kind!r}")
    return Assessment(criteria, channels, d, h15, h36, tuple(notes))


__all__ = ["Assessment", "Channel", "assess", "assess_signal"]
