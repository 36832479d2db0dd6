"""Reports: one self-contained HTML page per run (docs/report.md).

* :func:`run_record` — what was run, as the dict ``simulate --out`` writes to ``run.json``.
* :func:`render_run` / :func:`render_report` — the HTML report of a folder.
* :func:`load_run` — a run folder read back (time series, peaks, criteria, record).

The command ``sbhm report DIR`` is :mod:`sbhm.report.commands`. The names load on first
use (PEP 562), so that the command line starts without numpy, pandas or Jinja2.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - what the lazy names are, for type checkers
    from sbhm.report.folder import RunFolder, load_run
    from sbhm.report.record import file_sha256, run_record, run_title
    from sbhm.report.render import render_report, render_run

_LAZY = {
    "RunFolder": "sbhm.report.folder",
    "load_run": "sbhm.report.folder",
    "file_sha256": "sbhm.report.record",
    "run_record": "sbhm.report.record",
    "run_title": "sbhm.report.record",
    "render_report": "sbhm.report.render",
    "render_run": "sbhm.report.render",
}


def __getattr__(name: str) -> Any:
    """Load the names of :data:`_LAZY` on first use."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sbhm.report' has no attribute {name!r}")


__all__ = ["RunFolder", "file_sha256", "load_run", "render_report", "render_run", "run_record", "run_title"]
