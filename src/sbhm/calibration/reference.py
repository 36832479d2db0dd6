"""Reference runs to calibrate against: CSV channels in SI units, paired with their excitation.

A reference case is one run of the real thing (a MADYMO or LS-DYNA dummy, a sled or drop
test) under one base motion: a time column and one or more channels. Inside sbhm every
channel is in SI units with the model's sign conventions (docs/physics.md §1):

* forces in N, **compression positive**; accelerations in m/s², **upward positive, gravity
  excluded** (0 at rest, as :attr:`sbhm.Result.acceleration`); displacements and
  deflections in m, velocities in m/s;
* time in s from the start of the excitation (window time ``t = 0``, after settling).

Channel names (what each column is compared with in the model):

=====================  ==========================================  =================
channel name           model quantity                              default unit
=====================  ==========================================  =================
``<section>``          section force (``lumbar``, ``cervical``…)   N
``<element>.force``    element force                               N
``<element>.deflection`` element deflection (compression positive) m
``<node>.a``           node acceleration (``head.a``, ``seat.a``)  m/s2
``<node>.v``           node velocity                               m/s
``<node>.u``           node displacement                           m
=====================  ==========================================  =================

Units come from the column header, ``lumbar [kN]``, ``lumbar (kN)`` or a suffix
``lumbar_kN`` / ``head.a_g`` / ``head.a_m_s2`` (so that the ``timeseries.csv`` written by
``sbhm simulate`` is itself a valid reference), or from ``units={"lumbar": "kN"}``.
Known units: force ``N``, ``kN``, ``lbf``; acceleration ``m/s2`` (``m/s^2``, ``m_s2``),
``g`` (9.80665 m/s²); length ``m``, ``mm``; velocity ``m/s``; time ``s``, ``ms``.
A channel without a unit is taken in the default unit of its quantity (recorded in
:attr:`ReferenceCase.units`).

Sign check: crash-test data are often SAE J211 style, with spinal forces **tension
positive**. Such a file is accepted only with ``tension_positive=True`` (every force
channel is then negated). Without the flag, a spinal force channel (``seat_base``,
``buttock``, ``lumbar``, ``thoracic``, ``cervical``, ``head_roof``) whose first large
excursion from its initial value (the first sample beyond half its largest excursion)
has the opposite sign of the excitation's first large base acceleration (an upthrow
first pushes the spine into compression) is refused with an :class:`~sbhm.InputError`
naming the flag; ``check_sign=False`` turns the check off (the check is skipped for
sine vibration, whose forces have no leading sign).
"""

from __future__ import annotations

import hashlib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sbhm.errors import InputError
from sbhm.excitation import (
    Excitation,
    HalfSine,
    PiecewiseAcceleration,
    Sine,
    from_csv,
    half_sine,
    no_motion,
    read_signal_csv,
    upthrow,
    velocity_table,
)
from sbhm.model import GRAVITY

LBF = 4.4482216152605  # N per pound-force (exact by definition)

#: quantity -> {unit: factor to SI}; the first unit is the SI default
UNITS: dict[str, dict[str, float]] = {
    "force": {"N": 1.0, "kN": 1e3, "lbf": LBF},
    "acceleration": {"m/s2": 1.0, "g": GRAVITY},
    "velocity": {"m/s": 1.0},
    "length": {"m": 1.0, "mm": 1e-3},
    "time": {"s": 1.0, "ms": 1e-3},
}

#: spelling -> canonical unit (matched after case folding, spaces removed)
_ALIASES = {
    "n": "N", "kn": "kN", "lbf": "lbf", "lb": "lbf",
    "m/s2": "m/s2", "m/s^2": "m/s2", "m/s²": "m/s2", "m_s2": "m/s2", "ms-2": "m/s2", "mps2": "m/s2",
    "g": "g", "m/s": "m/s", "m_s": "m/s", "mps": "m/s", "m": "m", "mm": "mm", "s": "s", "ms": "ms",
}
#: header suffixes (case sensitive, after an underscore) -> canonical unit
_SUFFIXES = {"kN": "kN", "N": "N", "lbf": "lbf", "g": "g", "m_s2": "m/s2", "m_s": "m/s", "mm": "mm", "m": "m",
             "s": "s", "ms": "ms"}
_SUFFIX_RE = re.compile(r"^(?P<name>.+?)_(?P<unit>kN|N|lbf|g|m_s2|m_s|mm|m|ms|s)$")
_BRACKET_RE = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")

#: channel suffix -> (quantity kind, what it reads in the model)
_NODE_QUANTITIES = {"a": "acceleration", "v": "velocity", "u": "length"}
_ELEMENT_QUANTITIES = {"force": "force", "deflection": "length"}
#: sections whose first excursion under an upward shock is compression (sign check)
SPINAL = ("seat_base", "buttock", "lumbar", "thoracic", "cervical", "head_roof")

_TIME_NAMES = ("time", "t")


@dataclass(frozen=True)
class ChannelKind:
    """What a channel name refers to in a model.

    ``target`` is ``"section"``, ``"element"`` or ``"node"``; ``name`` the section,
    element or node; ``quantity`` one of ``force``, ``length`` (deflection or
    displacement), ``velocity``, ``acceleration``; ``field`` the model result read:
    ``force``, ``deflection``, ``u``, ``v`` or ``a``.
    """

    target: str
    name: str
    quantity: str
    field: str

    @property
    def si_unit(self) -> str:
        return next(iter(UNITS[self.quantity]))


def channel_kind(channel: str) -> ChannelKind:
    """Parse a channel name (see the module table) into what it reads in the model."""
    if not isinstance(channel, str) or not channel.strip():
        raise InputError(f"a channel name must be a non-empty string, got {channel!r}")
    base, dot, suffix = channel.rpartition(".")
    if dot and base:
        if suffix in _NODE_QUANTITIES:
            return ChannelKind("node", base, _NODE_QUANTITIES[suffix], suffix)
        if suffix in _ELEMENT_QUANTITIES:
            return ChannelKind("element", base, _ELEMENT_QUANTITIES[suffix], suffix)
        raise InputError(
            f"channel {channel!r}: unknown quantity {suffix!r}; use a section name, <element>.force, "
            "<element>.deflection, <node>.a, <node>.v or <node>.u"
        )
    return ChannelKind("section", channel, "force", "force")


def canonical_unit(unit: str) -> str:
    """``'KN'`` → ``'kN'``, ``'m/s^2'`` → ``'m/s2'``; an unknown spelling raises InputError."""
    key = str(unit).strip().replace(" ", "")
    if key in _SUFFIXES:
        return _SUFFIXES[key]
    folded = key.casefold()
    if folded in _ALIASES:
        return _ALIASES[folded]
    known = ", ".join(u for units in UNITS.values() for u in units)
    raise InputError(f"unknown unit {unit!r}; use one of {known}")


def unit_factor(quantity: str, unit: str, channel: str) -> float:
    """Factor from ``unit`` to SI for ``quantity``; InputError when they do not fit."""
    canon = canonical_unit(unit)
    table = UNITS[quantity]
    if canon not in table:
        raise InputError(
            f"channel {channel!r} holds {quantity} values but its unit is {unit!r}; use {' or '.join(table)}"
        )
    return table[canon]


def split_header(header: str) -> tuple[str, str | None]:
    """``'lumbar [kN]'`` → ``('lumbar', 'kN')``; ``'head.a_m_s2'`` → ``('head.a', 'm/s2')``;
    ``'lumbar'`` → ``('lumbar', None)``. A suffix is taken as a unit only where it fits
    the quantity the rest of the name stands for (``head.u_m`` is a displacement in m,
    ``seat_m`` stays a section named ``seat_m``)."""
    text = header.strip()
    m = _BRACKET_RE.match(text)
    if m and m.group("name"):
        return m.group("name").strip(), m.group("unit").strip()
    m = _SUFFIX_RE.match(text)
    if m:
        name, unit = m.group("name"), _SUFFIXES[m.group("unit")]
        quantity = "time" if name.casefold() in _TIME_NAMES else _quantity_or_none(name)
        if quantity is not None and unit in UNITS[quantity]:
            return name, unit
    return text, None


def _quantity_or_none(name: str) -> str | None:
    try:
        return channel_kind(name).quantity
    except InputError:
        return None


def sha256_of(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


# --------------------------------------------------------------------------- the case


@dataclass(frozen=True, eq=False)
class ReferenceCase:
    """One reference run: its excitation and channels on a time grid, in SI units.

    Parameters
    ----------
    name : str
        Case name (default: the file stem).
    excitation : Excitation
        The base motion the reference was run under (``sbhm.upthrow(...)`` etc.).
    time : array
        Sample times [s] from the start of the excitation, >= 0, strictly increasing.
    channels : dict
        Channel name (see the module table) → values in SI, compression positive.
    source, sha256 : optional
        The reference file and the SHA-256 of its bytes (provenance).
    units : dict
        Channel → the unit the file gave (or the default assumed), for the record.
    excitation_spec : str, optional
        The excitation as written in a case spec (``upthrow:peak_velocity=5``).
    excitation_files : dict
        Base-motion files the excitation was read from → their SHA-256.
    tension_positive : bool
        Whether the force channels were converted from tension positive.
    """

    name: str
    excitation: Excitation
    time: np.ndarray = field(repr=False)
    channels: dict[str, np.ndarray] = field(repr=False)
    source: Path | None = None
    sha256: str | None = None
    units: dict[str, str] = field(default_factory=dict)
    excitation_spec: str | None = None
    excitation_files: dict[str, str] = field(default_factory=dict)
    tension_positive: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a reference case needs a non-empty name, got {self.name!r}")
        if not isinstance(self.excitation, (PiecewiseAcceleration, HalfSine, Sine)):
            raise InputError(
                f"reference case {self.name!r}: excitation must be a sbhm excitation (sbhm.upthrow(...) etc.), "
                f"got {type(self.excitation).__name__}"
            )
        t = np.array(self.time, dtype=float).ravel()
        if t.size < 3:
            raise InputError(f"reference case {self.name!r}: at least 3 samples are needed, got {t.size}")
        if not np.all(np.isfinite(t)):
            raise InputError(f"reference case {self.name!r}: times must be finite")
        if t[0] < 0:
            raise InputError(
                f"reference case {self.name!r}: times must be >= 0 s from the start of the excitation, got {t[0]:g} s; "
                "shift the time column (or use the excitation's start= parameter)"
            )
        if np.any(np.diff(t) <= 0):
            raise InputError(f"reference case {self.name!r}: times must be strictly increasing")
        if not isinstance(self.channels, Mapping) or not self.channels:
            raise InputError(f"reference case {self.name!r} has no channels")
        chans: dict[str, np.ndarray] = {}
        for ch, values in self.channels.items():
            channel_kind(ch)
            v = np.array(values, dtype=float).ravel()
            if v.size != t.size:
                raise InputError(f"reference case {self.name!r}: channel {ch!r} has {v.size} values for {t.size} times")
            if not np.all(np.isfinite(v)):
                raise InputError(f"reference case {self.name!r}: channel {ch!r} has non-finite values")
            v.setflags(write=False)
            chans[ch] = v
        t.setflags(write=False)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "channels", chans)
        object.__setattr__(self, "units", {ch: self.units.get(ch, channel_kind(ch).si_unit) for ch in chans})
        if self.source is not None:
            object.__setattr__(self, "source", Path(self.source))

    @property
    def duration(self) -> float:
        """Last sample time [s]: the simulated window covers [0, duration]."""
        return float(self.time[-1])

    def select(self, channels: Sequence[str]) -> "ReferenceCase":
        """The same case with only ``channels`` (InputError for a channel it lacks)."""
        missing = [c for c in channels if c not in self.channels]
        if missing:
            raise InputError(
                f"reference case {self.name!r} has no channel {missing[0]!r}; it has {', '.join(self.channels)}"
            )
        return ReferenceCase(
            self.name, self.excitation, self.time, {c: self.channels[c] for c in channels}, self.source,
            self.sha256, {c: self.units[c] for c in channels}, self.excitation_spec, dict(self.excitation_files),
            self.tension_positive,
        )

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (provenance): file and hash, excitation, channels, grid."""
        dt = np.diff(self.time)
        return {
            "name": self.name,
            "reference": {"path": str(self.source) if self.source else None, "sha256": self.sha256},
            "excitation": describe_excitation(self.excitation, self.excitation_spec, self.excitation_files),
            "channels": {c: {"unit_in_file": self.units[c], "si_unit": channel_kind(c).si_unit} for c in self.channels},
            "tension_positive_converted": self.tension_positive,
            "samples": int(self.time.size),
            "t_start_s": float(self.time[0]),
            "t_end_s": float(self.time[-1]),
            "dt_s": float(np.median(dt)),
        }

    def to_csv(self, path: str | Path) -> Path:
        """Write ``time [s]`` and the channels in SI (``lumbar [N]``, ``head.a [m/s2]``)."""
        p = Path(path)
        names = list(self.channels)
        header = ["time [s]"] + [f"{c} [{channel_kind(c).si_unit}]" for c in names]
        data = np.column_stack([self.time] + [self.channels[c] for c in names])
        lines = [",".join(header)] + [",".join(f"{x:.10g}" for x in row) for row in data]
        p.write_text("\n".join(lines) + "\n")
        return p


def describe_excitation(exc: Excitation, spec: str | None = None, files: Mapping[str, str] | None = None) -> dict[str, Any]:
    """A JSON-ready description: label, the spec string if known, file hashes, and the
    exact base acceleration for short piecewise ones (knots ``t``, values ``a``, slopes
    ``s``: ``a(t) = a_j + s_j (t - t_j)``) or the parameters of a half-sine or sine."""
    out: dict[str, Any] = {"label": exc.label, "spec": spec, "files": dict(files or {})}
    if isinstance(exc, PiecewiseAcceleration):
        out["kind"] = "piecewise_acceleration"
        if exc.t.size <= 200:
            out["t_s"] = exc.t.tolist()
            out["a_m_s2"] = exc.a.tolist()
            out["slope_m_s3"] = exc.s.tolist()
        else:
            out["knots"] = int(exc.t.size)
    elif isinstance(exc, HalfSine):
        out.update(kind="half_sine", peak_m_s2=exc.peak, duration_s=exc.duration, start_s=exc.start)
    elif isinstance(exc, Sine):
        out.update(kind="sine", amplitude_m_s2=exc.amplitude, frequency_hz=exc.frequency)
    return out


# --------------------------------------------------------------------------- reading


def load_reference(
    path: str | Path,
    excitation: Excitation,
    *,
    channels: Sequence[str] | Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    tension_positive: bool = False,
    check_sign: bool = True,
    name: str | None = None,
    excitation_spec: str | None = None,
    excitation_files: Mapping[str, str] | None = None,
) -> ReferenceCase:
    """Read a reference CSV: first column time, then one or more channels.

    Parameters
    ----------
    path : str or Path
        CSV with a header row (``time [s], lumbar [kN], head.a [g]``); without a header
        the file must have exactly one channel, named by ``channels=["lumbar"]``.
    excitation : Excitation
        The base motion the reference was run under.
    channels : list or dict, optional
        Channels to keep, by channel name (``["lumbar", "cervical"]``), or a mapping
        channel name → column header for files with their own names
        (``{"lumbar": "Lumbar Fz"}``). Default: every column.
    units : dict, optional
        Units by channel name (or column name), ``{"lumbar": "kN", "time": "ms"}``, for
        columns whose header has none; a unit that contradicts the header is refused.
    tension_positive : bool
        The force channels are tension positive (SAE J211 style): negate them.
    check_sign : bool
        Refuse spinal force channels that look tension positive (module docstring).
    name : str, optional
        Case name (default: the file stem).

    Returns
    -------
    ReferenceCase
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"reference file {p} does not exist" if not p.exists() else f"reference file {p} is not a file")
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    header, data = _read_table(p)
    units = {str(k): str(v) for k, v in (units or {}).items()}
    width = data.shape[1]
    if width < 2:
        raise InputError(f"reference file {p} needs a time column and at least one channel column")

    # columns: (column label, channel name, unit from header)
    if header is None:
        if width != 2:
            raise InputError(f"reference file {p} has {width - 1} signal columns but no header row naming them")
        if channels is None or len(channels) != 1:
            raise InputError(f"reference file {p} has no header row: name its one channel (channels=['lumbar'])")
        only = next(iter(channels))
        columns = [("column 2", only, None)]
        time_label, time_unit = "time", None
    else:
        time_label, time_unit = split_header(header[0])
        parsed = [split_header(h) for h in header[1:]]
        columns = []
        for raw, (cname, cunit) in zip(header[1:], parsed):
            columns.append((raw, cname, cunit))
        if channels is not None:
            columns = _pick(p, columns, channels)
    # time
    t_unit = _merge_unit(time_unit, units.get("time", units.get(time_label)), "time") or "s"
    t = data[:, 0] * unit_factor("time", t_unit, "time")

    chans: dict[str, np.ndarray] = {}
    used_units: dict[str, str] = {}
    for label, ch, hunit in columns:
        kind = channel_kind(ch)
        unit = _merge_unit(hunit, units.get(ch, units.get(label)), ch) or kind.si_unit
        factor = unit_factor(kind.quantity, unit, ch)
        if ch in chans:
            raise InputError(f"reference file {p} has the channel {ch!r} twice")
        index = (header.index(label) if header is not None else 1)
        values = data[:, index] * factor
        if tension_positive and kind.quantity == "force":
            values = -values
        chans[ch] = values
        used_units[ch] = canonical_unit(unit)
    unknown = set(units) - set(chans) - {"time", time_label} - {label for label, _, _ in columns}
    if unknown:
        raise InputError(f"units given for {sorted(unknown)[0]!r}, which is not a channel of {p}")

    case = ReferenceCase(
        name or p.stem, excitation, t, chans, p, sha256_of(p), used_units,
        excitation_spec, dict(excitation_files or {}), bool(tension_positive),
    )
    if check_sign:
        check_signs(case, tension_positive=tension_positive)
    return case


def _merge_unit(header_unit: str | None, given: str | None, channel: str) -> str | None:
    if header_unit is not None and given is not None and canonical_unit(header_unit) != canonical_unit(given):
        raise InputError(f"channel {channel!r}: the file header says {header_unit!r} but units= says {given!r}")
    return given if header_unit is None else header_unit


def _pick(p: Path, columns: list[tuple[str, str, str | None]], channels: Sequence[str] | Mapping[str, str]) -> list:
    by_name = {c[1]: c for c in columns}
    by_label = {c[0]: c for c in columns}
    picked = []
    if isinstance(channels, Mapping):
        for ch, col in channels.items():
            hit = by_label.get(col) or by_name.get(col)
            if hit is None:
                raise InputError(f"reference file {p} has no column {col!r} (for channel {ch!r})")
            picked.append((hit[0], ch, hit[2]))
    else:
        for ch in channels:
            if ch not in by_name:
                raise InputError(
                    f"reference file {p} has no channel {ch!r}; its columns are {', '.join(c[0] for c in columns)}"
                )
            picked.append(by_name[ch])
    if not picked:
        raise InputError(f"reference file {p}: choose at least one channel")
    return picked


def _read_table(p: Path) -> tuple[list[str] | None, np.ndarray]:
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"reference file {p} is not a UTF-8 text (CSV) file") from None
    lines = [(n, ln) for n, ln in enumerate(text.splitlines(), start=1) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"reference file {p} is empty")
    first = [c.strip() for c in lines[0][1].split(",")]
    header = None
    try:
        float(first[0])
    except ValueError:
        header = first
        lines = lines[1:]
        if len(set(header)) != len(header):
            raise InputError(f"reference file {p} has a repeated column name in its header")
    width = len(header) if header else len(first)
    rows = []
    for number, line in lines:
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != width:
            raise InputError(f"reference file {p} line {number}: expected {width} columns, got {len(cells)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise InputError(f"reference file {p} line {number}: values must be numbers") from None
    if len(rows) < 3:
        raise InputError(f"reference file {p} has {len(rows)} data rows; at least 3 are needed")
    return header, np.asarray(rows, dtype=float)


# --------------------------------------------------------------------------- sign check


def leading_sign(values: np.ndarray, threshold: float = 0.5) -> int:
    """Sign (+1, -1, or 0 for a constant) of the first excursion of ``values`` from its
    first sample that exceeds ``threshold`` times the largest excursion."""
    x = np.asarray(values, dtype=float) - float(values[0])
    peak = float(np.max(np.abs(x))) if x.size else 0.0
    if not peak > 0:
        return 0
    i = int(np.argmax(np.abs(x) >= threshold * peak))
    return 1 if x[i] > 0 else -1


def excitation_leading_sign(exc: Excitation, t_end: float) -> int:
    """Sign of the first large base acceleration (0 for sine vibration or no motion)."""
    if isinstance(exc, Sine):
        return 0
    grid = np.linspace(0.0, max(t_end, 1e-6), 20001)
    if isinstance(exc, PiecewiseAcceleration):
        grid = np.union1d(grid, exc.t[(exc.t >= 0) & (exc.t <= t_end)])
    a = exc.evaluate(grid)[2]
    peak = float(np.max(np.abs(a)))
    if not peak > 0:
        return 0
    i = int(np.argmax(np.abs(a) >= 0.1 * peak))
    return 1 if a[i] > 0 else -1


def check_signs(case: ReferenceCase, *, tension_positive: bool = False) -> None:
    """Refuse spinal force channels whose leading sign contradicts the excitation's
    (module docstring); ``tension_positive`` names whether they were converted."""
    expected = excitation_leading_sign(case.excitation, case.duration)
    if expected == 0:
        return
    for ch, values in case.channels.items():
        kind = channel_kind(ch)
        if kind.quantity != "force" or kind.name not in SPINAL:
            continue
        got = leading_sign(values)
        if got == 0 or got == expected:
            continue
        where = f"reference {case.source or case.name}: channel {ch!r}"
        push = "an upward" if expected > 0 else "a downward"
        if tension_positive:
            raise InputError(
                f"{where} looks compression positive already (its first large excursion, after the conversion, "
                f"goes against {push} base shock); drop tension_positive (--tension-positive), or pass "
                "check_sign=False if the sign is right"
            )
        raise InputError(
            f"{where} looks tension positive (SAE J211 style: its first large excursion is negative under "
            f"{push} base shock that compresses the spine); pass tension_positive=True (--tension-positive) "
            "to convert it, or check_sign=False if the sign is right"
        )


# --------------------------------------------------------------------------- case specs

_UPTHROW_KEYS = ("peak_velocity", "rise_time", "flight_time", "stop_time", "restitution", "start")
_HALFSINE_KEYS = ("peak", "duration", "start")
_KINDS = ("upthrow", "halfsine", "csv", "table", "none")

CASE_GRAMMAR = """\
REFERENCE:EXCITATION, where EXCITATION is one of
  upthrow[:KEY=VALUE,...]   keys peak_velocity [m/s], rise_time, flight_time, stop_time [s], restitution [-],
                            start [s] (defaults as sbhm.upthrow); upthrow:5 is upthrow:peak_velocity=5
  halfsine:peak=A,duration=T[,start=S]   half-sine base acceleration pulse [m/s2, s]
  csv:FILE[,quantity=acceleration|velocity|displacement][,column=NAME]   base motion record (SI units)
  table:FILE                velocity table (time s, velocity m/s)
  none                      base at rest"""


def parse_case(spec: str, *, base_dir: str | Path | None = None) -> tuple[Path, Excitation]:
    """``"ref5.csv:upthrow:peak_velocity=5,rise_time=0.02"`` → ``(Path("ref5.csv"), upthrow(5, 0.02))``.

    Grammar (:data:`CASE_GRAMMAR`): ``REFERENCE:EXCITATION``; the excitation is
    ``upthrow[:KEY=VALUE,...]`` (or ``upthrow:V``), ``halfsine:peak=A,duration=T``,
    ``csv:FILE[,quantity=...][,column=...]`` (a base-motion record), ``table:FILE`` (a
    velocity table) or ``none``. Relative file names are taken from ``base_dir`` (default:
    the working directory). A colon inside a path (``C:\\data\\ref.csv``) is allowed: the
    excitation starts at the first of ``upthrow``, ``halfsine``, ``csv``, ``table``, ``none``.
    """
    path, exc, _spec, _files = _parse(spec, base_dir)
    return path, exc


def load_case(
    spec: str,
    *,
    channels: Sequence[str] | Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    tension_positive: bool = False,
    check_sign: bool = True,
    name: str | None = None,
    base_dir: str | Path | None = None,
) -> ReferenceCase:
    """:func:`parse_case` then :func:`load_reference`, recording the spec and the hash of a
    base-motion file in the case (its provenance)."""
    path, exc, text, files = _parse(spec, base_dir)
    return load_reference(
        path, exc, channels=channels, units=units, tension_positive=tension_positive, check_sign=check_sign,
        name=name, excitation_spec=text, excitation_files=files,
    )


def _parse(spec: str, base_dir: str | Path | None) -> tuple[Path, Excitation, str, dict[str, str]]:
    if not isinstance(spec, str) or ":" not in spec:
        raise InputError(f"case {spec!r} must be REFERENCE.csv:EXCITATION, e.g. ref5.csv:upthrow:peak_velocity=5")
    parts = spec.split(":")
    at = next((i for i in range(1, len(parts)) if parts[i].strip() in _KINDS), None)
    if at is None:
        raise InputError(f"case {spec!r}: name the excitation after the reference file: one of {', '.join(_KINDS)}")
    root = Path(base_dir) if base_dir is not None else None
    ref = _resolve(":".join(parts[:at]).strip(), root)
    if not str(ref):
        raise InputError(f"case {spec!r} names no reference file before the excitation")
    kind = parts[at].strip()
    rest = ":".join(parts[at + 1 :]).strip()
    text = kind + (f":{rest}" if rest else "")
    files: dict[str, str] = {}
    if kind == "upthrow":
        if rest and "=" not in rest and "," not in rest:
            rest = f"peak_velocity={rest}"
        args = _keyvalues(spec, rest, _UPTHROW_KEYS)
        exc: Excitation = upthrow(**{k: _number(spec, k, v) for k, v in args.items()})
    elif kind == "halfsine":
        args = _keyvalues(spec, rest, _HALFSINE_KEYS)
        for key in ("peak", "duration"):
            if key not in args:
                raise InputError(f"case {spec!r}: halfsine needs {key}= (halfsine:peak=A,duration=T)")
        exc = half_sine(**{k: _number(spec, k, v) for k, v in args.items()})
    elif kind in ("csv", "table"):
        if not rest:
            raise InputError(f"case {spec!r}: {kind} needs a file, {kind}:FILE.csv")
        fields = [f.strip() for f in rest.split(",")]
        motion = _resolve(fields[0], root)
        opts = _keyvalues(spec, ",".join(fields[1:]), ("quantity", "column") if kind == "csv" else ())
        if not motion.is_file():
            raise InputError(f"case {spec!r}: base-motion file {motion} does not exist")
        if kind == "csv":
            exc = from_csv(motion, opts.get("quantity", "acceleration"), opts.get("column"))  # type: ignore[arg-type]
        else:
            exc = velocity_table(*read_signal_csv(motion))
        files[str(motion)] = sha256_of(motion)
    else:  # none
        if rest:
            raise InputError(f"case {spec!r}: 'none' takes no arguments")
        exc = no_motion()
    return ref, exc, text, files


def _resolve(text: str, root: Path | None) -> Path:
    p = Path(text)
    return p if root is None or p.is_absolute() else root / p


def _keyvalues(spec: str, text: str, keys: Sequence[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        key, eq, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not eq or not value:
            raise InputError(f"case {spec!r}: {item!r} must be KEY=VALUE")
        if key not in keys:
            raise InputError(f"case {spec!r}: unknown key {key!r}; use {', '.join(keys) if keys else 'no keys'}")
        if key in out:
            raise InputError(f"case {spec!r}: {key} is given twice")
        out[key] = value
    return out


def _number(spec: str, key: str, value: str) -> float:
    try:
        x = float(value)
    except ValueError:
        raise InputError(f"case {spec!r}: {key} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"case {spec!r}: {key} must be finite, got {value!r}")
    return x


def reference_from_result(
    result: Any,
    excitation: Excitation,
    channels: Sequence[str],
    *,
    name: str,
    t_end: float | None = None,
) -> ReferenceCase:
    """A reference case from a sbhm :class:`~sbhm.Result` (synthetic references, tests)."""
    from sbhm.calibration.fit import channel_series

    if result.time.size < 3:
        raise InputError("reference_from_result needs a result with stored time series (output_dt not None)")
    keep = result.time <= (t_end if t_end is not None else np.inf) + 1e-12
    chans = {ch: channel_series(result, ch)[keep] for ch in channels}
    return ReferenceCase(name, excitation, result.time[keep], chans)


__all__ = [
    "CASE_GRAMMAR",
    "ChannelKind",
    "ReferenceCase",
    "UNITS",
    "channel_kind",
    "check_signs",
    "describe_excitation",
    "load_case",
    "load_reference",
    "parse_case",
    "reference_from_result",
    "sha256_of",
    "split_header",
]


def load_cases_toml(path: str | Path) -> list[ReferenceCase]:
    """Reference cases from a TOML file: one ``[[case]]`` table per case, e.g.

    .. code-block:: toml

        [[case]]
        spec = "ref5.csv:upthrow:peak_velocity=5"   # the --case grammar (CASE_GRAMMAR)
        channels = ["lumbar", "cervical"]           # optional
        units = { lumbar = "kN" }                   # optional
        tension_positive = false                    # optional
        name = "5 m/s"                              # optional

    Relative paths are taken from the TOML file's folder.
    """
    import tomllib

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"case file {p} does not exist") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"case file {p} is not valid TOML ({exc})") from None
    tables = data.get("case")
    if not isinstance(tables, list) or not tables:
        raise InputError(f"case file {p} needs at least one [[case]] table with a spec")
    allowed = {"spec", "channels", "units", "tension_positive", "name"}
    cases = []
    for i, table in enumerate(tables, start=1):
        unknown = set(table) - allowed
        if unknown:
            raise InputError(f"case file {p}, case {i}: unknown keys {sorted(unknown)}; allowed: {sorted(allowed)}")
        if "spec" not in table:
            raise InputError(f"case file {p}, case {i} has no spec (e.g. spec = \"ref5.csv:upthrow:peak_velocity=5\")")
        cases.append(
            load_case(
                str(table["spec"]),
                channels=table.get("channels"),
                units=table.get("units"),
                tension_positive=bool(table.get("tension_positive", False)),
                name=table.get("name"),
                base_dir=p.parent,
            )
        )
    return cases
