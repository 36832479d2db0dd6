"""Figures. Every function returns the matplotlib Figure; none calls ``show()``.

* :func:`plot_run` — the run figure of a report (docs/report.md): base acceleration and
  velocity in a panel above the section forces, the event cropped to where the forces act
  (:func:`event_window`), the limit lines of the criteria that apply to each section and
  the peaks marked with their values.
* :func:`plot_sections` — the plain section-force history (``Result.plot()``).
* :func:`plot_assessment` — the assessment: each filtered channel drawn over its raw trace,
  the DRI response with its limit, the HIC15 window on the head acceleration.
* :func:`plot_characteristics`, :func:`plot_responses` — element laws and frequency responses.

Forces are compression positive (docs/physics.md §1); figures show them in kN, times in ms
from the start of the window, accelerations in g (9.80665 m/s^2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, Mapping, Sequence

import numpy as np

from sbhm.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from sbhm.criteria import Criterion
    from sbhm.model import Model
    from sbhm.result import Result

#: criteria drawn as limit lines on a section-force panel: criterion -> (the section's
#: role in :class:`sbhm.Roles`, sign of the limit: +1 compression, -1 tension)
SECTION_LIMITS: dict[str, tuple[str, int]] = {
    "lumbar_compression": ("lumbar", +1),
    "neck_compression": ("neck", +1),
    "neck_tension": ("neck", -1),
}
#: the same for the assessed channels of :class:`sbhm.assessment.Assessment`
CHANNEL_LIMITS: dict[str, tuple[str, int]] = {
    "lumbar_compression": ("lumbar_force", +1),
    "neck_compression": ("neck_force", +1),
    "neck_tension": ("neck_force", -1),
}
#: sections :func:`plot_run` shows by default, in this order, when the model has them:
#: the lumbar and neck sections by their roles, then the head-to-roof contact
DEFAULT_ROLES: tuple[str, ...] = ("lumbar", "neck")


def default_sections(result: "Result") -> tuple[str, ...]:
    """The lumbar and neck sections (by the model's roles) and ``head_roof`` where the
    model has them, else every section."""
    named = [getattr(result.roles, role) for role in DEFAULT_ROLES]
    preferred = tuple(s for s in [*named, "head_roof"] if s is not None and s in result.section_names)
    return preferred or result.section_names

_G = 9.80665  # standard gravity [m/s^2], as sbhm.model.GRAVITY (not imported: keeps this module light)
#: line styles of the assessment figure: the raw trace as a wide grey band under the filtered line
RAW_STYLE: dict[str, Any] = {"color": "0.62", "lw": 2.6, "alpha": 0.75, "zorder": 1, "solid_capstyle": "butt"}
FILTERED_STYLE: dict[str, Any] = {"color": "C0", "lw": 1.0, "zorder": 3}


def _figure(rows: int, height: float, dpi: float = 100.0, ratios: Sequence[float] | None = None,
            sharex: bool = False) -> tuple["Figure", list["Axes"]]:
    from matplotlib.figure import Figure

    if not (np.isfinite(dpi) and 10.0 <= dpi <= 1200.0):
        raise InputError(f"dpi must be from 10 to 1200, got {dpi:g}")
    total = height * (sum(ratios) if ratios is not None else rows)
    fig = Figure(figsize=(7.5, total), layout="constrained", dpi=dpi)
    grid = fig.add_gridspec(rows, 1, height_ratios=list(ratios) if ratios is not None else None)
    axes: list[Axes] = []
    for i in range(rows):
        share = axes[0] if (sharex and axes) else None
        axes.append(fig.add_subplot(grid[i, 0], sharex=share))
    return fig, axes


# --------------------------------------------------------------------------- event window


def event_window(
    time: np.ndarray,
    signals: Sequence[np.ndarray],
    *,
    keep: Sequence[float] = (),
    onset: float = 0.01,
    fraction: float = 0.99,
    pad: float = 0.05,
    full_above: float = 0.9,
) -> tuple[float, float]:
    """The time span [s] in which the forces act: where a report crops its plots.

    Each signal ``f_k`` is measured from its initial value and scaled by its largest such
    deviation, ``d_k(t) = (f_k(t) - f_k(t_0)) / max|f_k - f_k(t_0)|``. The window opens at
    the first sample where any ``|d_k|`` reaches ``onset`` and closes when the integral
    (trapezoids) of the activity ``a(t) = sum_k d_k(t)^2`` reaches ``fraction`` of its total.
    It is widened to include every time in ``keep`` (e.g. the marked peaks), padded by
    ``pad`` times its width on each side (at least two samples) and clipped to the record.
    When it would cover more than ``full_above`` of the record, or nothing moves, the whole
    record ``(time[0], time[-1])`` is returned.

    For one Gaussian pulse ``exp(-(t - c)^2 / (2 sigma^2))`` the window opens at
    ``c - sigma sqrt(2 ln(1/onset))`` (``c - 3.0349 sigma`` for 1 %) and, the squared pulse
    being a Gaussian of width ``sigma/sqrt(2)``, closes at ``c + 2.3263 sigma/sqrt(2) =
    c + 1.6450 sigma`` for 99 %, before padding (tested).
    """
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError("time must be a finite, strictly increasing array of at least 2 samples [s]")
    if not 0.0 < fraction <= 1.0:
        raise InputError(f"fraction must be in (0, 1], got {fraction:g}")
    if not 0.0 < onset < 1.0:
        raise InputError(f"onset must be in (0, 1), got {onset:g}")
    if not pad >= 0.0:
        raise InputError(f"pad must be >= 0, got {pad:g}")
    full = (float(t[0]), float(t[-1]))
    activity = np.zeros_like(t)
    deviation = np.zeros_like(t)
    for f in signals:
        x = np.asarray(f, dtype=float)
        if x.shape != t.shape:
            raise InputError(f"each signal must have one value per time sample ({t.size}), got shape {x.shape}")
        dev = x - x[0]
        scale = float(np.max(np.abs(dev)))
        if np.isfinite(scale) and scale > 0.0:
            activity += (dev / scale) ** 2
            deviation = np.maximum(deviation, np.abs(dev) / scale)
    area = np.concatenate(([0.0], np.cumsum(0.5 * (activity[1:] + activity[:-1]) * np.diff(t))))
    total = area[-1]
    if not (np.isfinite(total) and total > 0.0):
        return full
    t0 = float(t[int(np.argmax(deviation >= onset))])
    t1 = _crossing(t, area, fraction * total)
    kept = [float(k) for k in keep if np.isfinite(k)]
    if kept:
        t0, t1 = min(t0, *kept), max(t1, *kept)
    step = float(np.median(np.diff(t)))
    margin = max(pad * (t1 - t0), 2.0 * step)
    t0, t1 = max(full[0], t0 - margin), min(full[1], t1 + margin)
    if t1 - t0 > full_above * (full[1] - full[0]):
        return full
    return (t0, t1)


def _crossing(t: np.ndarray, area: np.ndarray, level: float) -> float:
    k = int(np.searchsorted(area, level, side="left"))
    if k <= 0:
        return float(t[0])
    if k >= t.size:
        return float(t[-1])
    a0, a1 = area[k - 1], area[k]
    w = 0.0 if a1 == a0 else (level - a0) / (a1 - a0)
    return float(t[k - 1] + w * (t[k] - t[k - 1]))


# --------------------------------------------------------------------------- run figure


def _limit_label(c: "Criterion", sign: int) -> str:
    verdict = "pass" if c.passed else "FAIL"
    return f"{c.name} limit {sign * c.limit / 1e3:+.3g} kN ({verdict})"


def _mark(ax: "Axes", t_ms: float, value_kN: float, text: str, below: bool, window_ms: tuple[float, float]) -> None:
    """A peak marker with its value; the label turns left in the right part of the window."""
    ax.plot([t_ms], [value_kN], marker="v" if not below else "^", ms=6, color="black", zorder=5, ls="none")
    right = (t_ms - window_ms[0]) > 0.6 * (window_ms[1] - window_ms[0])
    ax.annotate(text, (t_ms, value_kN), xytext=(-6 if right else 6, -12 if below else 4), textcoords="offset points",
                ha="right" if right else "left", fontsize=7, zorder=6,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})


def _legend_above(ax: "Axes", handles: list[Any] | None = None) -> None:
    """The panel's legend in one row above it, clear of the data and the peak labels."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    else:
        labels = [str(h.get_label()) for h in handles]
    ax.legend(handles, labels, fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=len(handles),
              frameon=False, borderaxespad=0.1, handlelength=1.8, columnspacing=1.2)


def _title(fig: "Figure", text: str) -> None:
    """A figure title wrapped to the figure's width (about 110 characters a line at 8 pt)."""
    import textwrap

    fig.suptitle("\n".join(textwrap.wrap(text, 110)) or " ", fontsize=8)


def plot_run(
    result: "Result",
    *,
    sections: Sequence[str] | None = None,
    criteria: Mapping[str, "Criterion"] | None = None,
    title: str | None = None,
    window: Literal["event", "full"] | tuple[float, float] = "event",
    base: bool = True,
    dpi: float = 100.0,
) -> "Figure":
    """The run figure of a report: base motion above the section forces [kN] against time [ms].

    Parameters
    ----------
    result : Result
        A run with its stored time series (``output_dt`` not ``None``).
    sections : names, optional
        Section panels; default :func:`default_sections`.
    criteria : {name: Criterion}, optional
        Assessed criteria (``Assessment.criteria``): those of :data:`SECTION_LIMITS` whose
        section is shown are drawn as dashed limit lines, labelled with pass/FAIL.
    title : str, optional
        Figure title (a report names model, occupant, seat, roof and excitation); default
        ``"<model> · <excitation>"``.
    window : "event", "full" or (t0, t1) [s]
        ``"event"`` crops to :func:`event_window` of the shown sections (their peaks kept
        in view); ``"full"`` shows the whole window.
    base : bool
        Show the base acceleration [g] and velocity [m/s] panel above the forces.
    dpi : float
        Resolution of the figure [dots per inch], 10 to 1200.

    Every shown section has its maximum compression and (when non-zero) maximum tension
    marked with value and time; these are the peaks taken at every solver step
    (``Result.peaks()``), so a marker can sit slightly beyond the sampled line.
    """
    if result.time.size < 2:
        raise InputError("plot_run needs the stored time series: simulate with output_dt (e.g. 1e-4 s), not None")
    if sections is None:
        sections = default_sections(result)
    sections = tuple(sections)
    for s in sections:
        result.section(s)  # unknown names raise InputError naming the choices
    peaks = result.peaks("sections")
    crit = dict(criteria or {})
    if window == "event":
        keep = [peaks[s].t_max_compression_s for s in sections if peaks[s].max_compression_N > 0]
        keep += [peaks[s].t_max_tension_s for s in sections if peaks[s].max_tension_N > 0]
        t0, t1 = event_window(result.time, [result.section(s) for s in sections], keep=keep)
    elif window == "full":
        t0, t1 = float(result.time[0]), float(result.time[-1])
    elif isinstance(window, tuple) and len(window) == 2 and float(window[0]) < float(window[1]):
        t0, t1 = float(window[0]), float(window[1])
    else:
        raise InputError(f"window must be 'event', 'full' or (t0, t1) in s with t0 < t1, got {window!r}")

    rows = len(sections) + (1 if base else 0)
    ratios = ([0.8] if base else []) + [1.0] * len(sections)
    fig, axes = _figure(rows, 2.2, dpi, ratios, sharex=True)
    t_ms = result.time * 1e3
    window_ms = (t0 * 1e3, t1 * 1e3)
    if base:
        _base_panel(axes[0], result)
    for ax, name in zip(axes[1:] if base else axes, sections):
        ax.plot(t_ms, result.section(name) / 1e3, lw=1.2, color="C0", label=f"{name} force")
        ax.axhline(0.0, color="0.6", lw=0.6)
        for cname, (role, sign) in SECTION_LIMITS.items():
            c = crit.get(cname)
            if c is not None and getattr(result.roles, role) == name:
                ax.axhline(sign * c.limit / 1e3, color="C3" if not c.passed else "C2", lw=1.0, ls="--",
                           label=_limit_label(c, sign))
        pk = peaks[name]
        if pk.max_compression_N > 0:
            _mark(ax, pk.t_max_compression_s * 1e3, pk.max_compression_N / 1e3,
                  f"max compression {pk.max_compression_N / 1e3:.3g} kN at {pk.t_max_compression_s * 1e3:.1f} ms", False, window_ms)
        if pk.max_tension_N > 0:
            _mark(ax, pk.t_max_tension_s * 1e3, -pk.max_tension_N / 1e3,
                  f"max tension {pk.max_tension_N / 1e3:.3g} kN at {pk.t_max_tension_s * 1e3:.1f} ms", True, window_ms)
        ax.set_ylabel(f"{name} [kN]")
        ax.grid(alpha=0.3)
        ax.margins(y=0.15)
        if len(ax.get_legend_handles_labels()[0]) > 1:
            _legend_above(ax)
    axes[-1].set_xlim(t0 * 1e3, t1 * 1e3)
    axes[-1].set_xlabel("time [ms]" + ("" if (t0, t1) == (result.time[0], result.time[-1]) else
                                       f" (event window; the run is {result.time[0] * 1e3:g}–{result.time[-1] * 1e3:g} ms)"))
    _title(fig, title if title is not None else f"{result.model_name} · {result.excitation}")
    return fig


def _base_panel(ax: "Axes", result: "Result") -> None:
    from sbhm.model import BASE

    t_ms = result.time * 1e3
    acc = ax.plot(t_ms, result.node(BASE, "a") / _G, lw=1.1, color="C1", label="base acceleration [g]")
    ax.set_ylabel("base [g]", color="C1")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.grid(alpha=0.3)
    twin = ax.twinx()
    vel = twin.plot(t_ms, result.node(BASE, "v"), lw=1.1, color="C4", ls="-.", label="base velocity [m/s]")
    twin.set_ylabel("[m/s]", color="C4")
    _legend_above(ax, acc + vel)


def plot_sections(result: "Result", sections: tuple[str, ...] | None = None, *, dpi: float = 100.0) -> "Figure":
    """Section forces [kN] (compression positive) against time [ms], the whole window."""
    if sections is None:
        sections = tuple(s for s in default_sections(result) if s != "head_roof") or result.section_names
    fig, axes = _figure(len(sections), 2.4, dpi)
    t_ms = result.time * 1e3
    for ax, name in zip(axes, sections):
        ax.plot(t_ms, result.section(name) / 1e3, lw=1.2)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(f"{name} [kN]")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{result.model_name} · {result.excitation} · {result.solver.method}: section forces, compression +")
    axes[-1].set_xlabel("time [ms]")
    return fig


def plot_characteristics(model: "Model", deflection_range: float = 0.05) -> "Figure":
    """Force–deflection characteristics of every tabulated element of ``model``."""
    from sbhm.elements import TabulatedForce, TabulatedStiffness

    tabulated = [e for e in model.elements if isinstance(getattr(e.law, "spring", None), (TabulatedForce, TabulatedStiffness))]
    fig, axes = _figure(max(1, len(tabulated)), 2.2)
    for ax, el in zip(axes, tabulated):
        spring = el.law.spring  # type: ignore[union-attr]
        assert isinstance(spring, (TabulatedForce, TabulatedStiffness))  # the filter above
        lo = min(spring.deflection[0], -0.2 * max(spring.deflection))
        hi = max(spring.deflection[-1], 0.0)
        x = np.linspace(lo, hi, 400)
        f = np.array([el.force(d, 0.0) for d in x])
        ax.plot(x * 1e3, f / 1e3, lw=1.4, label="characteristic used")
        ax.plot(np.asarray(spring.deflection) * 1e3, [el.force(d, 0.0) / 1e3 for d in spring.deflection], "o", ms=3, label="table points")
        ax.set_ylabel(f"{el.name} [kN]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title(f"{model.name}: element force vs deflection (compression +)")
    axes[-1].set_xlabel("deflection [mm]")
    return fig


def plot_responses(responses: list, *, log: bool = False) -> "Figure":  # type: ignore[type-arg]
    """Magnitude and phase [deg] of :class:`sbhm.frequency.FrequencyResponse` objects
    against frequency [Hz], one line per response (e.g. every built-in model); ``log``
    draws the frequency axis logarithmic (for a grid from ``frequency_grid(..., log=True)``)."""
    fig, (mag, phase) = _figure(2, 2.6)
    if log:
        for ax in (mag, phase):
            ax.set_xscale("log")
    for r in responses:
        label = f"{r.model} ({r.at})"
        mag.plot(r.frequency_hz, r.magnitude, lw=1.4, label=label)
        phase.plot(r.frequency_hz, np.degrees(np.unwrap(np.radians(r.phase_deg))), lw=1.2)
    first = responses[0]
    mag.set_ylabel(f"|{first.quantity.upper()}| [{first.unit}]")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    for ax in (mag, phase):
        ax.grid(alpha=0.3)
    mag.legend(fontsize=8)
    mag.set_title(f"{first.quantity.upper()}: linearised about the static equilibrium")
    return fig


# --------------------------------------------------------------------------- assessment


def plot_assessment(
    assessment: Any,
    *,
    window: tuple[float, float] | None = None,
    title: str | None = None,
    dpi: float = 100.0,
) -> "Figure":
    """The assessment's figure (:class:`sbhm.assessment.Assessment`): the DRI compression
    history (as omega^2 x / g, with its limit), each filtered channel drawn over its raw
    trace (raw: wide grey band underneath, so both stay visible where they agree), the
    force limits of :data:`CHANNEL_LIMITS`, and the HIC15 window marked on the head
    acceleration [g]. ``window`` (t0, t1) [s] crops the time axis; ``title`` heads it."""
    from sbhm.criteria import DRI_LIMIT_STANAG_4569, DRI_OMEGA

    panels = []
    if assessment.dri is not None:
        panels.append("dri")
    panels += [name for name in assessment.channels if name != "head_acceleration" or assessment.hic15 is None]
    if assessment.hic15 is not None:
        panels.append("hic")
    fig, axes = _figure(max(1, len(panels)), 2.1, dpi, sharex=True)
    for ax, panel in zip(axes, panels):
        if panel == "dri":
            d = assessment.dri
            ax.plot(d.time * 1e3, DRI_OMEGA**2 * d.compression / _G, lw=1.3, label="DRI model response")
            ax.axhline(DRI_LIMIT_STANAG_4569, color="C3", lw=0.9, ls="--", label="limit 17.7 (STANAG 4569)")
            ax.set_ylabel("ω²x/g [-]")
            ax.set_title(f"DRI = {d.value:.3g} at {d.time_s * 1e3:.1f} ms", fontsize=9)
        elif panel == "hic":
            ch = assessment.channels["head_acceleration"]
            h = assessment.hic15
            ax.plot(ch.time * 1e3, ch.raw / _G, label="raw", **RAW_STYLE)
            ax.plot(ch.time * 1e3, ch.filtered / _G, label=f"CFC {ch.cfc}" if ch.cfc else "unfiltered", **FILTERED_STYLE)
            ax.axvspan(h.t1 * 1e3, h.t2 * 1e3, color="C1", alpha=0.25, label=f"HIC15 window, HIC15 = {h.value:.4g}")
            ax.set_ylabel("head [g]")
        else:
            ch = assessment.channels[panel]
            force = panel.endswith("force")
            scale = 1e3 if force else 1.0
            ax.plot(ch.time * 1e3, ch.raw / scale, label="raw", **RAW_STYLE)
            ax.plot(ch.time * 1e3, ch.filtered / scale, label=f"CFC {ch.cfc}" if ch.cfc else "unfiltered", **FILTERED_STYLE)
            for cname, (channel, sign) in CHANNEL_LIMITS.items():
                c = assessment.criteria.get(cname)
                if c is not None and channel == panel:
                    ax.axhline(sign * c.limit / 1e3, color="C3" if not c.passed else "C2", lw=1.0, ls="--",
                               label=_limit_label(c, sign))
            ax.set_ylabel(f"{panel.replace('_', ' ')} [{'kN' if force else 'm/s²'}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    if window is not None:
        axes[-1].set_xlim(window[0] * 1e3, window[1] * 1e3)
    axes[-1].set_xlabel("time [ms]")
    if title is not None:
        _title(fig, title)
    return fig
