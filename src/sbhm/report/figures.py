"""The figures of a report, inline: matplotlib figures as PNG or SVG ``data:`` URIs.

A report makes no request to anything outside its own file, so every figure travels
inside the HTML as a ``data:image/png;base64,...`` (or ``image/svg+xml``) URI, with its
pixel size so that the page keeps its layout while it loads (docs/report.md).
"""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from sbhm.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from sbhm.assessment import Assessment
    from sbhm.report.folder import RunFolder

Format = Literal["png", "svg"]


@dataclass(frozen=True)
class ReportFigure:
    """One inline figure: ``key`` (an HTML id), caption and alt text, the data URI and
    its size in pixels; ``more`` figures sit behind a click (a ``<details>`` element)."""

    key: str
    caption: str
    alt: str
    uri: str
    width: int
    height: int
    more: bool = False


def figure_uri(fig: "Figure", fmt: Format = "png") -> tuple[str, int, int]:
    """``(data URI, width px, height px)`` of ``fig`` at its own dpi; the figure is closed."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if fmt not in ("png", "svg"):
        raise InputError(f"figure format must be png or svg, got {fmt!r}")
    FigureCanvasAgg(fig)  # Agg whatever the session's default backend is
    buf = io.BytesIO()
    metadata: dict[str, Any] = {"Software": None} if fmt == "png" else {"Date": None}
    fig.savefig(buf, format=fmt, dpi=fig.dpi, metadata=metadata)
    width, height = (int(round(x)) for x in fig.get_size_inches() * fig.dpi)
    mime = "image/png" if fmt == "png" else "image/svg+xml"
    return f"data:{mime};base64,{base64.b64encode(buf.getvalue()).decode('ascii')}", width, height


def _item(key: str, fig: "Figure", caption: str, alt: str, fmt: Format, more: bool = False) -> ReportFigure:
    uri, w, h = figure_uri(fig, fmt)
    return ReportFigure(key, caption, alt, uri, w, h, more)


def _assessment_window(assessment: "Assessment") -> tuple[float, float] | None:
    from sbhm.plotting import event_window

    channels = list(assessment.channels.values())
    if not channels:
        return None
    keep = [c.time_s for c in assessment.criteria.values() if c.time_s is not None]
    if assessment.hic15 is not None:
        keep += [assessment.hic15.t1, assessment.hic15.t2]
    return event_window(channels[0].time, [c.filtered for c in channels], keep=keep)


def run_figures(run: "RunFolder", *, title: str, dpi: float = 150.0, fmt: Format = "png",
                assessment: "Assessment | None" = None) -> list[ReportFigure]:
    """The figures of a run report: the event (cropped), the full window when the event is
    cropped, and the assessment when the folder has criteria (``assessment`` recomputed
    by the caller from the time series)."""
    from sbhm.plotting import plot_assessment, plot_run

    result = run.result()
    criteria = run.criteria_objects()
    figures = []
    fig = plot_run(result, criteria=criteria, title=title, window="event", dpi=dpi)
    t0, t1 = fig.axes[-1].get_xlim()
    full = (result.time[0] * 1e3, result.time[-1] * 1e3)
    cropped = (t0, t1) != full
    span = f"{t0:.0f}–{t1:.0f} ms of {full[0]:g}–{full[1]:g} ms" if cropped else f"the whole window, {full[0]:g}–{full[1]:g} ms"
    figures.append(_item(
        "fig-event", fig,
        f"Base motion and section forces, {span}: compression positive; dashed lines are the limits of the "
        "criteria that apply (green: within, red: exceeded); markers give the peaks taken at every solver step.",
        "Base acceleration and velocity above the section force histories, with limit lines and peak values",
        fmt,
    ))
    if cropped:
        full_fig = plot_run(result, criteria=criteria, title=title, window="full", dpi=dpi)
        figures.append(_item(
            "fig-full", full_fig, f"The same over the whole window, {full[0]:g}–{full[1]:g} ms.",
            "Base motion and section forces over the whole simulated window", fmt, more=True,
        ))
    if assessment is not None:
        window = _assessment_window(assessment)
        if window is not None and window == (result.time[0], result.time[-1]):
            window = None
        afig = plot_assessment(assessment, window=window, title=title, dpi=dpi)
        figures.append(_item(
            "fig-assessment", afig,
            "Assessment: each channel filtered (blue, its SAE J211 channel class) over the raw trace (grey band); "
            "the DRI model response with its limit; the HIC15 window on the head acceleration.",
            "Filtered and raw assessment channels, DRI response and HIC15 window",
            fmt,
        ))
    return figures
