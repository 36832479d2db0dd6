"""The study file: TOML, validated (pydantic v2) into a :class:`Study` before anything runs.

Tables (docs/studies.md gives the whole grammar with an example):

* ``[study]`` — ``name``, ``solver`` (``adaptive`` default, ``euler``, ``rk4``),
  ``duration`` [s], ``dt`` [s], ``settle`` (``"static"`` or seconds).
* ``[model]`` — ``name`` (a built-in) or ``file`` (a model JSON, relative to the study
  file), ``seat`` (true or a table of :class:`sbhm.Seat` fields), ``headroom`` [m] and
  ``roof`` (:class:`sbhm.Roof` fields), ``belt`` (true or :class:`sbhm.Belt` fields).
* ``[occupants]`` — ``presets`` (``5F``, ``50M``, ``95M``) and/or ``masses`` [kg]:
  the ``occupant`` axis; ``reference_mass`` [kg], ``keep`` (unscaled names).
* ``[excitation]`` — ``kind`` and its fields; a list is an axis, ``{low, high}`` a
  sampled range.
* ``[parameters]`` — model-parameter paths (:mod:`sbhm.studies.paths`) to a list (an
  axis), a ``{low, high}`` range (sampled; ``num`` makes a grid of it) or one number.
* ``[sampling]`` — ``method`` (``grid``, ``lhs``, ``sobol``), ``samples``, ``seed``.
* ``[outputs]`` — ``channels`` (sections/elements to keep), ``criteria`` (true, false
  or names), ``elements`` (element peaks and deflection ranges).

Every error is one :class:`~sbhm.errors.InputError` sentence that names the file, the
line where it can be found, and the key path.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from sbhm.errors import InputError
from sbhm.excitation import Excitation, from_csv, half_sine, no_motion, sine, upthrow
from sbhm.library import MODEL_NAMES, Belt, Roof, Seat, load_model
from sbhm.model import Model
from sbhm.studies import paths as P
from sbhm.studies.population import HARDWARE, OCCUPANT_PRESETS, REFERENCE_MASS, Occupant, occupant

SOLVERS = ("adaptive", "euler", "rk4")
METHODS = ("grid", "lhs", "sobol")
#: the force criteria a study computes from its peaks (section, peak field)
PEAK_CRITERIA: dict[str, tuple[str, str]] = {
    "lumbar_compression": ("lumbar", "max_compression_N"),
    "neck_tension": ("cervical", "max_tension_N"),
    "neck_compression": ("cervical", "max_compression_N"),
}
#: criteria of sbhm.assess that need each run's time history, which a study does not keep
HISTORY_CRITERIA = ("dri", "hic15", "hic36", "iso2631_vdv")
#: the fields of each excitation kind and whether they are numbers
EXCITATION_FIELDS: dict[str, dict[str, type]] = {
    "upthrow": {"peak_velocity": float, "rise_time": float, "flight_time": float, "stop_time": float,
                "restitution": float, "start": float},
    "halfsine": {"peak": float, "duration": float, "start": float},
    "sine": {"amplitude": float, "frequency": float},
    "csv": {"file": str, "quantity": str, "column": str},
    "none": {},
}
#: at most this many excitation combinations are built one by one at check time
_MAX_CHECKED_COMBINATIONS = 10_000


# --------------------------------------------------------------------------- tables


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class StudyTable(_Table):
    name: str = "study"
    description: str = ""
    solver: Literal["adaptive", "euler", "rk4"] = "adaptive"
    duration: float = 0.5
    dt: float | None = None
    settle: Literal["static"] | float = "static"


class SeatTable(_Table):
    mass: float = Seat.mass
    stiffness: float = Seat.stiffness
    damping: float = Seat.damping


class RoofTable(_Table):
    headroom: float | None = None
    stiffness: float = Roof.stiffness
    damping: float = Roof.damping


class BeltTable(_Table):
    stiffness: float = Belt.stiffness
    damping: float = Belt.damping
    slack: float = Belt.slack


class ModelTable(_Table):
    name: str | None = None
    file: str | None = None
    seat: bool | SeatTable | None = None
    headroom: float | None = None
    roof: RoofTable | None = None
    belt: bool | BeltTable = False


class OccupantsTable(_Table):
    presets: list[str] = []
    masses: list[float] = []
    reference_mass: float = REFERENCE_MASS
    keep: list[str] = list(HARDWARE)


class RangeTable(_Table):
    low: float
    high: float
    num: int | None = None


class SamplingTable(_Table):
    method: Literal["grid", "lhs", "sobol"] = "grid"
    samples: int | None = None
    seed: int = 0


class OutputsTable(_Table):
    channels: list[str] | None = None
    criteria: bool | list[str] = True
    elements: bool = True


class StudyFileTable(_Table):
    study: StudyTable = StudyTable()
    model: ModelTable
    occupants: OccupantsTable | None = None
    excitation: dict[str, Any] = {"kind": "upthrow"}
    parameters: dict[str, Any] = {}
    sampling: SamplingTable = SamplingTable()
    outputs: OutputsTable = OutputsTable()
    optimise: dict[str, Any] | None = None  # read by sbhm.optimise.spec (sbhm optimise)


_KEYS: dict[tuple[str, ...], type[_Table]] = {
    (): StudyFileTable, ("study",): StudyTable, ("model",): ModelTable, ("model", "seat"): SeatTable,
    ("model", "roof"): RoofTable, ("model", "belt"): BeltTable, ("occupants",): OccupantsTable,
    ("sampling",): SamplingTable, ("outputs",): OutputsTable,
}


# --------------------------------------------------------------------------- the resolved study


@dataclass(frozen=True)
class Axis:
    """One axis of the study: ``name`` is its result column (``occupant``,
    ``excitation.<field>`` or a parameter path); ``values`` (discrete) or ``low``..``high``
    (a range, sampled by ``lhs``/``sobol``)."""

    name: str
    kind: Literal["occupant", "excitation", "parameter"]
    values: tuple[Any, ...] | None = None
    low: float | None = None
    high: float | None = None

    @property
    def discrete(self) -> bool:
        return self.values is not None

    @property
    def levels(self) -> tuple[Any, ...]:
        """The values of a discrete axis (an empty tuple for a range)."""
        return self.values if self.values is not None else ()


@dataclass(frozen=True, eq=False)
class Study:
    """A validated study file (build one with :func:`read_study_file`)."""

    path: Path
    sha256: str
    inputs: dict[str, str]
    table: StudyFileTable = field(repr=False)
    axes: tuple[Axis, ...]
    occupants: dict[str, Occupant]
    excitation_fixed: dict[str, Any]
    parameters_fixed: dict[str, float]
    model: Model = field(repr=False)
    criteria: tuple[str, ...]
    file_model: Model | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        return self.table.study.name

    @property
    def method(self) -> str:
        return self.table.sampling.method

    @property
    def base_dir(self) -> Path:
        return self.path.parent


# --------------------------------------------------------------------------- errors and lines


def _key_text(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            text = str(part)
            text = text if re.fullmatch(r"[A-Za-z0-9_-]+", text) else f'"{text}"'
            out += ("." if out else "") + text
    return out


def line_of(text: str, loc: tuple[Any, ...]) -> int | None:
    """The line (from 1) of ``text`` where the key path ``loc`` is written, best effort:
    its ``key =`` line inside its table, else its table header."""
    keys = [str(k) for k in loc if not isinstance(k, int)]
    if not keys:
        return None
    header = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")
    table: list[str] = []
    best: tuple[int, int] | None = None  # (matched depth, line)
    for number, line in enumerate(text.splitlines(), start=1):
        m = header.match(line)
        if m:
            table = [p.strip().strip("\"'") for p in m.group(1).split(".")]
            if keys[: len(table)] == table and (best is None or len(table) > best[0]):
                best = (len(table), number)
            continue
        km = re.match(r"""^\s*("([^"]*)"|'([^']*)'|[A-Za-z0-9_-]+)\s*=""", line)
        if not km:
            continue
        key = km.group(2) if km.group(2) is not None else km.group(3) if km.group(3) is not None else km.group(1)
        full = table + [key]
        if keys[: len(full)] == full and (best is None or len(full) > best[0]):
            best = (len(full), number)
    return None if best is None else best[1]


class FileErrors:
    """Raises one sentence per problem: ``study file F line N: key.path: what``.

    ``prefix`` is put before every key path: the table a reader of one part of the file
    checks (``("optimise",)`` for :mod:`sbhm.optimise.spec`)."""

    def __init__(self, path: Path, text: str, prefix: tuple[Any, ...] = ()) -> None:
        self.path = path
        self.text = text
        self.prefix = prefix

    def fail(self, loc: tuple[Any, ...], message: str) -> InputError:
        full = self.prefix + tuple(loc)
        line = line_of(self.text, full)
        where = f"study file {self.path.name}" + (f" line {line}" if line else "")
        key = _key_text(full)
        return InputError(f"{where}: {key}: {message}" if key else f"{where}: {message}")

    def wrap(self, loc: tuple[Any, ...], exc: InputError) -> InputError:
        return self.fail(loc, str(exc))


def pydantic_error(errors: FileErrors, exc: ValidationError, raw: Mapping[str, Any],
                   tables: Callable[[tuple[str, ...]], type[BaseModel] | None] | None = None) -> InputError:
    """The first problem of a pydantic error, its location cut to the keys that exist;
    ``tables(path)`` gives the table class at a key path, to list its allowed keys
    (default: the study file's tables)."""
    grouped: dict[tuple[Any, ...], list[Any]] = {}
    for err in exc.errors(include_url=False):
        loc: list[Any] = []
        node: Any = raw
        for part in err["loc"]:
            if isinstance(node, Mapping) and part in node:
                node = node[part]
            elif isinstance(node, list) and isinstance(part, int) and part < len(node):
                node = node[part]
            elif err["type"] in ("extra_forbidden", "missing") and part == err["loc"][-1]:
                pass
            else:
                break
            loc.append(part)
        grouped.setdefault(tuple(loc), []).append(err)
    where, errs = next(iter(grouped.items()))
    first = errs[0]
    if first["type"] == "extra_forbidden":
        parent = tuple(k for k in where[:-1] if not isinstance(k, int))
        allowed = (tables or _KEYS.get)(parent)
        known = f"; allowed keys: {', '.join(allowed.model_fields)}" if allowed else ""
        return errors.fail(where, f"unknown key{known}")
    if first["type"] == "missing":
        return errors.fail(where, "this key is required")
    messages = []
    for e in errs:
        msg = e["msg"][0].lower() + e["msg"][1:]
        if msg not in messages:
            messages.append(msg)
    return errors.fail(where, f"{' or '.join(messages)}, got {first.get('input')!r}")


# --------------------------------------------------------------------------- excitation


def excitation_from_table(table: Mapping[str, Any], base_dir: Path) -> Excitation:
    """One excitation from a table of scalar fields (``kind`` and its fields).

    Replaced by the shared excitation grammar when merged. ``csv`` files are relative to
    ``base_dir``.
    """
    kind = table.get("kind", "upthrow")
    if kind not in EXCITATION_FIELDS:
        raise InputError(f"kind must be one of {', '.join(EXCITATION_FIELDS)}, got {kind!r}")
    allowed = EXCITATION_FIELDS[kind]
    args = {k: v for k, v in table.items() if k != "kind"}
    for key in args:
        if key not in allowed:
            raise InputError(f"{kind} has no field {key!r}; fields: {', '.join(allowed) or 'none'}")
    if kind == "upthrow":
        return upthrow(**args)
    if kind == "halfsine":
        if "peak" not in args or "duration" not in args:
            raise InputError("halfsine needs peak [m/s^2] and duration [s]")
        return half_sine(**args)
    if kind == "sine":
        if "amplitude" not in args or "frequency" not in args:
            raise InputError("sine needs amplitude [m/s^2] and frequency [Hz]")
        return sine(**args)
    if kind == "csv":
        if "file" not in args:
            raise InputError("csv needs file (a CSV record: time [s], then the signal)")
        return from_csv(base_dir / str(args["file"]), args.get("quantity", "acceleration"), args.get("column"))
    return no_motion()


# --------------------------------------------------------------------------- axis values


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _axis_value(errors: FileErrors, loc: tuple[Any, ...], raw: Any, kind: type) -> tuple[str, Any]:
    """``("fixed", v)``, ``("list", values)`` or ``("range", RangeTable)`` of one entry."""
    want = "a number" if kind is float else "a string"
    ok = _number if kind is float else (lambda x: isinstance(x, str))
    if isinstance(raw, list):
        if not raw:
            raise errors.fail(loc, "an axis needs at least one value, got an empty list")
        for i, v in enumerate(raw):
            if not ok(v):
                raise errors.fail(loc + (i,), f"must be {want}, got {v!r}")
        values = tuple(float(v) for v in raw) if kind is float else tuple(raw)
        for i, v in enumerate(values):
            if kind is float and not math.isfinite(v):
                raise errors.fail(loc + (i,), f"must be finite, got {v}")
        if len(set(values)) != len(values):
            raise errors.fail(loc, "an axis must not repeat a value")
        return "list", values
    if isinstance(raw, Mapping):
        if kind is not float:
            raise errors.fail(loc, f"a range {{low, high}} needs numbers; give {want} or a list")
        try:
            rng = RangeTable.model_validate(dict(raw))
        except ValidationError:
            raise errors.fail(loc, "a range is {low = number, high = number} with an optional integer num (grid points)") from None
        if not (math.isfinite(rng.low) and math.isfinite(rng.high) and rng.high > rng.low):
            raise errors.fail(loc, f"a range needs finite low < high, got low = {rng.low:g}, high = {rng.high:g}")
        if rng.num is not None and rng.num < 2:
            raise errors.fail(loc + ("num",), f"a grid of a range needs num >= 2 points, got {rng.num}")
        return "range", rng
    if ok(raw):
        if kind is float and not math.isfinite(float(raw)):
            raise errors.fail(loc, f"must be finite, got {raw}")
        return "fixed", float(raw) if kind is float else raw
    raise errors.fail(loc, f"must be {want}, a list of them (an axis) or a range {{low, high}}, got {raw!r}")


def _as_axis(name: str, kind: Any, entry: tuple[str, Any], method: str, errors: FileErrors, loc: tuple[Any, ...]) -> Axis:
    form, value = entry
    if form == "list":
        return Axis(name, kind, values=value)
    rng: RangeTable = value
    if method == "grid":
        if rng.num is None:
            raise errors.fail(loc, "grid sampling needs a list of values or {low, high, num}; use sampling.method lhs or sobol to sample a range")
        step = (rng.high - rng.low) / (rng.num - 1)
        return Axis(name, kind, values=tuple(rng.low + i * step for i in range(rng.num - 1)) + (rng.high,))
    if rng.num is not None:
        raise errors.fail(loc + ("num",), f"num makes grid points; {method} sampling draws samples from {{low, high}}")
    return Axis(name, kind, low=rng.low, high=rng.high)


# --------------------------------------------------------------------------- model


def base_model(study_model: ModelTable, base_dir: Path, file_model: Model | None = None, seat: Seat | None = None) -> Model:
    """The model of ``[model]`` with its seat, before occupants, roof and belt."""
    if seat is None and isinstance(study_model.seat, SeatTable):
        seat = Seat(**study_model.seat.model_dump())
    seat_arg: bool | Seat | None = seat if seat is not None else study_model.seat if isinstance(study_model.seat, bool) else None
    if study_model.name is not None:
        return load_model(study_model.name, seat=seat_arg)
    from sbhm.library import with_seat

    model = file_model if file_model is not None else Model.load(base_dir / str(study_model.file))
    if seat_arg is True or isinstance(seat_arg, Seat):
        model = with_seat(model, seat_arg if isinstance(seat_arg, Seat) else Seat())
    return model


def roof_of(study_model: ModelTable, values: Mapping[str, float] | None = None) -> Roof | None:
    """The :class:`sbhm.Roof` of ``[model]`` (``values``: ``roof.*`` axis values), or None."""
    table = study_model.roof
    headroom = study_model.headroom if study_model.headroom is not None else (table.headroom if table else None)
    if headroom is None:
        return None
    fields = {"headroom": headroom, "stiffness": table.stiffness if table else Roof.stiffness,
              "damping": table.damping if table else Roof.damping}
    fields.update(values or {})
    return Roof(**fields)


def belt_of(study_model: ModelTable, values: Mapping[str, float] | None = None) -> Belt | None:
    """The :class:`sbhm.Belt` of ``[model]`` (``values``: ``belt.*`` axis values), or None."""
    if study_model.belt is False:
        return None
    fields = study_model.belt.model_dump() if isinstance(study_model.belt, BeltTable) else {}
    fields.update(values or {})
    return Belt(**fields)


def attach(model: Model, roof: Roof | None, belt: Belt | None) -> Model:
    """``model`` with the roof contact and the lap belt, as :func:`sbhm.load_model` adds them."""
    from sbhm.library import with_belt, with_roof

    if roof is not None:
        model = with_roof(model, roof)
    if belt is not None:
        model = with_belt(model, belt)
    return model


def has_seat(study_model: ModelTable) -> bool:
    return study_model.name == "sbhm" or study_model.seat is True or isinstance(study_model.seat, SeatTable)


# --------------------------------------------------------------------------- reading


def read_study_file(path: str | Path) -> Study:
    """Read and validate a study file; every problem raises one :class:`InputError`."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"study file {p} does not exist") from None
    except IsADirectoryError:
        raise InputError(f"study file {p} is a folder, not a TOML file") from None
    try:
        text = data.decode("utf-8")
        raw = tomllib.loads(text)
    except UnicodeDecodeError:
        raise InputError(f"study file {p} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"study file {p.name}: not valid TOML ({exc})") from None
    errors = FileErrors(p, text)
    try:
        table = StudyFileTable.model_validate(raw)
    except ValidationError as exc:
        raise pydantic_error(errors, exc, raw) from None
    return _resolve(p.resolve(), hashlib.sha256(data).hexdigest(), table, raw, errors)


def _resolve(path: Path, sha: str, table: StudyFileTable, raw: Mapping[str, Any], errors: FileErrors) -> Study:
    s, m, method = table.study, table.model, table.sampling.method
    base_dir = path.parent
    inputs: dict[str, str] = {}
    # [study]
    for key, value, strict in (("duration", s.duration, True), ("dt", s.dt, True),
                               ("settle", None if s.settle == "static" else s.settle, False)):
        if value is not None and not (math.isfinite(value) and (value > 0 if strict else value >= 0)):
            raise errors.fail(("study", key), f"must be a finite number {'>' if strict else '>='} 0 s, got {value:g}")
    # [model]
    if (m.name is None) == (m.file is None):
        raise errors.fail(("model",), "give exactly one of name (a built-in model) or file (a model JSON)")
    if m.name is not None and m.name not in MODEL_NAMES:
        raise errors.fail(("model", "name"), f"unknown model {m.name!r}; built-in models: {', '.join(MODEL_NAMES)} (or use file =)")
    file_model = None
    if m.file is not None:
        fp = base_dir / m.file
        try:
            inputs[m.file] = hashlib.sha256(fp.read_bytes()).hexdigest()
            file_model = Model.load(fp)
        except OSError:
            raise errors.fail(("model", "file"), f"cannot read the model file {fp}") from None
        except InputError as exc:
            raise errors.wrap(("model", "file"), exc) from None
    try:
        model0 = base_model(m, base_dir, file_model)
    except InputError as exc:
        raise errors.wrap(("model", "seat") if m.seat is not None else ("model",), exc) from None
    try:
        roof, belt = roof_of(m), belt_of(m)
        full = attach(model0, roof, belt)
    except InputError as exc:
        raise errors.wrap(("model", "roof" if m.roof else "headroom" if m.headroom is not None else "belt"), exc) from None

    axes: list[Axis] = []
    # [occupants]
    occupants: dict[str, Occupant] = {}
    if table.occupants is not None:
        occ = table.occupants
        for i, name in enumerate(occ.presets):
            if name not in OCCUPANT_PRESETS:
                raise errors.fail(("occupants", "presets", i), f"unknown occupant preset {name!r}; presets: {', '.join(OCCUPANT_PRESETS)}")
            occupants[name] = OCCUPANT_PRESETS[name]
        for i, mass in enumerate(occ.masses):
            try:
                who = occupant(mass)
            except InputError as exc:
                raise errors.wrap(("occupants", "masses", i), exc) from None
            occupants[who.label] = who
        if not occupants:
            raise errors.fail(("occupants",), "give presets (5F, 50M, 95M) or masses [kg]; an occupant axis needs at least one")
        if len(occupants) != len(occ.presets) + len(occ.masses):
            raise errors.fail(("occupants",), "an occupant is listed twice")
        if not (math.isfinite(occ.reference_mass) and occ.reference_mass > 0):
            raise errors.fail(("occupants", "reference_mass"), f"must be a finite number > 0 kg, got {occ.reference_mass:g}")
        axes.append(Axis("occupant", "occupant", values=tuple(occupants)))
    # [excitation]
    exc_raw = dict(table.excitation)
    kind = exc_raw.get("kind", "upthrow")
    if kind not in EXCITATION_FIELDS:
        raise errors.fail(("excitation", "kind"), f"must be one of {', '.join(EXCITATION_FIELDS)}, got {kind!r}")
    fixed: dict[str, Any] = {"kind": kind}
    exc_axes: list[Axis] = []
    for key, value in exc_raw.items():
        if key == "kind":
            continue
        if key not in EXCITATION_FIELDS[kind]:
            raise errors.fail(("excitation", key), f"{kind} has no field {key!r}; fields: {', '.join(EXCITATION_FIELDS[kind]) or 'none'}")
        entry = _axis_value(errors, ("excitation", key), value, EXCITATION_FIELDS[kind][key])
        if entry[0] == "fixed":
            fixed[key] = entry[1]
        else:
            exc_axes.append(_as_axis(f"excitation.{key}", "excitation", entry, method, errors, ("excitation", key)))
    _check_excitations(errors, fixed, exc_axes, base_dir, inputs)
    axes += exc_axes
    # [parameters]
    params_fixed: dict[str, float] = {}
    for key, value in table.parameters.items():
        loc = ("parameters", key)
        try:
            pp = P.parse(key)
        except InputError as exc:
            raise errors.wrap(loc, exc) from None
        entry = _axis_value(errors, loc, value, float)
        _check_path(errors, loc, pp, entry, m, model0, full)
        if entry[0] == "fixed":
            params_fixed[key] = entry[1]
        else:
            axes.append(_as_axis(key, "parameter", entry, method, errors, loc))
    _check_sampling(errors, table, axes)
    criteria = _check_outputs(errors, table.outputs, full)
    return Study(path, sha, inputs, table, tuple(axes), occupants, fixed, params_fixed, model0, criteria, file_model)


def _check_excitations(errors: FileErrors, fixed: dict[str, Any], axes: list[Axis], base_dir: Path, inputs: dict[str, str]) -> None:
    """Build the excitations of the discrete combinations (each axis alone beyond a
    size), and those of the ends of every range, so a bad value is found now."""
    discrete = [a for a in axes if a.discrete]
    ranges = [a for a in axes if not a.discrete]
    first = {a.name.split(".", 1)[1]: (a.levels[0] if a.discrete else a.low) for a in axes}
    trials: list[dict[str, Any]] = []
    total = math.prod(len(a.levels) for a in discrete)
    if total <= _MAX_CHECKED_COMBINATIONS:
        for combo in itertools.product(*(a.levels for a in discrete)):
            trials.append({**first, **{a.name.split(".", 1)[1]: v for a, v in zip(discrete, combo)}})
    else:
        for a in discrete:
            trials += [{**first, a.name.split(".", 1)[1]: v} for v in a.levels]
    for a in ranges:
        trials += [{**t, a.name.split(".", 1)[1]: end} for t in trials[:1] for end in (a.low, a.high)]
    if not trials:
        trials = [{}]
    for trial in trials:
        fields = {**fixed, **trial}
        try:
            excitation_from_table(fields, base_dir)
        except InputError as exc:
            loc = ("excitation", axes[0].name.split(".", 1)[1]) if len(axes) == 1 else ("excitation",)
            shown = ", ".join(f"{k} = {v!r}" for k, v in trial.items())
            raise errors.fail(loc, f"{exc}" + (f" (at {shown})" if shown else "")) from None
        if fields.get("kind") == "csv":
            name = str(fields["file"])
            inputs[name] = hashlib.sha256((base_dir / name).read_bytes()).hexdigest()


def _check_path(errors: FileErrors, loc: tuple[Any, ...], pp: P.ParamPath, entry: tuple[str, Any], m: ModelTable,
                model0: Model, full: Model) -> None:
    """The path exists, and each of its values (both ends of a range) is one the law takes."""
    form, value = entry
    values = [value] if form == "fixed" else list(value) if form == "list" else [value.low, value.high]
    if pp.kind in P.HARDWARE_FIELDS:
        attr = pp.attrs[0]
        for v in values:
            try:
                if pp.kind == "seat":
                    if not has_seat(m):
                        raise InputError("the model has no seat DOF; set model.seat = true")
                    current = m.seat.model_dump() if isinstance(m.seat, SeatTable) else {}
                    Seat(**{**current, attr: v})
                elif pp.kind == "roof":
                    if roof_of(m) is None:
                        raise InputError("the model has no roof; set model.headroom [m]")
                    roof_of(m, {attr: v})
                else:
                    if belt_of(m) is None:
                        raise InputError("the model has no lap belt; set model.belt = true")
                    belt_of(m, {attr: v})
            except InputError as exc:
                raise errors.fail(loc, f"{pp.text} = {v:g}: {exc}" if "the model has no" not in str(exc) else str(exc)) from None
        return
    target = full if pp.kind == "element" and pp.target not in [e.name for e in model0.elements] else model0
    try:
        P.check(pp, target)
        for v in values:
            P.apply(target, pp, v)
    except InputError as exc:
        raise errors.wrap(loc, exc) from None


def _check_sampling(errors: FileErrors, table: StudyFileTable, axes: list[Axis]) -> None:
    sm = table.sampling
    loc = ("sampling",)
    ranges = [a for a in axes if not a.discrete]
    if sm.seed < 0:
        raise errors.fail(loc + ("seed",), f"must be an integer >= 0, got {sm.seed}")
    if sm.method == "grid":
        if sm.samples is not None:
            raise errors.fail(loc + ("samples",), "samples is for lhs and sobol; a grid runs every combination of its axes")
        return
    if not ranges:
        raise errors.fail(loc + ("method",), f"{sm.method} samples ranges {{low, high}}, but the study has none; use method = \"grid\"")
    if sm.samples is None or sm.samples < 2:
        raise errors.fail(loc + ("samples",), f"{sm.method} needs samples >= 2, got {sm.samples}")
    if sm.method == "sobol" and sm.samples & (sm.samples - 1):
        raise errors.fail(loc + ("samples",), f"sobol needs a power of 2 (e.g. {1 << sm.samples.bit_length()}), got {sm.samples}")


def _check_outputs(errors: FileErrors, out: OutputsTable, full: Model) -> tuple[str, ...]:
    names = {s.name for s in full.sections} | {e.name for e in full.elements}
    for i, ch in enumerate(out.channels or []):
        if ch not in names:
            raise errors.fail(("outputs", "channels", i), f"the model has no section or element {ch!r}; have {', '.join(sorted(names))}")
    if out.channels is not None and not out.channels:
        raise errors.fail(("outputs", "channels"), "list at least one section or element (or leave channels out for all)")
    sections = {s.name for s in full.sections}
    kept = set(out.channels) if out.channels is not None else sections
    applicable = [c for c, (sec, _) in PEAK_CRITERIA.items() if sec in sections and sec in kept]
    if out.criteria is True:
        return tuple(applicable)
    if out.criteria is False:
        return ()
    for i, c in enumerate(out.criteria):
        if c in HISTORY_CRITERIA:
            raise errors.fail(("outputs", "criteria", i), f"{c} needs each run's time history, which a study does not keep; "
                              "assess single runs with sbhm simulate --assess")
        if c not in PEAK_CRITERIA:
            raise errors.fail(("outputs", "criteria", i), f"unknown criterion {c!r}; a study computes {', '.join(PEAK_CRITERIA)}")
        if c not in applicable:
            raise errors.fail(("outputs", "criteria", i), f"{c} needs the section {PEAK_CRITERIA[c][0]!r} in the model and in outputs.channels")
    return tuple(dict.fromkeys(out.criteria))


__all__ = [
    "Axis",
    "EXCITATION_FIELDS",
    "HISTORY_CRITERIA",
    "METHODS",
    "PEAK_CRITERIA",
    "SOLVERS",
    "Study",
    "attach",
    "base_model",
    "belt_of",
    "excitation_from_table",
    "line_of",
    "read_study_file",
    "roof_of",
]
