"""Rendering reports: Jinja2 templates filled from a folder, written as one HTML file.

The structure and wording of a report live in the templates (``sbhm/report/templates``,
editable; a folder given as ``templates`` overrides any of them by name); this module
only gathers the numbers (:func:`run_context`), formats them (:data:`FILTERS`) and
writes the page atomically. A report kind is a template plus a context function:
``run.html.j2`` with :func:`run_context`, ``study.html.j2`` with :func:`study_context`
(docs/report.md says what a study folder provides).
"""

from __future__ import annotations

import math
import os
import tempfile
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping

from sbhm.errors import InputError
from sbhm.report import record as rec
from sbhm.report.figures import Format, run_figures
from sbhm.report.folder import REPORT_NAME, RunFolder, is_run_folder, load_run

if TYPE_CHECKING:  # pragma: no cover
    import jinja2

    from sbhm.report.study import StudyFolder

#: relative tolerance of the check that criteria.json matches the criteria recomputed from
#: the time series (CSV keeps 9 significant digits; the criteria move by ~1e-8 then)
RECOMPUTE_RTOL = 1e-5


# --------------------------------------------------------------------------- formatting


def fmt_number(x: Any, sig: int = 4) -> str:
    """A number for a table: ``sig`` significant digits (trailing zeros dropped), fixed
    notation from 1e-3 to 1e9 with narrow spaces between thousands (``42 719``), else
    ``1.2e-05``; integers in full (``50 000``); ``None`` -> ``–``."""
    if x is None:
        return "–"
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return str(x)
    v = float(x)
    if not math.isfinite(v):
        return str(v)
    if isinstance(x, int) or (v.is_integer() and abs(v) < 1e9 and abs(v) >= 10 ** (sig - 1)):
        return f"{int(v):,}".replace(",", "\u202f")
    if v == 0.0:
        return "0"
    a = abs(v)
    if not 1e-3 <= a < 1e9:
        mantissa, exponent = f"{v:.{sig - 1}e}".split("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{exponent}"
    decimals = max(0, sig - 1 - math.floor(math.log10(a)))
    text = f"{round(v, decimals):,.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return text.replace(",", "\u202f")


def fmt_kN(x: Any) -> str:
    """Newtons shown in kN: ``42719.0`` -> ``42.72``."""
    return "–" if x is None else fmt_number(float(x) / 1e3)


def fmt_ms(t: Any) -> str:
    """Seconds shown in ms with two decimals."""
    return "–" if t is None else f"{float(t) * 1e3:.2f}"


def fmt_margin(m: Any) -> str:
    """A margin (fraction of the limit) as a signed percentage: ``-1.142`` -> ``-114.2 %``."""
    return "–" if m is None else f"{float(m) * 100:+.1f} %"


def fmt_unit(u: Any) -> str:
    """A unit for a table; dimensionless (``""``) as ``–``."""
    return str(u) if u else "–"


def breakable(name: Any) -> str:
    """A column name that may wrap after its dots and underscores (``<wbr>``), escaped."""
    from markupsafe import Markup, escape

    return Markup(str(escape(str(name))).replace(".", ".<wbr>").replace("_", "_<wbr>"))


FILTERS: dict[str, Callable[..., str]] = {
    "wbr": breakable,
    "num": fmt_number,
    "kN": fmt_kN,
    "ms": fmt_ms,
    "margin": fmt_margin,
    "unit": fmt_unit,
    "seat_text": rec.describe_seat,
    "roof_text": rec.describe_roof,
    "belt_text": rec.describe_belt,
    "occupant_text": rec.describe_occupant,
}


def environment(templates: str | Path | None = None) -> "jinja2.Environment":
    """The Jinja2 environment: the package's templates, overridden by name by ``templates``
    (a folder) when given; HTML autoescaping on; an undefined name is an error."""
    import jinja2

    loaders: list[jinja2.BaseLoader] = []
    if templates is not None:
        folder = Path(templates)
        if not folder.is_dir():
            raise InputError(f"templates must be a folder of .html.j2 files, got {folder}")
        loaders.append(jinja2.FileSystemLoader(str(folder)))
    loaders.append(jinja2.PackageLoader("sbhm.report", "templates"))
    env = jinja2.Environment(
        loader=jinja2.ChoiceLoader(loaders),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters.update(FILTERS)
    return env


def write_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file beside it: either the whole page
    is there afterwards or nothing (an earlier file stays untouched)."""
    path = Path(path)
    parent = path.absolute().parent
    if not parent.is_dir():
        raise InputError(f"out: the folder {parent} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# --------------------------------------------------------------------------- run report


def _recompute_warnings(run: RunFolder, assessment: Any) -> list[str]:
    out = []
    recorded = run.criteria or {}
    for name, c in assessment.criteria.items():
        r = recorded.get(name)
        if r is None:
            out.append(f"criteria.json lacks {name}, which the time series gives ({c.value:.4g}); the table shows the recorded criteria.")
        elif not math.isclose(float(r["value"]), c.value, rel_tol=RECOMPUTE_RTOL, abs_tol=1e-9 * max(1.0, c.limit)):
            out.append(f"criteria.json gives {name} = {float(r['value']):.6g}, the time series {c.value:.6g}: "
                       "the files may not belong to the same run.")
    return out


def run_context(run: RunFolder, *, dpi: float = 150.0, fmt: Format = "png", generated: str | None = None) -> dict[str, Any]:
    """Everything ``run.html.j2`` shows, from a loaded run folder."""
    import sbhm

    warnings: list[str] = []
    record = run.record
    if record is None:
        warnings.append("The folder has no run.json (written by simulate --out since sbhm 0.1): "
                        "what was run is known only from peaks.json.")
    else:
        warnings += [str(w) for w in record.get("warnings", [])]
    title = rec.run_title(record) if record else f"{run.peaks['model']} · excitation not recorded"
    assessment = None
    if run.criteria is not None:
        try:
            assessment = run.assessment()
        except InputError as exc:
            warnings.append(f"The assessment figure could not be drawn: {exc}")
        else:
            warnings += _recompute_warnings(run, assessment)
    criteria = [{"name": name, **c} for name, c in (run.criteria or {}).items()]
    return {
        "kind": "run",
        "title": title,
        "folder": run.path.name or str(run.path),
        "record": record,
        "model_name": str(run.peaks["model"]),
        "solver": run.peaks["solver"],
        "sections": list(run.peaks["sections"].items()),
        "elements": list(run.peaks["elements"].items()),
        "criteria": criteria,
        "assessed": run.criteria is not None,
        "failed": [c for c in criteria if not c["passed"]],
        "warnings": warnings,
        "figures": run_figures(run, title=title, dpi=dpi, fmt=fmt, assessment=assessment),
        "files": run.files,
        "series_file": run.series_file,
        "sbhm_version": sbhm.__version__,
        "generated": generated or datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


def render_template(name: str, context: Mapping[str, Any], templates: str | Path | None = None) -> str:
    """Fill the template ``name`` with ``context``."""
    import jinja2

    try:
        return environment(templates).get_template(name).render(**context)
    except jinja2.TemplateNotFound as exc:
        raise InputError(f"template {exc.name} not found in the package or in templates={templates}") from None


def render_run(folder: str | Path, out: str | Path | None = None, *, dpi: float = 150.0, fmt: Format = "png",
               templates: str | Path | None = None, generated: str | None = None) -> Path:
    """Write the HTML report of a run folder (default ``FOLDER/report.html``); returns its path."""
    run = load_run(folder)
    target = Path(out) if out is not None else run.path / REPORT_NAME
    html = render_template("run.html.j2", run_context(run, dpi=dpi, fmt=fmt, generated=generated), templates)
    return write_atomic(target, html)


# --------------------------------------------------------------------------- study report


def _axis_values(values: Any) -> str:
    import pandas as pd

    distinct = values.dropna().unique()
    if pd.api.types.is_numeric_dtype(values) and len(distinct) > 6:
        return f"{fmt_number(float(values.min()))} to {fmt_number(float(values.max()))} ({len(distinct)} values)"
    ordered = sorted(distinct) if pd.api.types.is_numeric_dtype(values) else list(distinct)  # as the study lists them
    return ", ".join(fmt_number(_plain_value(v)) for v in ordered) if len(distinct) else "–"


def _plain_value(v: Any) -> Any:
    return v.item() if hasattr(v, "item") else v


def study_context(study: "StudyFolder", *, key: str | None = None, heatmap: tuple[str, str] | None = None, worst: int = 10,
                  dpi: float = 150.0, fmt: Format = "png", generated: str | None = None) -> dict[str, Any]:
    """Everything ``study.html.j2`` shows, from a loaded study folder: pass rates, worst runs,
    main effects on the key peak (default :func:`~sbhm.report.study.default_key`) and its heat
    map over ``heatmap`` (default: the two axes of largest effect)."""
    import sbhm
    from sbhm.report.figures import ReportFigure, figure_uri
    from sbhm.report.study import check_key, default_key, heat_map, key_limit, main_effects, pass_rates, worst_runs
    from sbhm.report.study_figures import key_scale, plot_heat_map, plot_tornado

    key = check_key(study, key or default_key(study))
    ok = study.ok
    results = study.results
    effects = main_effects(study, key) if len(ok) else []
    pair = heatmap or ((effects[1]["axis"], effects[0]["axis"]) if len(effects) >= 2 else None)
    limit = key_limit(study, key)
    figures: list[ReportFigure] = []
    if effects:
        uri, w, h = figure_uri(plot_tornado(effects, key, float(ok[key].mean()), title=f"{study.name}: main effects on {key}", dpi=dpi), fmt)
        figures.append(ReportFigure("fig-tornado", f"Main effects on {key}: the mean at each axis' lowest and highest level "
                                    "(over all other axes); largest effect on top.", f"Tornado chart of the main effects on {key}",
                                    uri, w, h))
    if pair is not None:
        table = heat_map(study, key, pair[0], pair[1])
        uri, w, h = figure_uri(plot_heat_map(table, key, limit=limit, title=f"{study.name}: mean {key}", dpi=dpi), fmt)
        figures.append(ReportFigure("fig-heatmap", f"Mean {key} over {pair[1]} (rows) and {pair[0]} (columns), averaged over the "
                                    "other axes" + ("; outlined cells exceed the limit." if limit is not None else "."),
                                    f"Heat map of {key}", uri, w, h))
    failing = 0
    if study.criteria and len(ok):
        import numpy as np

        every = np.logical_and.reduce([ok[f"criteria.{c}.passed"].astype(bool).to_numpy() for c in study.criteria])
        failing = int((~every).sum())
    warnings = []
    unfinished = results[results["status"] != "ok"]
    if len(unfinished):
        counts = unfinished["status"].value_counts()
        warnings.append(f"{len(unfinished)} of {len(results)} runs gave no numbers ("
                        + ", ".join(f"{int(n)} {s}" for s, n in counts.items()) + "); they are left out of every statistic.")
    if study.study_toml is None:
        warnings.append("The folder has no study.toml: the axes are read from the columns of results.parquet.")
    scale, unit = key_scale(key)
    return {
        "kind": "study",
        "name": study.name,
        "record": study.record,
        "study_toml": study.study_toml,
        "runs": len(results),
        "finished": len(ok),
        "failing": failing,
        "assessed": bool(study.criteria),
        "criteria": list(study.criteria),
        "axes": [{"name": a, "levels": int(results[a].nunique()), "summary": _axis_values(results[a])} for a in study.axes],
        "key": key,
        "key_scale": scale,
        "key_unit": unit,
        "key_limit": limit,
        "pass_rates": pass_rates(study),
        "by": "occupant" if "occupant" in study.axes else None,
        "worst": worst_runs(study, key, worst),
        "effects": effects,
        "figures": figures,
        "warnings": warnings,
        "files": study.files,
        "sbhm_version": sbhm.__version__,
        "generated": generated or datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


def render_study(folder: str | Path, out: str | Path | None = None, *, key: str | None = None, heatmap: tuple[str, str] | None = None,
                 dpi: float = 150.0, fmt: Format = "png", templates: str | Path | None = None, generated: str | None = None) -> Path:
    """Write the HTML report of a study folder (default ``FOLDER/report.html``); returns its path."""
    from sbhm.report.study import load_study

    study = load_study(folder)
    target = Path(out) if out is not None else study.path / REPORT_NAME
    context = study_context(study, key=key, heatmap=heatmap, dpi=dpi, fmt=fmt, generated=generated)
    return write_atomic(target, render_template("study.html.j2", context, templates))


def render_optimisation(folder: str | Path, out: str | Path | None = None, *, templates: str | Path | None = None,
                        generated: str | None = None) -> Path:
    """Write the HTML report of an optimisation folder (default ``FOLDER/report.html``); its
    figures are the folder's own PNG files (``sbhm.report.optimisation``)."""
    from sbhm.report.optimisation import load_optimisation, optimisation_context

    opt = load_optimisation(folder)
    target = Path(out) if out is not None else opt.path / "report.html"
    return write_atomic(target, render_template("optimisation.html.j2", optimisation_context(opt, generated=generated), templates))


def render_report(folder: str | Path, out: str | Path | None = None, *, dpi: float = 150.0, fmt: Format = "png",
                  templates: str | Path | None = None) -> Path:
    """The report of any folder sbhm writes: a run folder (``simulate --out``), a study
    folder (``results.parquet``) or an optimisation folder (``sbhm optimise``)."""
    from sbhm.report.optimisation import is_optimisation_folder
    from sbhm.report.study import is_study_folder

    path = Path(folder)
    if not path.is_dir():
        raise InputError(f"DIR must be a folder written by sbhm simulate --out or sbhm study run, got {path}")
    if is_optimisation_folder(path):
        return render_optimisation(path, out, templates=templates)
    if is_study_folder(path):
        return render_study(path, out, dpi=dpi, fmt=fmt, templates=templates)
    if is_run_folder(path):
        return render_run(path, out, dpi=dpi, fmt=fmt, templates=templates)
    raise InputError(f"DIR {path} is neither a run folder (peaks.json and timeseries.csv or .parquet, as simulate --out writes) "
                     "nor a study folder (results.parquet)")
