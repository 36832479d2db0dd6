"""The run record: everything a report needs to say what was run (``run.json``, docs/report.md).

:func:`run_record` takes the objects of a finished run and the arguments the model was
loaded with (the same as :func:`sbhm.load_model`) and returns a JSON-ready dict::

    {"kind": "run", "schema": 1, "sbhm_version", "created", "command",
     "model": {"name", "description", "citation", "dof", "total_mass_kg", "source"},
     "roles": {ROLE: name} or null, "occupant": {"preset", "body_mass_kg"},
     "seat" | "roof" | "belt": {... parameters with units in their keys ..., "source"} or null,
     "excitation": {"kind", "label", "parameters": {NAME: {"value", "unit"}}},
     "solver": {"method", "dt_s", "steps", "rhs_evaluations"},
     "settle", "duration_s", "output_dt_s",
     "assessment": {"filtered", "notes"} or null,
     "inputs": [{"role", "path", "bytes", "sha256"}], "warnings": [str]}

Units are SI and named in the keys (``_kg``, ``_N_m`` for N/m, ``_Ns_m`` for N s/m, ``_m``,
``_s``). :func:`run_title` turns a record into the one-line title of figures and pages.
"""

from __future__ import annotations

import hashlib
import inspect
import math
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from sbhm.errors import InputError
from sbhm.library import MODEL_NAMES, Belt, Roof, Seat
from sbhm.model import Model
from sbhm.result import Result

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.assessment import Assessment
    from sbhm.excitation import Excitation

#: version of the record's layout; a reader refuses a newer one
SCHEMA = 1
#: units of the constructor parameters of the excitations (docs/physics.md §5)
PARAMETER_UNITS: dict[str, str] = {
    "peak_velocity": "m/s",
    "rise_time": "s",
    "flight_time": "s",
    "stop_time": "s",
    "restitution": "-",
    "start": "s",
    "peak": "m/s^2",
    "duration": "s",
    "amplitude": "m/s^2",
    "frequency": "Hz",
    "input": "file",
    "column": "",
    "quantity": "",
}
_PROJECT_DEFAULT = "project default (an assumption: the source gives none; docs/models.md)"
_GIVEN = "given (a sbhm.{}; a field not given takes the project default)"


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes, as 64 hex digits."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _input(role: str, path: str | Path) -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise InputError(f"input_files[{role!r}]: {p} is not a readable file")
    return {"role": role, "path": str(p), "bytes": p.stat().st_size, "sha256": file_sha256(p)}


def _excitation_constructor(kind: str) -> Any:
    import sbhm

    return {"upthrow": sbhm.upthrow, "halfsine": sbhm.half_sine, "sine": sbhm.sine}.get(kind)


def _json_value(name: str, value: Any) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, Path):
        return str(value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(x):
        raise InputError(f"excitation parameter {name} must be finite, got {x}")
    return x


def _parameters(kind: str, given: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Every parameter of the excitation: the given ones, the constructor's defaults for the rest."""
    values: dict[str, Any] = {}
    ctor = _excitation_constructor(kind)
    if ctor is not None:
        for name, p in inspect.signature(ctor).parameters.items():
            if p.default is not inspect.Parameter.empty:
                values[name] = p.default
    for name, value in given.items():
        if value is not None:
            values[name] = value
    return {n: {"value": _json_value(n, v), "unit": PARAMETER_UNITS.get(n, "")} for n, v in values.items()}


def _seat(model: Model, seat: bool | Seat | None, builtin: bool) -> dict[str, Any] | None:
    if "seat" not in model.node_names:
        return None
    if isinstance(seat, Seat):
        s, source = seat, _GIVEN.format("Seat")
    elif builtin or seat is True:
        s, source = Seat(), _PROJECT_DEFAULT
    else:
        return {"mass_kg": model.node("seat").mass, "stiffness_N_m": None, "damping_Ns_m": None, "source": "the model file"}
    return {"mass_kg": s.mass, "stiffness_N_m": s.stiffness, "damping_Ns_m": s.damping, "source": source}


def _roof(model: Model, headroom: float | None, roof: Roof | None) -> dict[str, Any] | None:
    if "head_roof" not in {e.name for e in model.elements}:
        return None
    if headroom is None and roof is None:
        return {"headroom_m": None, "stiffness_N_m": None, "damping_Ns_m": None, "source": "the model file"}
    r = roof or Roof(headroom if headroom is not None else 0.0)
    if headroom is not None:
        r = Roof(headroom, r.stiffness, r.damping)
    source = _GIVEN.format("Roof") if roof is not None else f"headroom given; stiffness and damping {_PROJECT_DEFAULT}"
    return {"headroom_m": r.headroom, "stiffness_N_m": r.stiffness, "damping_Ns_m": r.damping, "source": source}


def _belt(model: Model, belt: bool | Belt) -> dict[str, Any] | None:
    if "lap_belt" not in {e.name for e in model.elements}:
        return None
    if not belt:
        return {"stiffness_N_m": None, "damping_Ns_m": None, "slack_m": None, "source": "the model file"}
    b, source = (belt, _GIVEN.format("Belt")) if isinstance(belt, Belt) else (Belt(), _PROJECT_DEFAULT)
    return {"stiffness_N_m": b.stiffness, "damping_Ns_m": b.damping, "slack_m": b.slack, "source": source}


def _roles(model: Model) -> dict[str, str] | None:
    """The model's roles (which node is the head, which section the lumbar spine) where this
    sbhm's models carry them; ``None`` where the criteria go by the conventional names."""
    roles = getattr(model, "roles", None)
    return None if roles is None else dict(roles.to_dict())


def _occupant(model: Model, occupant: str | Mapping[str, Any] | None) -> dict[str, Any]:
    body = sum(n.mass for n in model.nodes if n.name != "seat")
    if occupant is None:
        return {"preset": None, "body_mass_kg": body, "note": "the model's own occupant (as published)"}
    if isinstance(occupant, str):
        return {"preset": occupant, "body_mass_kg": body}
    if isinstance(occupant, Mapping):
        return {"body_mass_kg": body, **{str(k): _json_value(str(k), v) for k, v in occupant.items()}}
    raise InputError(f"occupant must be None, a preset name or a mapping, got {type(occupant).__name__}")


def run_record(
    model: Model,
    excitation: "Excitation",
    result: Result,
    *,
    model_source: str | Path,
    excitation_kind: str,
    excitation_parameters: Mapping[str, Any] | None = None,
    excitation_label: str | None = None,
    seat: bool | Seat | None = None,
    headroom: float | None = None,
    roof: Roof | None = None,
    belt: bool | Belt = False,
    occupant: str | Mapping[str, Any] | None = None,
    duration: float,
    settle: str | float = "static",
    output_dt: float | None = None,
    assessment: "Assessment | None" = None,
    filtered: bool | None = None,
    input_files: Mapping[str, str | Path] | None = None,
    command: Sequence[str] | None = None,
    created: str | None = None,
) -> dict[str, Any]:
    """What was run, as the JSON-ready dict of ``run.json`` (module docstring).

    Parameters
    ----------
    model, excitation, result
        The model as simulated (attachments included), its base motion and the run's result.
    model_source : str or Path
        What the model was loaded from: a built-in name (``sbhm``) or a model JSON file,
        whose SHA-256 is recorded.
    excitation_kind : str
        ``upthrow``, ``halfsine``, ``sine``, ``table``, ``csv``, ``none`` (or another name).
    excitation_parameters : mapping, optional
        The constructor arguments given (``peak_velocity`` ... for :func:`sbhm.upthrow`,
        ``peak``, ``duration``, ``start`` for :func:`sbhm.half_sine`, ``amplitude``,
        ``frequency`` for :func:`sbhm.sine`, ``input``/``column``/``quantity`` for records);
        ``None`` values and the parameters not given are recorded with the constructor's
        defaults, so the record names every number the run used.
    seat, headroom, roof, belt
        The arguments :func:`sbhm.load_model` was given; the recorded parameters say
        whether they were given or are the project's defaults.
    occupant : str or mapping, optional
        Occupant preset (``"50M"``) or a description; default: the model's own.
    duration, settle, output_dt
        As given to :func:`sbhm.simulate` [s]; ``output_dt`` defaults to the result's
        sample interval.
    assessment : Assessment, optional
        Its notes become warnings; ``filtered`` says whether the SAE J211 filters were on.
    input_files : {role: path}, optional
        Further input files to hash (e.g. ``{"excitation": "floor.csv"}``).
    command : list of str, optional
        The command line, recorded as given.
    created : str, optional
        ISO 8601 time of the run; default now (UTC, seconds).
    """
    import sbhm

    if not isinstance(model, Model):
        raise InputError(f"model must be a sbhm Model, got {type(model).__name__}")
    if not isinstance(result, Result):
        raise InputError(f"result must be a sbhm Result, got {type(result).__name__}")
    if not isinstance(excitation_kind, str) or not excitation_kind:
        raise InputError(f"excitation_kind must be a non-empty name such as 'upthrow', got {excitation_kind!r}")
    source = str(model_source)
    builtin = source in MODEL_NAMES
    inputs: list[dict[str, Any]] = []
    if not builtin:
        inputs.append(_input("model", source))
    for role, path in (input_files or {}).items():
        inputs.append(_input(str(role), path))
    warnings: list[str] = []
    seat_rec = _seat(model, seat, builtin)
    roof_rec = _roof(model, headroom, roof)
    belt_rec = _belt(model, belt)
    for what, rec in (("seat's", seat_rec), ("roof's", roof_rec), ("belt's", belt_rec)):
        if rec is not None and _PROJECT_DEFAULT in rec["source"]:
            which = "stiffness and damping" if what == "roof's" else "parameters"
            warnings.append(f"The {what} {which} are the project's defaults, not measured values.")
    if "project's own" in model.citation:
        warnings.append("Parts of the model are the project's own, not published (see the model's source above).")
    notes: list[str] = list(assessment.notes) if assessment is not None else []
    warnings += [f"Assessment: {n}" + ("" if n.endswith(".") else ".") for n in notes]
    if output_dt is None and result.time.size >= 2:
        output_dt = float(result.time[1] - result.time[0])
    info = result.solver
    return {
        "kind": "run",
        "schema": SCHEMA,
        "sbhm_version": sbhm.__version__,
        "created": created or datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "command": list(command) if command is not None else None,
        "model": {
            "name": model.name,
            "description": model.description,
            "citation": model.citation,
            "dof": model.dof,
            "total_mass_kg": model.total_mass,
            "source": source,
        },
        "roles": _roles(model),
        "occupant": _occupant(model, occupant),
        "seat": seat_rec,
        "roof": roof_rec,
        "belt": belt_rec,
        "excitation": {
            "kind": excitation_kind,
            "label": excitation_label or getattr(excitation, "label", excitation_kind),
            "parameters": _parameters(excitation_kind, excitation_parameters or {}),
        },
        "solver": {"method": info.method, "dt_s": info.dt, "steps": info.steps, "rhs_evaluations": info.rhs_evaluations},
        "settle": settle if isinstance(settle, str) else float(settle),
        "duration_s": float(duration),
        "output_dt_s": None if output_dt is None else float(output_dt),
        "assessment": None if assessment is None else {"filtered": filtered, "notes": notes},
        "inputs": inputs,
        "warnings": warnings,
    }


# --------------------------------------------------------------------------- describing


def _g(x: Any, unit: str) -> str:
    return "?" if x is None else f"{x:.4g} {unit}".rstrip()


def describe_seat(rec: Mapping[str, Any] | None) -> str:
    """``"12 kg on 1e+06 N/m, 2000 N s/m"``, or ``"none"``."""
    if rec is None:
        return "none"
    if rec.get("stiffness_N_m") is None:
        return f"{_g(rec.get('mass_kg'), 'kg')} ({rec.get('source', '')})"
    return f"{_g(rec['mass_kg'], 'kg')} on {_g(rec['stiffness_N_m'], 'N/m')}, {_g(rec['damping_Ns_m'], 'N s/m')}"


def describe_roof(rec: Mapping[str, Any] | None) -> str:
    """``"50 mm headroom, 2e+06 N/m, 500 N s/m"``, or ``"none"``."""
    if rec is None:
        return "none"
    if rec.get("headroom_m") is None:
        return f"contact as in {rec.get('source', 'the model')}"
    return f"{rec['headroom_m'] * 1e3:g} mm headroom, {_g(rec['stiffness_N_m'], 'N/m')}, {_g(rec['damping_Ns_m'], 'N s/m')}"


def describe_belt(rec: Mapping[str, Any] | None) -> str:
    """``"1e+05 N/m, 500 N s/m, slack 0 mm"``, or ``"none"``."""
    if rec is None:
        return "none"
    if rec.get("stiffness_N_m") is None:
        return f"as in {rec.get('source', 'the model')}"
    return f"{_g(rec['stiffness_N_m'], 'N/m')}, {_g(rec['damping_Ns_m'], 'N s/m')}, slack {rec['slack_m'] * 1e3:g} mm"


def describe_occupant(rec: Mapping[str, Any] | None) -> str:
    """``"50M (78.2 kg)"`` or ``"as published (75.4 kg)"``."""
    if not rec:
        return "not recorded"
    mass = rec.get("body_mass_kg")
    name = rec.get("preset") or "as published"
    return f"{name} ({mass:.4g} kg body mass)" if isinstance(mass, (int, float)) else str(name)


def run_title(record: Mapping[str, Any]) -> str:
    """One line naming model, occupant, seat, roof, belt and excitation of a run record."""
    model = record.get("model", {}).get("name", "?")
    exc = record.get("excitation", {}).get("label", "?")
    parts = [
        f"{model}",
        f"occupant {describe_occupant(record.get('occupant'))}",
        f"seat {describe_seat(record.get('seat'))}",
        f"roof {describe_roof(record.get('roof'))}",
    ]
    if record.get("belt") is not None:
        parts.append(f"belt {describe_belt(record.get('belt'))}")
    parts.append(exc)
    return " · ".join(parts)
