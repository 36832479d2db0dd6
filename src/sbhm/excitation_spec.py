"""The one excitation grammar: a spec string or a table (TOML / dict) → an excitation.

Command lines, calibration cases and study files name a base motion (docs/physics.md §5)
the same way:

=====================================================  =================================
spec string                                            the excitation
=====================================================  =================================
``upthrow[:KEY=VALUE,...]``                            :func:`sbhm.upthrow`; keys
                                                       ``peak_velocity`` [m/s],
                                                       ``rise_time``, ``flight_time``,
                                                       ``stop_time`` [s],
                                                       ``restitution`` [-], ``start`` [s]
                                                       (defaults as :func:`sbhm.upthrow`);
                                                       ``upthrow:5`` is
                                                       ``upthrow:peak_velocity=5``
``halfsine:peak=A,duration=T[,start=S]``               :func:`sbhm.half_sine` [m/s², s]
``sine:amplitude=A,frequency=F``                       :func:`sbhm.sine` [m/s², Hz]
``table:FILE[,column=NAME][,unit=U]``                  velocity table (time, velocity)
``csv:FILE[,quantity=Q][,column=NAME][,unit=U]``       measured record,
                                                       ``Q`` = ``acceleration`` (default),
                                                       ``velocity`` or ``displacement``
``none``                                               the base at rest
=====================================================  =================================

The same as a table: ``{"kind": "upthrow", "peak_velocity": 7}``, ``{"kind": "csv",
"file": "floor.csv", "quantity": "velocity"}`` (TOML: ``excitation = { kind = "halfsine",
peak = 100, duration = 0.02 }``); a key set to ``None`` counts as not given. Files are
read by :func:`sbhm.io.read_csv` (units from the header, ``unit=`` for a column without
one); a relative file is taken from ``base_dir``. A file name may not contain a comma.

:func:`parse` returns an :class:`ExcitationSpec`: the excitation, the spec as given, and
the SHA-256 of every file read; :meth:`ExcitationSpec.to_spec` and :meth:`~ExcitationSpec.to_dict`
write it back. :func:`to_spec` writes the spec of an excitation *object* where it can be
recovered exactly (upthrow, half-sine, sine, none), and :func:`describe` gives the JSON
record of any excitation. Every bad kind, key or value is one :class:`~sbhm.errors.InputError`
sentence naming it and the allowed values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sbhm.errors import InputError
from sbhm.excitation import (
    QUANTITIES,
    Excitation,
    HalfSine,
    PiecewiseAcceleration,
    Sine,
    acceleration_record,
    displacement_record,
    half_sine,
    no_motion,
    sine,
    upthrow,
    velocity_table,
)
from sbhm.io import read_csv
from sbhm.model import GRAVITY

#: kind -> its keys, in the order they are written; numeric keys carry their unit
_NUMERIC: dict[str, tuple[tuple[str, str], ...]] = {
    "upthrow": (("peak_velocity", "m/s"), ("rise_time", "s"), ("flight_time", "s"), ("stop_time", "s"),
                ("restitution", "-"), ("start", "s")),
    "halfsine": (("peak", "m/s2"), ("duration", "s"), ("start", "s")),
    "sine": (("amplitude", "m/s2"), ("frequency", "Hz")),
    "table": (),
    "csv": (),
    "none": (),
}
_TEXT: dict[str, tuple[str, ...]] = {
    "upthrow": (), "halfsine": (), "sine": (), "none": (),
    "table": ("file", "column", "unit"),
    "csv": ("file", "quantity", "column", "unit"),
}
_REQUIRED: dict[str, tuple[str, ...]] = {
    "upthrow": (), "halfsine": ("peak", "duration"), "sine": ("amplitude", "frequency"),
    "table": ("file",), "csv": ("file",), "none": (),
}
#: the key an unnamed first argument stands for
_POSITIONAL: dict[str, str] = {"upthrow": "peak_velocity", "table": "file", "csv": "file"}
_USAGE: dict[str, str] = {
    "upthrow": "upthrow[:peak_velocity=V,rise_time=T,flight_time=T,stop_time=T,restitution=E,start=T]",
    "halfsine": "halfsine:peak=A,duration=T[,start=S]",
    "sine": "sine:amplitude=A,frequency=F",
    "table": "table:FILE[,column=NAME][,unit=U]",
    "csv": "csv:FILE[,quantity=acceleration|velocity|displacement][,column=NAME][,unit=U]",
    "none": "none",
}

#: the kinds of excitation, in the order of the grammar
KINDS: tuple[str, ...] = tuple(_NUMERIC)

GRAMMAR = """\
upthrow[:KEY=VALUE,...]   keys peak_velocity [m/s], rise_time, flight_time, stop_time [s], restitution [-],
                          start [s] (defaults as sbhm.upthrow); upthrow:5 is upthrow:peak_velocity=5
halfsine:peak=A,duration=T[,start=S]     half-sine base acceleration pulse [m/s2, s]
sine:amplitude=A,frequency=F             sinusoidal base acceleration [m/s2, Hz]
table:FILE[,column=NAME][,unit=U]        velocity table (time, velocity; units from the header, else s and m/s)
csv:FILE[,quantity=acceleration|velocity|displacement][,column=NAME][,unit=U]
                          base-motion record (units from the header, else SI)
none                      base at rest"""


@dataclass(frozen=True, eq=False)
class ExcitationSpec:
    """A parsed excitation spec.

    ``kind`` is one of :data:`KINDS`; ``params`` the keys as given (numbers as floats,
    file names as written); ``excitation`` the excitation built; ``files`` every file
    read (resolved path → SHA-256 of its bytes).
    """

    kind: str
    params: Mapping[str, float | str]
    excitation: Excitation = field(repr=False)
    files: Mapping[str, str] = field(default_factory=dict)

    def to_spec(self) -> str:
        """The spec string (``upthrow:peak_velocity=7,rise_time=0.03``); :func:`parse` of
        it, with the same ``base_dir``, gives the same excitation."""
        return _format(self.kind, self.params)

    def to_dict(self) -> dict[str, Any]:
        """The table form (``{"kind": "upthrow", "peak_velocity": 7.0}``)."""
        return {"kind": self.kind, **self.params}

    def describe(self) -> dict[str, Any]:
        """The JSON record of what was run (:func:`describe`)."""
        return describe(self.excitation, self.to_spec(), self.files)


def parse(
    spec: str | Mapping[str, Any] | ExcitationSpec,
    *,
    base_dir: str | Path | None = None,
    what: str = "excitation",
) -> ExcitationSpec:
    """A spec string or table (module docstring) → :class:`ExcitationSpec`.

    ``base_dir`` is the folder relative file names are taken from (default: the working
    directory); ``what`` starts every error message (``"--excitation"``, ``"case 3"``).
    """
    if isinstance(spec, ExcitationSpec):
        return spec
    if isinstance(spec, Mapping):
        kind, raw = _from_table(spec, what)
        shown = repr(dict(spec))
    elif isinstance(spec, str):
        kind, raw = _from_string(spec, what)
        shown = repr(spec)
    else:
        raise InputError(f"{what} must be a spec string (e.g. 'upthrow:peak_velocity=7') or a table, got {type(spec).__name__}")
    where = f"{what} {shown}"
    params: dict[str, float | str] = {}
    numeric = dict(_NUMERIC[kind])
    for key, value in raw.items():
        if key in numeric:
            params[key] = _number(where, key, value, numeric[key])
        elif key in _TEXT[kind]:
            if not isinstance(value, str) or not value.strip():
                raise InputError(f"{where}: {key} must be a non-empty text, got {value!r}")
            params[key] = value.strip()
        else:
            keys = [k for k, _ in _NUMERIC[kind]] + list(_TEXT[kind])
            allowed = f"use {', '.join(keys)}" if keys else f"{kind!r} takes no arguments"
            raise InputError(f"{where}: unknown key {key!r} for {kind}; {allowed}")
    for key in _REQUIRED[kind]:
        if key not in params:
            raise InputError(f"{where}: {kind} needs {key}= ({_USAGE[kind]})")
    ordered = {k: params[k] for k in [k for k, _ in _NUMERIC[kind]] + list(_TEXT[kind]) if k in params}
    excitation, files = _build(where, kind, ordered, Path(base_dir) if base_dir is not None else None)
    return ExcitationSpec(kind, ordered, excitation, files)


def _from_string(text: str, what: str) -> tuple[str, dict[str, Any]]:
    kind, _, rest = text.strip().partition(":")
    kind = kind.strip()
    if kind not in KINDS:
        raise InputError(f"{what} {text!r}: unknown kind {kind!r}; use one of {', '.join(KINDS)}")
    raw: dict[str, Any] = {}
    items = [s.strip() for s in rest.split(",")] if rest.strip() else []
    if items and not _NUMERIC[kind] and not _TEXT[kind]:
        raise InputError(f"{what} {text!r}: {kind!r} takes no arguments")
    for i, item in enumerate(items):
        key, eq, value = item.partition("=")
        if not eq and i == 0 and kind in _POSITIONAL and item:
            key, value = _POSITIONAL[kind], item
        elif not eq or not key.strip() or not value.strip():
            raise InputError(f"{what} {text!r}: {item!r} must be KEY=VALUE ({_USAGE[kind]})")
        key = key.strip()
        if key in raw:
            raise InputError(f"{what} {text!r}: {key} is given twice")
        raw[key] = value.strip()
    return kind, raw


def _from_table(table: Mapping[str, Any], what: str) -> tuple[str, dict[str, Any]]:
    kind = table.get("kind")
    if kind is None:
        raise InputError(f"{what} {dict(table)!r} has no kind; give kind = one of {', '.join(KINDS)}")
    if kind not in KINDS:
        raise InputError(f"{what} {dict(table)!r}: kind must be one of {', '.join(KINDS)}, got {kind!r}")
    return str(kind), {str(k): v for k, v in table.items() if k != "kind" and v is not None}


def _number(where: str, key: str, value: Any, unit: str) -> float:
    if isinstance(value, bool):
        raise InputError(f"{where}: {key} [{unit}] must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {key} [{unit}] must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{where}: {key} [{unit}] must be finite, got {value!r}")
    return x


def _build(where: str, kind: str, params: Mapping[str, float | str], root: Path | None) -> tuple[Excitation, dict[str, str]]:
    num = {k: float(v) for k, v in params.items() if k in dict(_NUMERIC[kind])}
    try:
        if kind == "upthrow":
            return upthrow(**num), {}
        if kind == "halfsine":
            return half_sine(**num), {}
        if kind == "sine":
            return sine(**num), {}
        if kind == "none":
            return no_motion(), {}
        path = Path(str(params["file"]))
        if root is not None and not path.is_absolute():
            path = root / path
        if not path.is_file():
            raise InputError(f"base-motion file {path} does not exist" if not path.exists() else f"base-motion file {path} is not a file")
        quantity = str(params.get("quantity", "acceleration" if kind == "csv" else "velocity"))
        if quantity not in QUANTITIES:
            raise InputError(f"quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
        column, unit = params.get("column"), params.get("unit")
        table = read_csv(path, quantity, columns=None if column is None else str(column),
                         units=None if unit is None else str(unit), single=True, what="base-motion file", units_from="unit=")
        t, y = table.time, table.signal.values
        record = {"acceleration": acceleration_record, "velocity": velocity_table, "displacement": displacement_record}[quantity]
        return record(t, y), {str(path): table.sha256}
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def _fmt(x: float | str) -> str:
    if isinstance(x, str):
        return x
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _format(kind: str, params: Mapping[str, float | str]) -> str:
    items = []
    for key, value in params.items():
        items.append(_fmt(value) if key == "file" and kind in ("csv", "table") else f"{key}={_fmt(value)}")
    return kind + (":" + ",".join(items) if items else "")


# --------------------------------------------------------------------------- the inverse


def to_spec(excitation: Excitation) -> str:
    """The spec string of an excitation object, where it can be recovered exactly: an
    upthrow (its parameters are read back from its knots and checked by rebuilding it),
    a half-sine, a sine, or no motion. A record or table read from a file is an
    InputError: keep the :class:`ExcitationSpec` from :func:`parse` to record it."""
    if isinstance(excitation, HalfSine):
        params: dict[str, float | str] = {"peak": excitation.peak, "duration": excitation.duration}
        if excitation.start:
            params["start"] = excitation.start
        return _format("halfsine", params)
    if isinstance(excitation, Sine):
        return _format("sine", {"amplitude": excitation.amplitude, "frequency": excitation.frequency})
    if isinstance(excitation, PiecewiseAcceleration):
        if excitation.t.size == 1 and excitation.a[0] == 0.0 and excitation.s[0] == 0.0:
            return "none"
        found = _upthrow_parameters(excitation)
        if found is not None:
            return _format("upthrow", found)
    raise InputError(
        f"the excitation {getattr(excitation, 'label', excitation)!r} cannot be written as a spec (a record or "
        "table needs its file); keep the ExcitationSpec that sbhm.excitation_spec.parse returned"
    )


def _upthrow_parameters(exc: PiecewiseAcceleration) -> dict[str, float | str] | None:
    """The :func:`sbhm.upthrow` parameters that rebuild ``exc`` (to 1e-9), else None."""
    t, a, s = exc.t, exc.a, exc.s
    if not exc.label.startswith("upthrow") or np.any(s != 0.0) or t.size < 3:
        return None
    start = 0.0
    if a[0] == 0.0:
        start, t, a = float(t[1]), t[1:], a[1:]
    if t.size not in (3, 4):
        return None
    rise = float(t[1] - t[0])
    v = float(a[0]) * rise
    flight = float(t[2] - t[1]) if t.size == 4 else 0.0
    stop = float(t[-1] - t[-2])
    v_f = v - GRAVITY * flight
    if not (rise > 0 and stop > 0 and v_f > 0):
        return None
    e = -float(a[-2]) * stop / v_f - 1.0
    found = {k: float(f"{x:.12g}") for k, x in (("peak_velocity", v), ("rise_time", rise), ("flight_time", flight),
                                                   ("stop_time", stop), ("restitution", e), ("start", start))}
    try:
        again = upthrow(**found)
    except InputError:
        return None
    if again.t.shape != exc.t.shape or not (
        np.allclose(again.t, exc.t, rtol=1e-9, atol=1e-12) and np.allclose(again.a, exc.a, rtol=1e-9, atol=1e-9)
    ):
        return None
    defaults = {"rise_time": 0.020, "flight_time": 0.050, "stop_time": 0.005, "restitution": 0.3, "start": 0.0}
    return {k: x for k, x in found.items() if k == "peak_velocity" or x != defaults[k]}


def describe(excitation: Excitation, spec: str | None = None, files: Mapping[str, str] | None = None) -> dict[str, Any]:
    """A JSON-ready record of an excitation: its label, its spec (``spec``, else
    :func:`to_spec` where that can recover it, else None), the files read and their
    hashes, and the exact base acceleration for short piecewise ones (knots ``t_s``,
    values ``a_m_s2``, slopes ``slope_m_s3``: ``a(t) = a_j + s_j (t - t_j)``) or the
    parameters of a half-sine or sine."""
    if spec is None:
        try:
            spec = to_spec(excitation)
        except InputError:
            spec = None
    out: dict[str, Any] = {"label": excitation.label, "spec": spec, "files": dict(files or {})}
    if isinstance(excitation, PiecewiseAcceleration):
        out["kind"] = "piecewise_acceleration"
        if excitation.t.size <= 200:
            out["t_s"] = excitation.t.tolist()
            out["a_m_s2"] = excitation.a.tolist()
            out["slope_m_s3"] = excitation.s.tolist()
        else:
            out["knots"] = int(excitation.t.size)
    elif isinstance(excitation, HalfSine):
        out.update(kind="half_sine", peak_m_s2=excitation.peak, duration_s=excitation.duration, start_s=excitation.start)
    elif isinstance(excitation, Sine):
        out.update(kind="sine", amplitude_m_s2=excitation.amplitude, frequency_hz=excitation.frequency)
    return out


__all__ = ["GRAMMAR", "KINDS", "ExcitationSpec", "describe", "parse", "to_spec"]
