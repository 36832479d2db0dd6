"""Figures. Every function returns the matplotlib Figure; none calls ``show()``."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from sbhm.model import Model
    from sbhm.result import Result


def _figure(rows: int, height: float) -> tuple["Figure", list]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, height * rows), layout="constrained")
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    return fig, axes


def plot_sections(result: "Result", sections: tuple[str, ...] | None = None) -> "Figure":
    """Section forces [kN] (compression positive) against time [ms]."""
    if sections is None:
        preferred = tuple(s for s in ("lumbar", "cervical") if s in result.section_names)
        sections = preferred or result.section_names
    fig, axes = _figure(len(sections), 2.4)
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
    import numpy as np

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
    import numpy as np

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


def plot_assessment(assessment) -> "Figure":  # type: ignore[no-untyped-def]
    """The assessment's figure: the DRI compression history (as omega^2 x / g, with its
    limit), each filtered channel against the raw one, and the HIC15 window marked on the
    head acceleration [g]."""
    from sbhm.criteria import DRI_LIMIT_STANAG_4569, DRI_OMEGA
    from sbhm.model import GRAVITY

    panels = []
    if assessment.dri is not None:
        panels.append("dri")
    panels += [name for name in assessment.channels if name != "head_acceleration" or assessment.hic15 is None]
    if assessment.hic15 is not None:
        panels.append("hic")
    fig, axes = _figure(max(1, len(panels)), 2.3)
    for ax, panel in zip(axes, panels):
        if panel == "dri":
            d = assessment.dri
            ax.plot(d.time * 1e3, DRI_OMEGA**2 * d.compression / GRAVITY, lw=1.3, label="DRI model response")
            ax.axhline(DRI_LIMIT_STANAG_4569, color="C3", lw=0.9, ls="--", label="limit 17.7 (STANAG 4569)")
            ax.set_ylabel("ω²x/g [-]")
            ax.set_title(f"DRI = {d.value:.3g} at {d.time_s * 1e3:.1f} ms", fontsize=9)
        elif panel == "hic":
            ch = assessment.channels["head_acceleration"]
            h = assessment.hic15
            ax.plot(ch.time * 1e3, ch.filtered / GRAVITY, lw=1.2, label="head acceleration (filtered)")
            ax.axvspan(h.t1 * 1e3, h.t2 * 1e3, color="C1", alpha=0.25, label=f"HIC15 window, HIC15 = {h.value:.4g}")
            ax.set_ylabel("head [g]")
        else:
            ch = assessment.channels[panel]
            ax.plot(ch.time * 1e3, ch.raw, lw=0.9, color="0.6", label="raw")
            ax.plot(ch.time * 1e3, ch.filtered, lw=1.2, label=f"CFC {ch.cfc}" if ch.cfc else "unfiltered")
            unit = "N" if panel.endswith("force") else "m/s²"
            ax.set_ylabel(f"{panel.replace('_', ' ')} [{unit}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [ms]")
    return fig
