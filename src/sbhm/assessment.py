"""Assessment: every injury criterion that applies to a run or to a measured channel.

Channels are filtered first with their SAE J211-1 channel-class defaults
(:data:`sbhm.criteria.CHANNEL_CFC`), as crash practice does; ``filter=False`` turns it off.
Criterion names: ``dri`` (seat, or base, acceleration), ``lumbar_compression``
(section ``lumbar``), ``neck_tension`` and ``neck_compression`` (section ``cervical``:
axial force only in a 1-D model), ``hic15`` and ``hic36`` (head acceleration, kinematic:
0 at rest, in g), and ``iso2631_vdv`` (seat VDV, for records of at least 1 s).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Sequence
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

#: what a measured channel is, and the criteria that judge it: an acceleration of the head
#: (HIC) or of the seat (DRI, and VDV for 1 s or more), a force in the lumbar spine or the
#: (upper) neck. docs/criteria.md, "Which criteria judge a measured channel".
CHANNEL_ROLES: dict[str, dict[str, tuple[str, ...]]] = {
    "acceleration": {"head": ("hic15", "hic36"), "seat": ("dri", "iso2631_vdv")},
    "force": {"lumbar": ("lumbar_compression",), "neck": ("neck_tension", "neck_compression")},
}

#: words in a channel's name that give its role (the name split at every character that is
#: not a letter or a digit, case ignored): ``head [g]``, ``Seat pan Az``, ``lumbar Fz``,
#: ``T12-L1``, ``upper neck Fz``, ``cervical``.
ROLE_WORDS: dict[str, frozenset[str]] = {
    "head": frozenset({"head", "hic"}),
    "seat": frozenset({"seat", "pan", "cushion", "pelvis", "base", "floor", "cab"}),
    "lumbar": frozenset({"lumbar", "lumbosacral", "t12", "l1", "l2", "l3", "l4", "l5"}),
    "neck": frozenset({"neck", "cervical", "c1", "c7", "oc"}),
}


def channel_role(name: str, kind: Kind) -> str | None:
    """The role of a channel named ``name`` (its roles of ``kind`` whose words the name
    contains), or None when no role, or more than one, matches."""
    words = {w for w in re.split(r"[^0-9a-z]+", name.lower()) if w}
    found = [role for role in CHANNEL_ROLES.get(kind, {}) if words & ROLE_WORDS[role]]
    return found[0] if len(found) == 1 else None


def criteria_for(kind: Kind, *, role: str | None = None, criteria: Sequence[str] | None = None) -> tuple[str, ...]:
    """The criterion names that judge a channel of ``kind``: those of its ``role``, or the
    ``criteria`` named (which must belong to ``kind``)."""
    if kind not in CHANNEL_ROLES:
        raise InputError(f"kind must be acceleration or force, got {kind!r}")
    roles = CHANNEL_ROLES[kind]
    allowed = tuple(c for names in roles.values() for c in names)
    if criteria:
        for c in criteria:
            if c not in allowed:
                raise InputError(f"criterion {c!r} does not judge a {kind}; choose from {', '.join(allowed)}")
        return tuple(dict.fromkeys(criteria))
    if role is None:
        raise InputError(
            f"the {kind} channel's role is not known: give role= ({' or '.join(roles)}) or criteria= ({', '.join(allowed)})"
        )
    if role not in roles:
        raise InputError(f"role of a {kind} channel must be {' or '.join(roles)}, got {role!r}")
    return roles[role]


def assess_signal(
    time: Any, values: Any, kind: Kind, *, role: str | None = None, criteria: Sequence[str] | None = None,
    filter: bool = True,
) -> Assessment:
    """The criteria of one measured channel (SI units: m/s^2 upward with gravity excluded,
    or N compression positive) that apply to what it is.

    ``role`` says what the channel is (:data:`CHANNEL_ROLES`): an acceleration of the
    ``"head"`` gives ``hic15`` and ``hic36``, of the ``"seat"`` ``dri`` (and
    ``iso2631_vdv`` for 1 s or more); a force in the ``"lumbar"`` spine gives
    ``lumbar_compression``, in the ``"neck"`` ``neck_tension`` and ``neck_compression``.
    ``criteria`` names the criteria instead (any of the kind's). One of the two is needed:
    a lumbar force is not judged against the neck limits, nor a head acceleration by DRI.
    :func:`channel_role` infers the role from a column name."""
    from sbhm._checks import series, time_column

    chosen = criteria_for(kind, role=role, criteria=criteria)
    v = series("signal", values, min_samples=3)
    t = time_column(time, v.size, "signal")
    out: dict[str, Criterion] = {}
    channels: dict[str, Channel] = {}
    notes: list[str] = []
    d = h15 = h36 = None
    wants = CHANNEL_ROLES[kind]
    needs = {r for r, names in wants.items() if set(names) & set(chosen)}
    if kind == "acceleration":
        d, h15, h36 = _acceleration_criteria(t, v if "seat" in needs else None, v if "head" in needs else None, filter, out,
                                             channels, notes, simulated=False)
        if "iso2631_vdv" not in chosen:
            notes = [n for n in notes if not n.startswith("iso2631_vdv")]
    else:
        _force_criteria(t, v if "lumbar" in needs else None, v if "neck" in needs else None, filter, out, channels)
    kept = {n: c for n, c in out.items() if n in chosen}
    return Assessment(kept, channels, d if "dri" in chosen else None, h15 if "hic15" in chosen else None,
                      h36 if "hic36" in chosen else None, tuple(notes))


__all__ = ["CHANNEL_ROLES", "ROLE_WORDS", "Assessment", "Channel", "assess", "assess_signal", "channel_role", "criteria_for"]
