"""Reference runs to calibrate against: CSV channels in SI units, paired with their excitation.

A reference case is one run of the real thing (a MADYMO or LS-DYNA dummy, a sled or drop
test) under one base motion: a time column and one or more channels. Inside sbhm every
channel is in SI units with the model's sign conventions (docs/physics.md §1):

* forces in N, **compression positive**; accelerations in m/s², **upward positive, gravity
  excluded** (0 at rest, as :attr:`sbhm.Result.acceleration`); displacements and
  deflections in m, velocities in m/s;
* time in s from the start of the excitation (window time ``t = 0``, after settling).

Channel names (what each column is compared with in the model) are those of
:mod:`sbhm.calibration.channels`: ``lumbar`` (a section force), ``<element>.force``,
``<element>.deflection``, ``head.a`` (a node acceleration), ``<node>.v``, ``<node>.u``.

Files are read by :func:`sbhm.io.read_csv`: units come from the column header,
``lumbar [kN]``, ``lumbar (kN)`` or a suffix ``lumbar_kN`` / ``head.a_g`` /
``head.a_m_s2`` (so that the ``timeseries.csv`` written by ``sbhm simulate`` is itself a
valid reference), or from ``units={"lumbar": "kN"}``; the units are those of
:mod:`sbhm.units`. A channel without a unit is taken in the SI unit of its quantity
(recorded in :attr:`ReferenceCase.units`).

Case specs (:data:`CASE_GRAMMAR`) name a reference file and its excitation in one string,
``[NAME=]REFERENCE:EXCITATION``, the excitation in the grammar of :mod:`sbhm.excitation_spec`.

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

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sbhm import units as U
from sbhm.calibration.channels import SPINAL, ChannelKind, channel_kind, channel_quantity, channel_series, split_header
from sbhm.calibration.targets import TargetCase, TargetSpec, load_target_case
from sbhm.errors import InputError
from sbhm.excitation import Excitation, HalfSine, PiecewiseAcceleration, Sine
from sbhm.excitation_spec import GRAMMAR, KINDS, ExcitationSpec
from sbhm.excitation_spec import describe as describe_excitation
from sbhm.excitation_spec import parse as parse_excitation
from sbhm.io import read_csv, sha256_of

#: the unit table the reference reader uses (:data:`sbhm.units.UNITS`)
UNITS = U.UNITS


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
    if isinstance(channels, str):
        channels = [c.strip() for c in channels.split(",") if c.strip()]
    if channels is not None and not isinstance(channels, Mapping):
        channels = list(channels)
    names = None if channels is None else list(channels)
    table = read_csv(
        p, channel_quantity, columns=channels, units=units, names=names, min_rows=3, what="reference file",
    )
    if not table.has_header and channels is None:
        raise InputError(f"reference file {p} has no header row: name its channel (channels=['lumbar'])")
    chans: dict[str, np.ndarray] = {}
    for column in table.columns:
        values = np.array(column.values)
        if tension_positive and column.quantity == "force":
            values = -values
        chans[column.name] = values
    case = ReferenceCase(
        name or p.stem, excitation, table.time, chans, p, table.sha256, table.units,
        excitation_spec, dict(excitation_files or {}), bool(tension_positive),
    )
    if check_sign:
        check_signs(case, tension_positive=tension_positive)
    return case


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

CASE_GRAMMAR = (
    "[NAME=]REFERENCE:EXCITATION, where REFERENCE is the reference CSV file, NAME the case's name (default: the\n"
    "file's name, made unique), and EXCITATION one of\n" + "\n".join("  " + line for line in GRAMMAR.splitlines())
)

#: ``NAME=`` before a case spec: a name without '=', ':', '/' or '\\'
_NAME_RE = re.compile(r"^\s*(?P<name>[^=:/\\]+?)\s*=(?P<rest>.*)$", re.DOTALL)


@dataclass(frozen=True)
class CaseSpec:
    """A reference case before its file is read: ``name`` (None: a default from the file
    name), the ``reference`` file, its ``excitation``, and the reading options of
    :func:`load_reference` (None: the caller's defaults)."""

    name: str | None
    reference: Path
    excitation: ExcitationSpec
    channels: Sequence[str] | Mapping[str, str] | None = None
    units: Mapping[str, str] | None = None
    tension_positive: bool | None = None
    check_sign: bool | None = None


def parse_case_spec(spec: str, *, base_dir: str | Path | None = None) -> CaseSpec:
    """``"five=ref5.csv:upthrow:peak_velocity=5"`` → a :class:`CaseSpec` (grammar:
    :data:`CASE_GRAMMAR`). The excitation starts at the first ``:``-separated part that
    is an excitation kind, so a drive letter (``C:\\data\\ref.csv:upthrow``) is fine.
    Relative files are taken from ``base_dir`` (default: the working directory)."""
    if not isinstance(spec, str) or ":" not in spec:
        raise InputError(
            f"case {spec!r} must be REFERENCE.csv:EXCITATION or NAME=REFERENCE.csv:EXCITATION, "
            "e.g. ref5.csv:upthrow:peak_velocity=5"
        )
    name: str | None = None
    body = spec
    m = _NAME_RE.match(spec)
    if m:
        name, body = m.group("name").strip(), m.group("rest")
        if not name:
            raise InputError(f"case {spec!r}: the name before '=' is empty")
    parts = body.split(":")
    at = next((i for i in range(1, len(parts)) if parts[i].strip() in KINDS), None)
    if at is None:
        raise InputError(f"case {spec!r}: name the excitation after the reference file: one of {', '.join(KINDS)}")
    text = ":".join(parts[:at]).strip()
    if not text:
        raise InputError(f"case {spec!r} names no reference file before the excitation")
    root = Path(base_dir) if base_dir is not None else None
    ref = _resolve(text, root)
    exc = parse_excitation(":".join(parts[at:]).strip(), base_dir=root, what=f"case {name or text}: excitation")
    return CaseSpec(name, ref, exc)


def parse_case(spec: str, *, base_dir: str | Path | None = None) -> tuple[Path, Excitation]:
    """``"ref5.csv:upthrow:peak_velocity=5,rise_time=0.02"`` → ``(Path("ref5.csv"), upthrow(5, 0.02))``
    (:func:`parse_case_spec` without the name and the spec)."""
    case = parse_case_spec(spec, base_dir=base_dir)
    return case.reference, case.excitation.excitation


def load_case(
    spec: str | CaseSpec,
    *,
    channels: Sequence[str] | Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    tension_positive: bool = False,
    check_sign: bool = True,
    name: str | None = None,
    base_dir: str | Path | None = None,
) -> ReferenceCase:
    """:func:`parse_case_spec` then :func:`load_reference`, recording the excitation spec
    and the hash of a base-motion file in the case (its provenance). The case's name is
    ``name``, else the spec's ``NAME=``, else the file stem."""
    case = spec if isinstance(spec, CaseSpec) else parse_case_spec(spec, base_dir=base_dir)
    return load_reference(
        case.reference, case.excitation.excitation,
        channels=case.channels if case.channels is not None else channels,
        units=case.units if case.units is not None else units,
        tension_positive=case.tension_positive if case.tension_positive is not None else tension_positive,
        check_sign=case.check_sign if case.check_sign is not None else check_sign,
        name=name or case.name, excitation_spec=case.excitation.to_spec(), excitation_files=case.excitation.files,
    )


def default_names(paths: Sequence[str | Path], taken: Sequence[str] = ()) -> list[str]:
    """Distinct case names for reference files: the file stem, extended by as many parent
    folders as needed to tell the files apart (``a/timeseries``, ``b/timeseries``), and
    numbered (``ref #2``) for the same file given twice; never one of ``taken``."""
    parts = [Path(p).absolute().with_suffix("").parts for p in paths]
    depth = [1] * len(parts)
    reserved = set(taken)

    def candidate(i: int) -> str:
        return "/".join(parts[i][-depth[i]:])

    while True:
        names = [candidate(i) for i in range(len(parts))]
        clash = [i for i, n in enumerate(names)
                 if n in reserved or any(names[j] == n and parts[j] != parts[i] for j in range(len(parts)))]
        grow = [i for i in clash if depth[i] < len(parts[i]) - 1]
        if not grow:
            break
        for i in grow:
            depth[i] += 1
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        label = n if seen[n] == 1 and n not in reserved else f"{n} #{seen[n] + (n in reserved)}"
        out.append(label)
    return out


def load_cases(
    specs: Sequence[str | CaseSpec | TargetSpec],
    *,
    channels: Sequence[str] | Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    tension_positive: bool = False,
    check_sign: bool = True,
    base_dir: str | Path | None = None,
) -> list[Any]:
    """Several cases (spec strings, or :class:`CaseSpec` / :class:`~sbhm.calibration.targets.TargetSpec`
    from :func:`read_cases_toml`), with distinct names: an explicit name is kept (two equal
    ones are an InputError); a case without one gets :func:`default_names` of its file (a
    target case: of its base-motion file), so two ``…/timeseries.csv`` files become
    ``a/timeseries`` and ``b/timeseries``. The options apply to every reference case that
    does not set its own. Returns :class:`ReferenceCase` and
    :class:`~sbhm.calibration.targets.TargetCase` objects in the order given."""
    parsed = [s if isinstance(s, (CaseSpec, TargetSpec)) else parse_case_spec(s, base_dir=base_dir) for s in specs]
    if not parsed:
        raise InputError("give at least one reference case")
    explicit = [c.name for c in parsed if c.name is not None]
    dup = next((n for n in explicit if explicit.count(n) > 1), None)
    if dup is not None:
        raise InputError(f"two reference cases are named {dup!r}; give them distinct names (NAME=REFERENCE:EXCITATION)")
    unnamed = [c for c in parsed if c.name is None]
    stems = [c.default_stem() if isinstance(c, TargetSpec) else c.reference for c in unnamed]
    names = iter(default_names(stems, taken=explicit))
    out: list[Any] = []
    for c in parsed:
        label = c.name if c.name is not None else next(names)
        if isinstance(c, TargetSpec):
            out.append(load_target_case(c, label))
        else:
            out.append(load_case(c, channels=channels, units=units, tension_positive=tension_positive,
                                 check_sign=check_sign, name=label))
    return out


def _resolve(text: str, root: Path | None) -> Path:
    p = Path(text)
    return p if root is None or p.is_absolute() else root / p


def reference_from_result(
    result: Any,
    excitation: Excitation,
    channels: Sequence[str],
    *,
    name: str,
    t_end: float | None = None,
) -> ReferenceCase:
    """A reference case from a sbhm :class:`~sbhm.Result` (synthetic references, tests)."""
    if result.time.size < 3:
        raise InputError("reference_from_result needs a result with stored time series (output_dt not None)")
    keep = result.time <= (t_end if t_end is not None else np.inf) + 1e-12
    chans = {ch: channel_series(result, ch)[keep] for ch in channels}
    return ReferenceCase(name, excitation, result.time[keep], chans)


_TOML_KEYS = ("spec", "reference", "excitation", "channels", "units", "tension_positive", "check_sign", "name", "targets",
              "duration")
#: keys of a history case that a target case (``targets =``) cannot have
_HISTORY_ONLY = ("spec", "reference", "channels", "units", "tension_positive", "check_sign")


def read_cases_toml(path: str | Path) -> list[CaseSpec | TargetSpec]:
    """Case specs from a TOML file: one ``[[case]]`` table per case, either with a spec
    string or with the reference and its excitation apart, or a peak-target case
    (:mod:`sbhm.calibration.targets`) with an excitation and ``targets``, e.g.

    .. code-block:: toml

        [[case]]
        spec = "ref5.csv:upthrow:peak_velocity=5"   # the --case grammar (CASE_GRAMMAR)
        channels = ["lumbar", "cervical"]           # optional
        units = { lumbar = "kN" }                   # optional
        tension_positive = false                    # optional
        name = "5 m/s"                              # optional

        [[case]]
        reference = "ref10.csv"
        excitation = { kind = "upthrow", peak_velocity = 10 }   # or "upthrow:peak_velocity=10"

        [[case]]
        name = "50 ms"
        excitation = "csv:pulse_50ms.csv,quantity=acceleration"
        targets = { "lumbar.max_compression_N" = 7640.0 }      # peak columns, SI units
        duration = 0.15                                        # optional window [s]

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
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise InputError(f"case file {p} needs at least one [[case]] table with a spec")
    out: list[CaseSpec | TargetSpec] = []
    for i, table in enumerate(tables, start=1):
        where = f"case file {p}, case {i}"
        unknown = sorted(set(table) - set(_TOML_KEYS))
        if unknown:
            raise InputError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(_TOML_KEYS)}")
        if "targets" in table:
            out.append(_target_spec(where, table, p))
            continue
        if "duration" in table:
            raise InputError(f"{where}: duration is for target cases (with targets =); a history case runs over its reference's time")
        if "spec" in table:
            if "reference" in table or "excitation" in table:
                raise InputError(f"{where}: give either spec or reference and excitation, not both")
            case = parse_case_spec(_text(where, "spec", table["spec"]), base_dir=p.parent)
        elif "reference" in table and "excitation" in table:
            ref = _text(where, "reference", table["reference"])
            motion = table["excitation"]
            if not isinstance(motion, (str, dict)):
                raise InputError(f"{where}: excitation must be a spec string or a table, got {motion!r}")
            case = CaseSpec(None, _resolve(ref, p.parent), parse_excitation(motion, base_dir=p.parent, what=f"{where}: excitation"))
        else:
            raise InputError(f'{where} has no spec (e.g. spec = "ref5.csv:upthrow:peak_velocity=5", or reference and excitation)')
        channels = table.get("channels")
        if channels is not None and not (
            isinstance(channels, list) and all(isinstance(c, str) for c in channels)
            or isinstance(channels, dict) and all(isinstance(c, str) for c in channels.values())
        ):
            raise InputError(f"{where}: channels must be a list of channel names or a table channel = column, got {channels!r}")
        units = table.get("units")
        if units is not None and not (isinstance(units, dict) and all(isinstance(u, str) for u in units.values())):
            raise InputError(f'{where}: units must be a table like {{ lumbar = "kN" }}, got {units!r}')
        flags = {}
        for key in ("tension_positive", "check_sign"):
            if key in table and not isinstance(table[key], bool):
                raise InputError(f"{where}: {key} must be true or false, got {table[key]!r}")
            flags[key] = table.get(key)
        name = table.get("name", case.name)
        if name is not None:
            name = _text(where, "name", name)
        out.append(CaseSpec(name, case.reference, case.excitation, channels, units, flags["tension_positive"], flags["check_sign"]))
    return out


def _target_spec(where: str, table: Mapping[str, Any], p: Path) -> TargetSpec:
    """The :class:`TargetSpec` of a ``[[case]]`` table with ``targets``."""
    extra = [k for k in _HISTORY_ONLY if k in table]
    if extra:
        raise InputError(f"{where}: a target case (targets =) takes name, excitation, targets and duration, not {extra[0]}")
    if "excitation" not in table:
        raise InputError(f'{where}: a target case needs an excitation, e.g. excitation = "csv:pulse.csv,quantity=acceleration"')
    motion = table["excitation"]
    if not isinstance(motion, (str, dict)):
        raise InputError(f"{where}: excitation must be a spec string or a table, got {motion!r}")
    targets = table["targets"]
    if not isinstance(targets, dict) or not targets:
        raise InputError(f'{where}: targets must be a table of peak columns, e.g. targets = {{ "lumbar.max_compression_N" = 7640.0 }}')
    duration = table.get("duration")
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))):
        raise InputError(f"{where}: duration must be a number [s] > 0, got {duration!r}")
    name = _text(where, "name", table["name"]) if "name" in table else None
    exc = parse_excitation(motion, base_dir=p.parent, what=f"{where}: excitation")
    spec = TargetSpec(name, exc, dict(targets), None if duration is None else float(duration), p)
    load_target_case(spec, name or "check")  # every bad target or duration is an error now, naming the file
    return spec


def load_cases_toml(path: str | Path) -> list[ReferenceCase | TargetCase]:
    """The cases of a TOML case file (:func:`read_cases_toml`): reference cases and
    peak-target cases, named as :func:`load_cases` names them."""
    return load_cases(read_cases_toml(path))


def _text(where: str, key: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"{where}: {key} must be a non-empty text, got {value!r}")
    return value.strip()


__all__ = [
    "CASE_GRAMMAR",
    "CaseSpec",
    "ChannelKind",
    "ReferenceCase",
    "SPINAL",
    "UNITS",
    "channel_kind",
    "channel_quantity",
    "check_signs",
    "default_names",
    "describe_excitation",
    "excitation_leading_sign",
    "leading_sign",
    "load_case",
    "load_cases",
    "load_cases_toml",
    "load_reference",
    "parse_case",
    "parse_case_spec",
    "read_cases_toml",
    "reference_from_result",
    "sha256_of",
    "split_header",
]
