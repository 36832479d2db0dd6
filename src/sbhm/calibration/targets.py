"""Peak-target cases: a base motion and the peak values a run under it should reach.

Often a paper gives no histories, only a table of peaks ("T12–L1 force 7.64 kN under the
50 ms pulse"). A :class:`TargetCase` is such a case: an excitation, a window, and target
values for **peak columns** of the results, named as :func:`sbhm.simulate_batch` names its
columns (:func:`peak_columns`):

* ``<section>.<field>`` for every section, the fields of :class:`sbhm.Peak`:
  ``initial_N``, ``max_compression_N``, ``t_max_compression_s``, ``max_tension_N``,
  ``t_max_tension_s`` (forces N, compression positive, ``max_tension_N`` a magnitude;
  times s from the start of the window);
* the same ``<element>.<field>`` for every element whose name is not also a section's;
* ``<element>.max_compression_m`` and ``<element>.max_extension_m`` (the deflection range,
  m) for every element.

Peaks come from every solver step (docs/physics.md §7), not from stored samples. In a
``--cases`` TOML file (:func:`sbhm.calibration.read_cases_toml`)::

    [[case]]
    name = "50 ms"
    excitation = "csv:pulse_50ms.csv,quantity=acceleration"
    targets = { "lumbar.max_compression_N" = 7640.0 }
    duration = 0.15          # optional window [s]; default: last excitation breakpoint + 0.1 s

The residual of a target is relative, ``(simulated - target) / |target|``, so a target must
be non-zero. Target cases mix with history cases in one fit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sbhm.errors import InputError
from sbhm.excitation import Excitation, HalfSine, PiecewiseAcceleration, Sine
from sbhm.excitation_spec import ExcitationSpec
from sbhm.excitation_spec import describe as describe_excitation
from sbhm.model import Model

#: fields of :class:`sbhm.Peak`, as the batch columns name them (N and s)
PEAK_FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")
#: fields of :class:`sbhm.result.DeflectionRange` (m), elements only
RANGE_FIELDS = ("max_compression_m", "max_extension_m")
#: the window after the excitation's last breakpoint when a target case gives no duration [s]
DEFAULT_TAIL = 0.1


def field_unit(key: str) -> str:
    """SI unit of a peak column (``N``, ``s`` or ``m``), from its field's suffix."""
    return {"N": "N", "s": "s", "m": "m"}[key.rsplit("_", 1)[-1]]


def peak_column_names(model: Model) -> tuple[str, ...]:
    """Every peak column a run of ``model`` has (module docstring), in the batch order."""
    sections = [s.name for s in model.sections]
    elements = [e.name for e in model.elements]
    cols = [f"{s}.{f}" for s in sections for f in PEAK_FIELDS]
    cols += [f"{e}.{f}" for e in elements if e not in sections for f in PEAK_FIELDS]
    cols += [f"{e}.{f}" for e in elements for f in RANGE_FIELDS]
    return tuple(cols)


def peak_columns(result: Any) -> dict[str, float]:
    """The peak columns of a :class:`sbhm.Result` (module docstring), as floats."""
    out: dict[str, float] = {}
    sections = set(result.section_names)
    for name, peak in result.peaks("sections").items():
        for f in PEAK_FIELDS:
            out[f"{name}.{f}"] = float(getattr(peak, f))
    for name, peak in result.peaks("elements").items():
        if name not in sections:
            for f in PEAK_FIELDS:
                out[f"{name}.{f}"] = float(getattr(peak, f))
    for name, rng in result.deflection_ranges().items():
        for f in RANGE_FIELDS:
            out[f"{name}.{f}"] = float(getattr(rng, f))
    return out


def default_duration(excitation: Excitation) -> float:
    """Window of a target case without ``duration`` [s]: the excitation's last breakpoint
    plus :data:`DEFAULT_TAIL` (a sine has none: give ``duration``)."""
    if isinstance(excitation, Sine):
        raise InputError("a target case under sine vibration needs duration= [s] (a sine has no end)")
    last = max([0.0, *excitation.breakpoints])
    return last + DEFAULT_TAIL


@dataclass(frozen=True, eq=False)
class TargetCase:
    """A case given by target peak values instead of a history.

    Parameters
    ----------
    name : str
        Case name.
    excitation : Excitation
        The base motion.
    targets : mapping
        Peak column (module docstring) → target value in SI (N, s, m); non-zero, finite.
    duration : float, optional
        Window [s] after settling (default :func:`default_duration`).
    excitation_spec, excitation_files
        The excitation as written and the base-motion files read (→ SHA-256), for the record.
    source : Path, optional
        The case file the case came from.
    """

    name: str
    excitation: Excitation
    targets: Mapping[str, float]
    duration: float = math.nan
    excitation_spec: str | None = None
    excitation_files: dict[str, str] = field(default_factory=dict)
    source: Path | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a target case needs a non-empty name, got {self.name!r}")
        if not isinstance(self.excitation, (PiecewiseAcceleration, HalfSine, Sine)):
            raise InputError(
                f"target case {self.name!r}: excitation must be a sbhm excitation (sbhm.upthrow(...) etc.), "
                f"got {type(self.excitation).__name__}"
            )
        if not isinstance(self.targets, Mapping) or not self.targets:
            raise InputError(f'target case {self.name!r}: targets must name at least one peak column, e.g. {{"lumbar.max_compression_N": 7640}}')
        clean: dict[str, float] = {}
        for key, value in self.targets.items():
            where = f"target case {self.name!r}: targets.{key}"
            if not isinstance(key, str) or "." not in key or key.rsplit(".", 1)[1] not in PEAK_FIELDS + RANGE_FIELDS:
                raise InputError(
                    f"target case {self.name!r}: {key!r} is no peak column; use <section or element>.<field> with field one of "
                    f"{', '.join(PEAK_FIELDS + RANGE_FIELDS)}"
                )
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{where} must be a number [{field_unit(key)}], got {value!r}")
            x = float(value)
            if not math.isfinite(x) or x == 0.0:
                raise InputError(f"{where} must be a finite non-zero number [{field_unit(key)}] (its error is relative), got {x!r}")
            clean[key] = x
        object.__setattr__(self, "targets", clean)
        if isinstance(self.duration, float) and math.isnan(self.duration):
            object.__setattr__(self, "duration", default_duration(self.excitation))
        else:
            if isinstance(self.duration, bool) or not isinstance(self.duration, (int, float)):
                raise InputError(f"target case {self.name!r}: duration must be a number [s] > 0, got {self.duration!r}")
            d = float(self.duration)
            if not (math.isfinite(d) and d > 0):
                raise InputError(f"target case {self.name!r}: duration must be a finite number [s] > 0, got {d!r}")
            object.__setattr__(self, "duration", d)
        if self.source is not None:
            object.__setattr__(self, "source", Path(self.source))

    def check(self, model: Model) -> None:
        """InputError if a target names a column ``model``'s runs do not have."""
        have = peak_column_names(model)
        for key in self.targets:
            if key not in have:
                name = key.rsplit(".", 1)[0]
                raise InputError(
                    f"target case {self.name!r}: model {model.name!r} has no peak column {key!r} (no section or element "
                    f"{name!r} with it; sections: {', '.join(s.name for s in model.sections)})"
                )

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (provenance): excitation, window and targets."""
        return {
            "name": self.name,
            "kind": "targets",
            "source": str(self.source) if self.source else None,
            "excitation": describe_excitation(self.excitation, self.excitation_spec, self.excitation_files),
            "duration_s": self.duration,
            "targets": dict(self.targets),
        }


@dataclass(frozen=True)
class TargetSpec:
    """A target case before its excitation file is read into a case: ``name`` (None: a
    default from the excitation), the parsed ``excitation``, ``targets``, ``duration``."""

    name: str | None
    excitation: ExcitationSpec
    targets: Mapping[str, float]
    duration: float | None = None
    source: Path | None = None

    def default_stem(self) -> Path:
        """What a default name is made from: the base-motion file, else the excitation kind."""
        file = self.excitation.params.get("file")
        if file is not None:
            return Path(str(file))
        return Path(f"targets-{self.excitation.kind}")


def load_target_case(spec: TargetSpec, name: str | None = None) -> TargetCase:
    """The :class:`TargetCase` of a :class:`TargetSpec` (named ``name``, else the spec's)."""
    label = name or spec.name
    if label is None:
        raise InputError("a target case needs a name")
    return TargetCase(
        label, spec.excitation.excitation, dict(spec.targets),
        math.nan if spec.duration is None else spec.duration,
        spec.excitation.to_spec(), dict(spec.excitation.files), spec.source,
    )


@dataclass(frozen=True)
class TargetScore:
    """How one target of one case is met: ``simulated`` against ``target`` (SI, ``unit``);
    ``error = simulated - target``, ``error_relative = error / |target|``."""

    case: str
    key: str
    unit: str
    weight: float
    target: float
    simulated: float

    @property
    def error(self) -> float:
        return self.simulated - self.target

    @property
    def error_relative(self) -> float:
        return self.error / abs(self.target)

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.case,
            "target": self.key,
            "unit": self.unit,
            "weight": self.weight,
            "target_value": self.target,
            "simulated": self.simulated,
            "error": self.error,
            "error_relative": self.error_relative,
        }


def score_targets(case: TargetCase, columns: Mapping[str, float], weights: Mapping[str, float]) -> tuple[TargetScore, ...]:
    """Scores of ``case``'s targets against a run's peak columns; ``weights`` by key."""
    return tuple(
        TargetScore(case.name, key, field_unit(key), float(weights.get(key, 1.0)), target, float(columns[key]))
        for key, target in case.targets.items()
    )


__all__ = [
    "DEFAULT_TAIL",
    "PEAK_FIELDS",
    "RANGE_FIELDS",
    "TargetCase",
    "TargetScore",
    "TargetSpec",
    "default_duration",
    "field_unit",
    "load_target_case",
    "peak_column_names",
    "peak_columns",
    "score_targets",
]
