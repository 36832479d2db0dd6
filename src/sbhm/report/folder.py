"""Reading a run folder (what ``sbhm simulate --out`` writes) back for a report (docs/report.md).

A run folder holds ``timeseries.csv`` (or ``.parquet``), ``peaks.json`` and the figures;
with ``--assess`` also ``criteria.json``; written by sbhm 0.1 or later also ``run.json``
(:func:`sbhm.report.run_record`). :func:`load_run` reads them and checks that they fit
together; :meth:`RunFolder.result` rebuilds the :class:`sbhm.Result` from the time series
(the numbers as written: 9 significant digits in CSV), so that figures and criteria can be
drawn and recomputed exactly as for the run itself.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sbhm.errors import InputError
from sbhm.report.record import SCHEMA, file_sha256

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from sbhm.assessment import Assessment
    from sbhm.criteria import Criterion
    from sbhm.result import Result

#: files a report lists but never reads as input
REPORT_NAME = "report.html"
_PEAK_KEYS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")
_CRITERION_KEYS = ("value", "limit", "unit", "source", "passed", "margin")


@dataclass(frozen=True)
class FolderFile:
    """One file of the folder: name, size [bytes] and SHA-256 (hex)."""

    name: str
    bytes: int
    sha256: str


@dataclass(frozen=True, eq=False)
class RunFolder:
    """The contents of a run folder (see the module docstring)."""

    path: Path
    record: dict[str, Any] | None
    peaks: dict[str, Any]
    criteria: dict[str, dict[str, Any]] | None
    series: "pd.DataFrame" = field(repr=False)
    series_file: str
    files: tuple[FolderFile, ...]

    def result(self) -> "Result":
        """The run's :class:`~sbhm.Result` rebuilt from the time series and ``peaks.json``."""
        return _result(self)

    def criteria_objects(self) -> dict[str, "Criterion"]:
        """``criteria.json`` as :class:`~sbhm.criteria.Criterion` objects, verdicts as recorded."""
        from sbhm.criteria import Criterion

        return {
            name: Criterion(name, float(c["value"]), float(c["limit"]), str(c["unit"]), str(c["source"]),
                            bool(c["passed"]), float(c["margin"]))
            for name, c in (self.criteria or {}).items()
        }

    def assessment(self) -> "Assessment | None":
        """The assessment recomputed from the time series (for its figure), filtered as the
        run was (``run.json``; default on); ``None`` when the folder has no criteria."""
        if self.criteria is None:
            return None
        from sbhm.assessment import assess

        filtered = True
        if self.record and isinstance(self.record.get("assessment"), dict):
            flag = self.record["assessment"].get("filtered")
            filtered = True if flag is None else bool(flag)
        return assess(self.result(), filter=filtered)


def _json(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{what}: {path} is missing") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{what}: {path} is not valid JSON ({exc})") from None


def _check_peaks(peaks: Any, path: Path) -> dict[str, Any]:
    if not isinstance(peaks, dict) or not {"model", "solver", "sections", "elements"} <= set(peaks):
        raise InputError(f"peaks.json: {path} must hold model, solver, sections and elements (as simulate --out writes)")
    for kind in ("sections", "elements"):
        for name, pk in peaks[kind].items():
            if not isinstance(pk, dict) or any(k not in pk for k in _PEAK_KEYS):
                raise InputError(f"peaks.json: {kind}.{name} must have {', '.join(_PEAK_KEYS)}")
    return peaks


def _check_criteria(data: Any) -> dict[str, dict[str, Any]]:
    crit = data.get("criteria") if isinstance(data, dict) else None
    if not isinstance(crit, dict):
        raise InputError('criteria.json must hold {"criteria": {NAME: {...}}} as simulate --assess writes')
    for name, c in crit.items():
        if not isinstance(c, dict) or any(k not in c for k in _CRITERION_KEYS):
            raise InputError(f"criteria.json: {name} must have {', '.join(_CRITERION_KEYS)}")
    return crit


def _check_record(record: Any) -> dict[str, Any]:
    if not isinstance(record, dict) or record.get("kind") != "run":
        raise InputError('run.json must be a run record ({"kind": "run", ...}) as simulate --out writes')
    schema = record.get("schema")
    if not isinstance(schema, int) or schema > SCHEMA:
        raise InputError(f"run.json: schema must be an integer <= {SCHEMA} (this sbhm reads up to {SCHEMA}), got {schema!r}")
    return record


def is_run_folder(path: Path) -> bool:
    """Whether ``path`` looks like a ``simulate --out`` folder."""
    return (path / "peaks.json").is_file() and any((path / f"timeseries.{x}").is_file() for x in ("csv", "parquet"))


def load_run(path: str | Path) -> RunFolder:
    """Read a run folder; bad or missing files raise :class:`InputError` naming the file."""
    import pandas as pd

    folder = Path(path)
    if not folder.is_dir():
        raise InputError(f"run folder {folder} does not exist or is not a folder")
    names = [f"timeseries.{x}" for x in ("csv", "parquet") if (folder / f"timeseries.{x}").is_file()]
    if not names:
        raise InputError(f"run folder {folder} has no timeseries.csv or timeseries.parquet (write it with simulate --out)")
    series_file = names[0]
    try:
        if series_file.endswith(".csv"):
            series = pd.read_csv(folder / series_file, index_col="time_s")
        else:
            series = pd.read_parquet(folder / series_file)
    except (ValueError, KeyError, OSError) as exc:
        raise InputError(f"{series_file}: {folder / series_file} cannot be read as a time series with index time_s ({exc})") from None
    if series.index.name != "time_s" or len(series) < 2:
        raise InputError(f"{series_file}: needs an index time_s and at least 2 samples, got {len(series)}")
    if not np.all(np.isfinite(series.to_numpy(dtype=float))):
        raise InputError(f"{series_file}: every value must be a finite number")
    peaks = _check_peaks(_json(folder / "peaks.json", "peaks.json"), folder / "peaks.json")
    criteria = _check_criteria(_json(folder / "criteria.json", "criteria.json")) if (folder / "criteria.json").is_file() else None
    record = _check_record(_json(folder / "run.json", "run.json")) if (folder / "run.json").is_file() else None
    files = tuple(
        FolderFile(p.name, p.stat().st_size, file_sha256(p))
        for p in sorted(folder.iterdir())
        if p.is_file() and p.name != REPORT_NAME and not p.name.startswith(".")
    )
    return RunFolder(folder, record, peaks, criteria, series, series_file, files)


def _result(run: RunFolder) -> "Result":
    from sbhm.result import Result, SolverInfo

    frame = run.series
    cols = list(frame.columns)
    sections = tuple(c for c in cols if "." not in c)
    elements = tuple(c[: -len(".force_N")] for c in cols if c.endswith(".force_N"))
    nodes = tuple(c[: -len(".u_m")] for c in cols if c.endswith(".u_m"))

    def block(names: tuple[str, ...], suffix: str) -> np.ndarray:
        missing = [n + suffix for n in names if n + suffix not in frame.columns]
        if missing:
            raise InputError(f"{run.series_file}: column {missing[0]} is missing")
        return frame[[n + suffix for n in names]].to_numpy(dtype=float) if names else np.zeros((len(frame), 0))

    peaks = run.peaks
    for kind, names in (("sections", sections), ("elements", elements)):
        if set(peaks[kind]) != set(names):
            raise InputError(f"peaks.json: its {kind} ({', '.join(peaks[kind])}) differ from the time series' ({', '.join(names)})")
    peak_array = np.array(
        [[float(peaks["elements"][n][k]) for n in elements] + [float(peaks["sections"][n][k]) for n in sections] for k in _PEAK_KEYS]
    )
    s = peaks["solver"]
    solver = SolverInfo(str(s.get("method", "?")), s.get("dt"), int(s.get("steps", 0)), int(s.get("rhs_evaluations", 0)))
    label = str(run.record["excitation"]["label"]) if run.record else "excitation not recorded"
    return Result(**_optional_fields(run, elements),
        model_name=str(peaks["model"]),
        excitation=label,
        solver=solver,
        node_names=nodes,
        element_names=elements,
        section_names=sections,
        time=frame.index.to_numpy(dtype=float),
        displacement=block(nodes, ".u_m"),
        velocity=block(nodes, ".v_m_s"),
        acceleration=block(nodes, ".a_m_s2"),
        deflection=block(elements, ".deflection_m"),
        element_force=block(elements, ".force_N"),
        section_force=frame[list(sections)].to_numpy(dtype=float),
        peak_array=peak_array,
    )


def _optional_fields(run: RunFolder, elements: tuple[str, ...]) -> dict[str, Any]:
    """The Result fields a folder may lack: the model's roles (recorded in run.json; the
    criteria read their channels by role; a folder without run.json of a built-in model
    takes the built-in's roles) and the elements' deflection ranges (peaks.json,
    ``max_compression_m`` / ``max_extension_m``)."""
    import sbhm

    out: dict[str, Any] = {}
    ranges = ("max_compression_m", "max_extension_m")
    element_peaks = run.peaks["elements"]
    if elements and all(k in element_peaks[n] for n in elements for k in ranges):
        out["deflection_array"] = np.array([[float(element_peaks[n][k]) for n in elements] for k in ranges])
    roles = (run.record or {}).get("roles")
    if isinstance(roles, dict):
        out["roles"] = sbhm.Roles.from_dict(roles)
    elif run.peaks.get("model") in sbhm.MODEL_NAMES:
        out["roles"] = sbhm.load_model(run.peaks["model"]).roles
    return out
