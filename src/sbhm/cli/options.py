"""Typed option objects: what each command was asked, as frozen dataclasses.

Each command builds one of these from its typer parameters and passes it on; nothing
reads ``locals()``. The choices are enums, so ``--help`` lists them and click refuses any
other value with one sentence (exit code 2). The option objects check only how the flags
go together (a flag that the chosen excitation does not read, ``--format`` without
``--out``); every value is checked by the library it is given to, with a sentence that
names the field and its range (:class:`sbhm.errors.InputError`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any, Literal, Optional, Union

from sbhm.errors import InputError


class Solver(str, Enum):
    """``--solver``: the integrators of docs/physics.md §6."""

    euler = "euler"
    rk4 = "rk4"
    adaptive = "adaptive"


class SignalQuantity(str, Enum):
    """What a base-motion record holds."""

    acceleration = "acceleration"
    velocity = "velocity"
    displacement = "displacement"


class FileFormat(str, Enum):
    """``simulate --format``: the time-series file."""

    csv = "csv"
    parquet = "parquet"


class ChannelKind(str, Enum):
    """``assess --kind``: what a measured channel is."""

    acceleration = "acceleration"
    force = "force"


class ResponseQuantity(str, Enum):
    """``response --quantity``: seat-to-head transmissibility, apparent mass, impedance."""

    stht = "stht"
    apms = "apms"
    dpmi = "dpmi"


class Weighting(str, Enum):
    """``ride --weighting``: ISO 2631-1 frequency weighting."""

    k = "k"
    d = "d"


def settle_value(text: str) -> Union[Literal["static"], float]:
    """``--settle``: ``static`` or a number of seconds (the library checks its range)."""
    if str(text).strip() == "static":
        return "static"
    word = str(text).strip()
    try:
        return float(word)
    except ValueError:
        raise InputError(f"--settle must be 'static' or a number of seconds, got {text!r}") from None


def split_names(text: Optional[str]) -> Optional[list[str]]:
    """``"lumbar, cervical"`` -> ``["lumbar", "cervical"]`` (``None`` when not given)."""
    return [n.strip() for n in text.split(",") if n.strip()] if text else None


# --------------------------------------------------------------------------- simulate

#: the excitation flags of ``simulate``: flag -> (the key of the excitation grammar
#: (:mod:`sbhm.excitation_spec`) it sets, the kinds of excitation it belongs to)
EXCITATION_FLAGS: dict[str, tuple[str, tuple[str, ...]]] = {
    "--peak-velocity": ("peak_velocity", ("upthrow",)),
    "--rise-time": ("rise_time", ("upthrow",)),
    "--flight-time": ("flight_time", ("upthrow",)),
    "--stop-time": ("stop_time", ("upthrow",)),
    "--restitution": ("restitution", ("upthrow",)),
    "--start": ("start", ("upthrow", "halfsine")),
    "--peak-acceleration": ("peak", ("halfsine",)),
    "--pulse-duration": ("duration", ("halfsine",)),
    "--amplitude": ("amplitude", ("sine",)),
    "--frequency": ("frequency", ("sine",)),
    "--input": ("file", ("table", "csv")),
    "--column": ("column", ("table", "csv")),
    "--unit": ("unit", ("table", "csv")),
    "--quantity": ("quantity", ("csv",)),
}
#: the field of :class:`SimulateOptions` behind each excitation flag
_FLAG_FIELDS = {flag: flag[2:].replace("-", "_") if flag != "--input" else "input_file" for flag in EXCITATION_FLAGS}


@dataclass(frozen=True)
class SimulateOptions:
    """``sbhm simulate``: one run (units as in ``sbhm simulate --help``: SI)."""

    model: str
    seat: Optional[bool] = None
    seat_mass: Optional[float] = None
    seat_stiffness: Optional[float] = None
    seat_damping: Optional[float] = None
    headroom: Optional[float] = None
    roof_stiffness: Optional[float] = None
    roof_damping: Optional[float] = None
    belt: bool = False
    excitation: str = "upthrow"
    peak_velocity: Optional[float] = None
    rise_time: Optional[float] = None
    flight_time: Optional[float] = None
    stop_time: Optional[float] = None
    restitution: Optional[float] = None
    start: Optional[float] = None
    peak_acceleration: Optional[float] = None
    pulse_duration: Optional[float] = None
    amplitude: Optional[float] = None
    frequency: Optional[float] = None
    input_file: Optional[Path] = None
    quantity: Optional[SignalQuantity] = None
    column: Optional[str] = None
    unit: Optional[str] = None
    duration: float = 0.5
    solver: Solver = Solver.adaptive
    dt: Optional[float] = None
    settle: str = "static"
    output_dt: Optional[float] = None
    out: Optional[Path] = None
    file_format: Optional[FileFormat] = None
    as_json: bool = False
    assess: bool = False
    no_filter: bool = False
    report: bool = False

    def check(self) -> None:
        """Refuse flags that do not go together (the values, and what each excitation
        needs, are for the library to check)."""
        given = [flag for flag in EXCITATION_FLAGS if getattr(self, _FLAG_FIELDS[flag]) is not None]
        kind = self.excitation_kind
        if kind is None and given:
            raise InputError(
                f"{given[0]} cannot be combined with the full spec --excitation {self.excitation!r}; "
                "write the value into the spec instead (e.g. upthrow:peak_velocity=7,start=0.01)"
            )
        for flag in given:
            kinds = EXCITATION_FLAGS[flag][1]
            if kind not in kinds:
                raise InputError(f"{flag} applies only to --excitation {' or '.join(kinds)}, not {kind}")
        if self.dt is not None and self.solver is Solver.adaptive:
            raise InputError("--dt applies to the fixed-step solvers euler and rk4; the adaptive solver chooses its own steps")
        if self.seat is False and self.seat_fields():
            raise InputError("--no-seat contradicts --seat-mass / --seat-stiffness / --seat-damping, which put the model on a seat")
        if self.roof_fields() and self.headroom is None:
            raise InputError("--roof-stiffness and --roof-damping need --headroom (the gap in m between head and roof)")
        if self.out is None:
            if self.file_format is not None:
                raise InputError("--format applies only with --out DIR (the time series is written only there)")
            if self.output_dt is not None and not self.assess:
                raise InputError("--output-dt applies only with --out DIR (the time series is written only there) or --assess")
        if self.no_filter and not self.assess:
            raise InputError("--no-filter applies only with --assess")
        if self.report and self.out is None:
            raise InputError("--report needs --out DIR (the report is written there as report.html)")

    @property
    def excitation_kind(self) -> Optional[str]:
        """The kind named by ``--excitation`` when it is a bare kind (set by the flags),
        ``None`` when it is a full spec such as ``upthrow:peak_velocity=7``."""
        from sbhm.excitation_spec import KINDS

        text = self.excitation.strip()
        return text if text in KINDS else None

    def excitation_spec(self) -> "str | dict[str, Any]":
        """What :func:`sbhm.excitation_spec.parse` reads: the spec string as given, or the
        table of the bare kind and its flags."""
        kind = self.excitation_kind
        if kind is None:
            return self.excitation
        table: dict[str, Any] = {"kind": kind}
        for flag, (key, _) in EXCITATION_FLAGS.items():
            value = getattr(self, _FLAG_FIELDS[flag])
            if value is not None:
                table[key] = value.value if isinstance(value, Enum) else str(value) if isinstance(value, Path) else value
        return table

    def seat_fields(self) -> dict[str, float]:
        """The seat's given fields, by :class:`sbhm.Seat` name."""
        given = (("mass", self.seat_mass), ("stiffness", self.seat_stiffness), ("damping", self.seat_damping))
        return {k: v for k, v in given if v is not None}

    def roof_fields(self) -> dict[str, float]:
        """The roof's given fields, by :class:`sbhm.Roof` name."""
        given = (("stiffness", self.roof_stiffness), ("damping", self.roof_damping))
        return {k: v for k, v in given if v is not None}

    @property
    def keeps_series(self) -> bool:
        """Whether the run stores its time series (files to write, or an assessment)."""
        return self.out is not None or self.assess


# --------------------------------------------------------------------------- assess


@dataclass(frozen=True)
class AssessOptions:
    """``sbhm assess``: one measured channel."""

    input_file: Path
    kind: ChannelKind
    column: Optional[str] = None
    unit: Optional[str] = None
    criteria: tuple[str, ...] = ()
    tension_positive: bool = False
    no_filter: bool = False
    out: Optional[Path] = None
    as_json: bool = False

    def check(self) -> None:
        """Refuse flags that do not go together."""
        if self.tension_positive and self.kind is not ChannelKind.force:
            raise InputError("--tension-positive applies only to --kind force")
        if self.criteria:
            from sbhm.assessment import criteria_for

            try:
                criteria_for(self.kind.value, criteria=self.criteria)
            except InputError as exc:
                raise InputError(f"--criterion: {exc}") from None


# --------------------------------------------------------------------------- calibration


@dataclass(frozen=True)
class CaseOptions:
    """The reference cases of ``calibrate`` and ``compare``."""

    cases: tuple[str, ...] = ()
    cases_file: Optional[Path] = None
    channels: Optional[str] = None
    units: Optional[str] = None
    tension_positive: bool = False

    def check(self) -> None:
        """At least one case."""
        if not self.cases and self.cases_file is None:
            raise InputError(
                "give at least one --case [NAME=]REFERENCE.csv:EXCITATION "
                "(e.g. ref5.csv:upthrow:peak_velocity=5) or --cases FILE.toml"
            )

    @property
    def channel_list(self) -> Optional[list[str]]:
        return split_names(self.channels)

    def unit_map(self) -> Optional[dict[str, str]]:
        """``--units "a=kN,b=g"`` -> ``{"a": "kN", "b": "g"}``."""
        if not self.units:
            return None
        out = {}
        for part in self.units.split(","):
            key, sep, value = part.partition("=")
            if not sep or not key.strip() or not value.strip():
                raise InputError(f"--units must be NAME=UNIT pairs separated by commas, e.g. lumbar=kN,head.a=g; got {self.units!r}")
            out[key.strip()] = value.strip()
        return out


@dataclass(frozen=True)
class CalibrateOptions:
    """``sbhm calibrate``: the fit of a model's tables to reference cases."""

    model: str
    cases: CaseOptions
    out: Path
    elements: Optional[str] = None
    damping: Optional[str] = None
    free_linear: bool = False
    literature_bounds: bool = False
    starts: int = 1
    seed: int = 0
    tolerance: float = 0.10
    solver: Solver = Solver.adaptive
    dt: Optional[float] = None
    plot: Optional[Path] = None
    as_json: bool = False

    def fit_arguments(self) -> dict[str, Any]:
        """Keyword arguments of :func:`sbhm.calibration.fit` (less model, cases, progress)."""
        return {
            "elements": split_names(self.elements),
            "damping": split_names(self.damping) or (),
            "channels": self.cases.channel_list,
            "free_linear": self.free_linear,
            "literature_bounds": self.literature_bounds,
            "solver": self.solver.value,
            "dt": self.dt,
            "starts": self.starts,
            "seed": self.seed,
            "tolerance": self.tolerance,
        }


@dataclass(frozen=True)
class CompareOptions:
    """``sbhm compare``: scores of a model against reference cases, no fit."""

    model: str
    cases: CaseOptions
    solver: Solver = Solver.adaptive
    dt: Optional[float] = None
    out: Optional[Path] = None
    as_json: bool = False


# --------------------------------------------------------------------------- vibration and ride


@dataclass(frozen=True)
class ModesOptions:
    """``sbhm modes``."""

    model: str
    seat: Optional[bool] = None
    as_json: bool = False


@dataclass(frozen=True)
class ResponseOptions:
    """``sbhm response``: a frequency grid [Hz] and the quantity on it."""

    model: str
    seat: Optional[bool] = None
    quantity: ResponseQuantity = ResponseQuantity.stht
    fmin: float = 0.5
    fmax: float = 20.0
    points: int = 200
    log: bool = False
    out: Optional[Path] = None
    as_json: bool = False


@dataclass(frozen=True)
class RideOptions:
    """``sbhm ride``: a cab-floor record through a model."""

    model: str
    input_file: Path
    quantity: SignalQuantity = SignalQuantity.acceleration
    column: Optional[str] = None
    unit: Optional[str] = None
    seat: Optional[bool] = None
    solver: Solver = Solver.adaptive
    dt: Optional[float] = None
    sample_rate: float = 1000.0
    weighting: Weighting = Weighting.k
    as_json: bool = False


__all__ = [
    "AssessOptions",
    "CalibrateOptions",
    "CaseOptions",
    "ChannelKind",
    "CompareOptions",
    "EXCITATION_FLAGS",
    "FileFormat",
    "ModesOptions",
    "ResponseOptions",
    "ResponseQuantity",
    "RideOptions",
    "SignalQuantity",
    "SimulateOptions",
    "Solver",
    "Weighting",
    "settle_value",
    "split_names",
]
