"""The ``[optimise]`` table of a study file, validated (pydantic v2) into a :class:`Problem`.

A study file (docs/studies.md) with an ``[optimise]`` table is a design problem
(docs/design-study.md gives the whole grammar with the worked example):

* the **scenario set** is the study's product of discrete axes — occupants x excitation
  lists x parameter lists (``[occupants]``, ``[excitation]``, ``[parameters]``; ranges
  ``{low, high}`` there are refused: what varies is in ``[optimise.variables]``);
* ``minimise`` — one result column (or a list of two or more: the Pareto front), taken
  over the scenario set as its worst case (``aggregate = "worst"``, the largest value;
  default) or its mean (``aggregate = "mean"``);
* ``subject_to`` — constraints that must hold in every scenario: ``"COLUMN <= NUMBER"``
  or ``"COLUMN >= NUMBER"`` on a numeric result column, or a criterion's ``passed``
  column alone (``"criteria.neck_compression.passed"``);
* ``method`` — ``differential_evolution`` (scipy, one objective; default) or ``nsga2``
  (pymoo, two or more objectives; default for them); ``generations``, ``population``,
  ``seed``, ``tol``;
* ``[optimise.variables]`` — design variables: a model path (:mod:`sbhm.studies.paths`)
  to ``{low, high}``, with ``also = [paths]`` (set to the same value, e.g. the two points
  of one stage of a load-stroke table) and ``per_occupant`` (``true``: one variable per
  occupant; ``"mass"``: the value [per kg] times the occupant's total body mass;
  ``"supported_mass"``: the value [per kg] times the mass the element carries at rest);
* ``[optimise.baseline]`` — the design the best one is compared with: ``name`` or ``file``
  (and ``seat``) as ``[model]``; default the ``[model]`` as written.

Result columns (:func:`result_columns`): the peaks ``<section|element>.<field>``, the
deflection ranges ``<element>.max_compression_m|max_extension_m`` and, for the study's
criteria, ``criteria.<name>.value|limit|ratio|margin|passed`` (``ratio`` = value / the
occupant's limit, ``margin`` = (limit - value) / limit). Every error is one
:class:`~sbhm.errors.InputError` sentence naming the file, the line and the key path.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from sbhm.errors import InputError
from sbhm.model import Model
from sbhm.studies import paths as P
from sbhm.studies.spec import FileErrors, SeatTable, Study, attach, base_model, belt_of, pydantic_error, read_study_file, roof_of

METHODS = ("differential_evolution", "nsga2")
AGGREGATES = ("worst", "mean")
PEAK_FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")
RANGE_FIELDS = ("max_compression_m", "max_extension_m")
CRITERION_FIELDS = ("value", "limit", "ratio", "margin")
_CONSTRAINT = re.compile(r"^\s*(?P<column>[^\s<>=]+)\s*(?P<op><=|>=|<|>)\s*(?P<bound>[-+0-9.eE]+|[-+]?inf)\s*$")


# --------------------------------------------------------------------------- tables


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class VariableTable(_Table):
    low: float
    high: float
    also: list[str] = []
    per_occupant: bool | Literal["mass", "supported_mass"] = False


class BaselineTable(_Table):
    name: str | None = None
    file: str | None = None
    seat: bool | SeatTable | None = None


class OptimiseTable(_Table):
    minimise: str | list[str]
    aggregate: Literal["worst", "mean"] = "worst"
    subject_to: list[str] = []
    method: Literal["differential_evolution", "nsga2"] | None = None
    variables: dict[str, VariableTable]
    generations: int = 30
    population: int | None = None
    seed: int = 0
    tol: float = 0.01
    baseline: BaselineTable | None = None


_KEYS: dict[tuple[str, ...], type[_Table]] = {(): OptimiseTable, ("baseline",): BaselineTable}


# --------------------------------------------------------------------------- the resolved problem


@dataclass(frozen=True)
class Variable:
    """One design variable: ``name`` is its key in the results (the path, or
    ``PATH@OCCUPANT`` for one of a per-occupant set), ``paths`` the model paths it sets
    (its own and those of ``also``), ``low``..``high`` its bounds, ``occupant`` the
    occupant it belongs to (per-occupant sets) and ``rule`` how a value becomes the
    number set: ``value`` (as it is), ``mass`` (times the occupant's total body mass
    [kg]) or ``supported_mass`` (times the mass [kg] the element carries at rest)."""

    name: str
    paths: tuple[str, ...]
    low: float
    high: float
    occupant: str | None = None
    rule: Literal["value", "mass", "supported_mass"] = "value"

    @property
    def element(self) -> str | None:
        """The element the variable's first path names (``None`` for other paths)."""
        pp = P.parse(self.paths[0])
        return pp.target if pp.kind == "element" else None


@dataclass(frozen=True)
class Constraint:
    """``column op bound`` (``op`` ``<=`` or ``>=``), or with ``bound`` None a criterion's
    ``passed`` column, judged by the criterion's margin (limit - value) / limit >= 0."""

    text: str
    column: str
    op: Literal["<=", ">="] = "<="
    bound: float | None = None

    @property
    def criterion(self) -> str | None:
        if self.bound is not None:
            return None
        return self.column.split(".")[1]

    @property
    def measured(self) -> str:
        """The column whose worst value the constraint reports."""
        return f"criteria.{self.criterion}.margin" if self.bound is None else self.column


@dataclass(frozen=True, eq=False)
class Problem:
    """A validated design problem (build one with :func:`read_problem`)."""

    study: Study
    table: OptimiseTable = field(repr=False)
    variables: tuple[Variable, ...]
    objectives: tuple[str, ...]
    constraints: tuple[Constraint, ...]
    method: str
    baseline: Model = field(repr=False)  # the baseline's model before occupants, roof and belt
    columns: tuple[str, ...] = field(repr=False)
    baseline_named: str = ""

    @property
    def aggregate(self) -> str:
        return self.table.aggregate

    @property
    def path(self) -> Path:
        return self.study.path

    @property
    def sha256(self) -> str:
        return self.study.sha256

    @property
    def bounds(self) -> list[tuple[float, float]]:
        return [(v.low, v.high) for v in self.variables]


# --------------------------------------------------------------------------- errors


def _tables(parent: tuple[str, ...]) -> type[_Table] | None:
    """The table class at a key path of ``[optimise]`` (to list its allowed keys)."""
    return _KEYS.get(parent) or (VariableTable if len(parent) == 2 and parent[0] == "variables" else None)


# --------------------------------------------------------------------------- columns


def result_columns(study: Study, model: Model) -> tuple[str, ...]:
    """The numeric result columns of every run (the constraint and objective names),
    and the ``criteria.<name>.passed`` columns, of ``model`` (roof and belt attached)."""
    sections = [s.name for s in model.sections]
    out = [f"{s}.{f}" for s in sections for f in PEAK_FIELDS]
    out += [f"{e.name}.{f}" for e in model.elements if e.name not in sections for f in PEAK_FIELDS]
    out += [f"{e.name}.{f}" for e in model.elements for f in RANGE_FIELDS]
    for name in study.criteria:
        out += [f"criteria.{name}.{f}" for f in CRITERION_FIELDS + ("passed",)]
    return tuple(out)


def _column(errors: FileErrors, loc: tuple[Any, ...], name: str, columns: tuple[str, ...], study: Study) -> None:
    if name in columns and not name.endswith(".passed"):
        return
    if name.endswith(".passed") and name in columns:
        raise errors.fail(loc, f"{name} is true or false: give it alone as a constraint (e.g. subject_to = [\"{name}\"])")
    if name.startswith("criteria."):
        known = ", ".join(study.criteria) or "none (outputs.criteria is off)"
        raise errors.fail(loc, f"unknown result column {name!r}; the study's criteria are {known}, each with "
                          f"criteria.<name>.{'|'.join(CRITERION_FIELDS)}|passed")
    heads = sorted({c.split(".")[0] for c in columns if not c.startswith("criteria.")})
    raise errors.fail(loc, f"unknown result column {name!r}; columns are <section|element>.<field> with "
                      f"sections and elements {', '.join(heads)} and fields {', '.join(PEAK_FIELDS + RANGE_FIELDS)}")


def parse_constraint(text: str) -> Constraint:
    """``"COLUMN <= NUMBER"``, ``"COLUMN >= NUMBER"`` (``<``, ``>`` read the same) or a
    bare ``criteria.<name>.passed`` (syntax only)."""
    stripped = text.strip()
    if re.fullmatch(r"criteria\.[A-Za-z0-9_]+\.passed", stripped):
        return Constraint(text, stripped)
    m = _CONSTRAINT.match(text)
    if not m:
        raise InputError(f"{text!r} is not a constraint: write \"COLUMN <= NUMBER\", \"COLUMN >= NUMBER\" or "
                         "\"criteria.<name>.passed\"")
    try:
        bound = float(m.group("bound"))
    except ValueError:
        raise InputError(f"{text!r}: {m.group('bound')!r} is not a number") from None
    if not math.isfinite(bound):
        raise InputError(f"{text!r}: the bound must be a finite number, got {bound}")
    return Constraint(text, m.group("column"), "<=" if m.group("op").startswith("<") else ">=", bound)


# --------------------------------------------------------------------------- reading


def read_problem(path: str | Path) -> Problem:
    """Read and validate a study file with an ``[optimise]`` table; every problem raises
    one :class:`InputError` sentence."""
    study = read_study_file(path)
    text = study.path.read_text(encoding="utf-8")
    errors = FileErrors(study.path, text, prefix=("optimise",))
    raw = tomllib.loads(text).get("optimise")
    if raw is None:
        raise InputError(f"study file {study.path.name} has no [optimise] table: give minimise and "
                         "[optimise.variables] (or run it with sbhm study run)")
    try:
        table = OptimiseTable.model_validate(raw)
    except ValidationError as exc:
        raise pydantic_error(errors, exc, raw, _tables) from None
    return _resolve(study, table, errors)


def _resolve(study: Study, table: OptimiseTable, errors: FileErrors) -> Problem:
    m = study.table.model
    full = attach(study.model, roof_of(m), belt_of(m))
    columns = result_columns(study, full)
    ranges = [a.name for a in study.axes if not a.discrete]
    if ranges:
        raise errors.fail(("variables",), f"the study samples ranges ({', '.join(ranges)}); an optimisation's scenarios are "
                          "lists only: make them lists, and put what the optimiser varies in [optimise.variables]")
    # objectives
    objectives = (table.minimise,) if isinstance(table.minimise, str) else tuple(table.minimise)
    if not objectives:
        raise errors.fail(("minimise",), "give at least one result column to minimise")
    for i, name in enumerate(objectives):
        _column(errors, ("minimise",) if isinstance(table.minimise, str) else ("minimise", i), name, columns, study)
    if len(set(objectives)) != len(objectives):
        raise errors.fail(("minimise",), "an objective is listed twice")
    method = table.method or ("nsga2" if len(objectives) > 1 else "differential_evolution")
    if method == "differential_evolution" and len(objectives) > 1:
        raise errors.fail(("method",), "differential_evolution minimises one objective; two or more make a Pareto front: "
                          "use method = \"nsga2\" (or leave method out)")
    if method == "nsga2" and len(objectives) < 2:
        raise errors.fail(("method",), "nsga2 finds the Pareto front of two or more objectives; one objective is "
                          "minimised by differential_evolution (or leave method out)")
    # settings
    if table.generations < 1:
        raise errors.fail(("generations",), f"must be an integer >= 1, got {table.generations}")
    if table.population is not None and table.population < (5 if method == "differential_evolution" else 4):
        low = 5 if method == "differential_evolution" else 4
        raise errors.fail(("population",), f"must be an integer >= {low} for {method}, got {table.population}")
    if table.seed < 0:
        raise errors.fail(("seed",), f"must be an integer >= 0, got {table.seed}")
    if not (math.isfinite(table.tol) and table.tol >= 0):
        raise errors.fail(("tol",), f"must be a finite number >= 0, got {table.tol:g}")
    # constraints
    constraints = []
    for i, text in enumerate(table.subject_to):
        try:
            c = parse_constraint(text)
        except InputError as exc:
            raise errors.fail(("subject_to", i), str(exc)) from None
        if c.bound is None:
            if c.column not in columns:
                raise errors.fail(("subject_to", i), f"{c.column}: the study computes no such criterion; its criteria are "
                                  f"{', '.join(study.criteria) or 'none (outputs.criteria is off)'}")
        else:
            _column(errors, ("subject_to", i), c.column, columns, study)
        constraints.append(c)
    variables = _variables(study, table, errors, full)
    baseline, named = _baseline(study, table, errors)
    return Problem(study, table, tuple(variables), objectives, tuple(constraints), method, baseline, columns, named)


def _variables(study: Study, table: OptimiseTable, errors: FileErrors, full: Model) -> list[Variable]:
    if not table.variables:
        raise errors.fail(("variables",), "give at least one design variable: a model path = {low, high}")
    taken = set(study.table.parameters)
    out: list[Variable] = []
    seen: dict[str, str] = {}
    for key, v in table.variables.items():
        loc = ("variables", key)
        paths = (key, *v.also)
        for j, text in enumerate(paths):
            where = loc if j == 0 else loc + ("also", j - 1)
            try:
                pp = P.parse(text)
                if pp.kind in ("node", "element"):
                    target = full if pp.kind == "element" and pp.target not in [e.name for e in study.model.elements] else study.model
                    P.check(pp, target)
                elif (pp.kind == "roof" and roof_of(study.table.model) is None) or (pp.kind == "belt" and belt_of(study.table.model) is None):
                    raise InputError(f"{text}: the model has no {pp.kind}; set model.{'headroom' if pp.kind == 'roof' else 'belt'}")
            except InputError as exc:
                raise errors.fail(where, str(exc)) from None
            if text in taken:
                raise errors.fail(where, f"{text} is also in [parameters]: a number is either a scenario value or a design variable")
            if text in seen:
                raise errors.fail(where, f"{text} is set by the design variable {seen[text]!r} already")
            seen[text] = key
        if not (math.isfinite(v.low) and math.isfinite(v.high) and v.low < v.high):
            raise errors.fail(loc, f"needs finite low < high, got low = {v.low:g}, high = {v.high:g}")
        rule: Literal["value", "mass", "supported_mass"] = "value" if v.per_occupant in (False, True) else v.per_occupant  # type: ignore[assignment]
        if v.per_occupant is not False and not study.occupants:
            raise errors.fail(loc + ("per_occupant",), "a per-occupant design variable needs [occupants]")
        if rule == "supported_mass" and P.parse(key).kind != "element":
            raise errors.fail(loc + ("per_occupant",), "supported_mass scales an element's number by the mass the element "
                              "carries at rest: give an elements.<name>.law path")
        if v.per_occupant is True:
            out += [Variable(f"{key}@{label}", paths, v.low, v.high, label) for label in study.occupants]
        else:
            out.append(Variable(key, paths, v.low, v.high, None, rule))
    return out


def _baseline(study: Study, table: OptimiseTable, errors: FileErrors) -> tuple[Model, str]:
    b = table.baseline
    if b is None:
        return study.model, "the [model] as written"
    if (b.name is None) == (b.file is None):
        raise errors.fail(("baseline",), "give exactly one of name (a built-in model) or file (a model JSON)")
    m = study.table.model
    try:
        mt = m.model_copy(update={"name": b.name, "file": b.file, "seat": b.seat if b.seat is not None else m.seat})
        file_model = Model.load(study.base_dir / b.file) if b.file is not None else None
        model = base_model(mt, study.base_dir, file_model)
    except InputError as exc:
        raise errors.fail(("baseline", "name" if b.name else "file"), str(exc)) from None
    return model, f"model {b.name!r}" if b.name else f"model file {b.file}"


__all__ = ["AGGREGATES", "Constraint", "METHODS", "Problem", "Variable", "parse_constraint", "read_problem", "result_columns"]
