"""Reading a study folder and the statistics of its report (docs/report.md, "Adding a report kind").

A study folder holds ``results.parquet`` (one row per run: ``run``, the axis columns named
by their paths, the peak columns ``<section|element>.<field>``, the criteria columns
``criteria.<name>.value|passed|limit[|margin]`` and ``status``), the study file
``study.toml`` and optionally ``study.json``. :func:`load_study` reads and checks them;
:func:`pass_rates`, :func:`worst_runs`, :func:`main_effects` and :func:`heat_map` are the
numbers the report shows. Only runs with ``status == "ok"`` enter the statistics.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sbhm.errors import InputError
from sbhm.report.folder import FolderFile
from sbhm.report.record import file_sha256

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

RESULTS = "results.parquet"
#: the fields of a peak column ``<section|element>.<field>`` (as peaks.json, plus deflections)
PEAK_FIELDS = frozenset({
    "initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s",
    "max_compression_m", "max_extension_m",
})
#: key peak column -> the criterion whose limit applies to it
KEY_LIMITS = {"lumbar.max_compression_N": "lumbar_compression", "cervical.max_compression_N": "neck_compression",
              "cervical.max_tension_N": "neck_tension"}
#: an axis with more distinct values than this is binned into quantiles for the statistics
MAX_LEVELS = 12


@dataclass(frozen=True, eq=False)
class StudyFolder:
    """The contents of a study folder: results, the study file's text, the optional record."""

    path: Path
    results: "pd.DataFrame" = field(repr=False)
    study_toml: str | None
    record: dict[str, Any] | None
    files: tuple[FolderFile, ...]
    axes: tuple[str, ...]
    peaks: tuple[str, ...]
    criteria: tuple[str, ...]

    @property
    def ok(self) -> "pd.DataFrame":
        """The runs that finished (``status == "ok"``)."""
        return self.results[self.results["status"] == "ok"]

    @property
    def name(self) -> str:
        """The study's name: study.json, else ``[study] name`` of study.toml, else the folder's."""
        if self.record and self.record.get("name"):
            return str(self.record["name"])
        if self.study_toml:
            import tomllib

            try:
                name = tomllib.loads(self.study_toml).get("study", {}).get("name")
            except tomllib.TOMLDecodeError:
                name = None
            if name:
                return str(name)
        return self.path.name


def is_study_folder(path: Path) -> bool:
    """Whether ``path`` holds a study's ``results.parquet``."""
    return (path / RESULTS).is_file()


def _classify(columns: list[str]) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    criteria = sorted({c.split(".")[1] for c in columns if c.startswith("criteria.") and c.count(".") >= 2})
    peaks = [c for c in columns if "." in c and not c.startswith("criteria.") and c.rsplit(".", 1)[1] in PEAK_FIELDS]
    axes = [c for c in columns if c not in ("run", "status") and not c.startswith("criteria.") and c not in peaks]
    ordered = [c for c in columns if c.startswith("criteria.") and c.endswith(".value")]
    criteria = [c.split(".")[1] for c in ordered] + [c for c in criteria if f"criteria.{c}.value" not in columns]
    return tuple(axes), tuple(peaks), tuple(criteria)


def load_study(path: str | Path) -> StudyFolder:
    """Read a study folder; a bad or missing file raises :class:`InputError` naming it."""
    import pandas as pd

    folder = Path(path)
    if not is_study_folder(folder):
        raise InputError(f"study folder {folder} has no {RESULTS} (sbhm study run writes it)")
    try:
        results = pd.read_parquet(folder / RESULTS)
    except (ValueError, OSError) as exc:
        raise InputError(f"{RESULTS}: {folder / RESULTS} cannot be read ({exc})") from None
    columns = [str(c) for c in results.columns]
    for needed in ("run", "status"):
        if needed not in columns:
            raise InputError(f"{RESULTS}: the column {needed!r} is missing (one row per run: run, axes, peaks, criteria, status)")
    if results["run"].duplicated().any():
        raise InputError(f"{RESULTS}: run ids must be unique; {int(results['run'][results['run'].duplicated()].iloc[0])} repeats")
    axes, peaks, criteria = _classify(columns)
    for name in criteria:
        for part in ("value", "passed", "limit"):
            if f"criteria.{name}.{part}" not in columns:
                raise InputError(f"{RESULTS}: criterion {name} needs the column criteria.{name}.{part}")
    if not peaks:
        raise InputError(f"{RESULTS}: no peak column <section>.<field> (e.g. lumbar.max_compression_N)")
    toml = (folder / "study.toml").read_text(encoding="utf-8") if (folder / "study.toml").is_file() else None
    record = None
    if (folder / "study.json").is_file():
        try:
            record = json.loads((folder / "study.json").read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InputError(f"study.json: {folder / 'study.json'} is not valid JSON ({exc})") from None
        if not isinstance(record, dict) or record.get("kind") != "study":
            raise InputError('study.json must be a study record ({"kind": "study", ...})')
    files = tuple(FolderFile(p.name, p.stat().st_size, file_sha256(p)) for p in sorted(folder.iterdir())
                  if p.is_file() and p.name != "report.html" and not p.name.startswith("."))
    return StudyFolder(folder, results, toml, record, files, axes, peaks, criteria)


# --------------------------------------------------------------------------- statistics


def default_key(study: StudyFolder) -> str:
    """The key peak of a study's report: lumbar compression when present, else the first
    maximum compression, else the first peak column."""
    if "lumbar.max_compression_N" in study.peaks:
        return "lumbar.max_compression_N"
    return next((p for p in study.peaks if p.endswith(".max_compression_N")), study.peaks[0])


def check_key(study: StudyFolder, key: str) -> str:
    if key not in study.peaks:
        raise InputError(f"key must be one of the study's peak columns ({', '.join(study.peaks)}), got {key!r}")
    return key


def pass_rates(study: StudyFolder, by: str | None = "occupant") -> list[dict[str, Any]]:
    """Per criterion (and ``"all"``: every criterion at once): runs, passed, rate, overall and
    per level of the axis ``by`` when the study has it.

    ``[{"criterion", "runs", "passed", "rate", "groups": [{"level", "runs", "passed", "rate"}]}]``
    """
    ok = study.ok
    rows = []
    names = list(study.criteria) + (["all"] if study.criteria else [])
    for name in names:
        if name == "all":
            passed = np.logical_and.reduce([ok[f"criteria.{c}.passed"].astype(bool).to_numpy() for c in study.criteria])
        else:
            passed = ok[f"criteria.{name}.passed"].astype(bool).to_numpy()
        groups = []
        if by is not None and by in study.axes:
            for level in ok[by].unique():  # in the study's order
                mask = (ok[by] == level).to_numpy()
                groups.append(_rate(level, mask.sum(), passed[mask].sum()))
        rows.append({"criterion": name, **_rate(None, len(passed), passed.sum()), "groups": groups})
    return rows


def _rate(level: Any, runs: int, passed: int) -> dict[str, Any]:
    runs, passed = int(runs), int(passed)
    return {"level": level, "runs": runs, "passed": passed, "rate": passed / runs if runs else math.nan}


def worst_runs(study: StudyFolder, key: str, n: int = 10) -> list[dict[str, Any]]:
    """The ``n`` finished runs with the highest ``key``: run id, axis values, key, failed criteria."""
    check_key(study, key)
    ok = study.ok.sort_values(key, ascending=False, kind="stable").head(n)
    out = []
    for _, row in ok.iterrows():
        failed = [c for c in study.criteria if not bool(row[f"criteria.{c}.passed"])]
        out.append({"run": int(row["run"]), "axes": {a: _plain(row[a]) for a in study.axes}, "key": float(row[key]), "failed": failed})
    return out


def _plain(x: Any) -> Any:
    return x.item() if isinstance(x, np.generic) else x


def levels(values: "pd.Series", bins: int = 5) -> "pd.Series":
    """The levels of an axis for the statistics: its values when it has at most
    :data:`MAX_LEVELS` distinct ones (or is not numeric), else ``bins`` quantile bins
    labelled by their ranges (a sampled, continuous axis)."""
    import pandas as pd

    if values.nunique() <= MAX_LEVELS or not pd.api.types.is_numeric_dtype(values):
        return values
    binned = pd.qcut(values, q=bins, duplicates="drop")
    return binned.map(lambda iv: f"{iv.left:.4g}–{iv.right:.4g}").astype(str)


def main_effects(study: StudyFolder, key: str, bins: int = 5) -> list[dict[str, Any]]:
    """The main effect of each axis on ``key``: the mean of ``key`` at each level of the
    axis (over every other axis), its lowest and highest level means and their difference
    ``effect``; sorted by ``effect``, largest first (the tornado). On a full grid with
    ``key = f(a) + g(b)`` the effect of ``a`` is ``max f - min f`` exactly (tested)."""
    check_key(study, key)
    ok = study.ok
    out = []
    for axis in study.axes:
        lv = levels(ok[axis], bins)
        means = ok[key].groupby(lv, sort=True, observed=True).mean()
        if len(means) < 2:
            continue
        lo, hi = means.idxmin(), means.idxmax()
        out.append({"axis": axis, "low_level": _plain(lo), "low": float(means[lo]), "high_level": _plain(hi),
                    "high": float(means[hi]), "effect": float(means[hi] - means[lo]), "levels": len(means)})
    return sorted(out, key=lambda e: -e["effect"])


def heat_map(study: StudyFolder, key: str, x: str, y: str, bins: int = 5) -> "pd.DataFrame":
    """Mean of ``key`` over the other axes, rows the levels of ``y``, columns those of ``x``."""
    check_key(study, key)
    for axis in (x, y):
        if axis not in study.axes:
            raise InputError(f"heat-map axis must be one of the study's axes ({', '.join(study.axes)}), got {axis!r}")
    if x == y:
        raise InputError(f"the heat map needs two different axes, got {x!r} twice")
    ok = study.ok
    frame = ok[[key]].assign(_x=levels(ok[x], bins), _y=levels(ok[y], bins))
    return frame.pivot_table(index="_y", columns="_x", values=key, aggfunc="mean", observed=True).rename_axis(index=y, columns=x)


def key_limit(study: StudyFolder, key: str) -> float | None:
    """The limit that applies to ``key`` (e.g. lumbar compression for ``lumbar.max_compression_N``), if recorded."""
    name = KEY_LIMITS.get(key)
    col = f"criteria.{name}.limit"
    if name is None or col not in study.results.columns:
        return None
    limits = study.ok[col].dropna().unique()
    return float(limits[0]) if len(limits) == 1 else None
