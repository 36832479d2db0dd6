"""Figures of a study report: the tornado of main effects and the heat map of the key peak.

Both take the numbers of :mod:`sbhm.report.study` and return a matplotlib Figure. Forces
are shown in kN when the key is a force (``..._N``), deflections in mm (``..._m``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure


def key_scale(key: str) -> tuple[float, str]:
    """Divisor and unit for showing the column ``key``: N -> kN, m -> mm, s -> ms."""
    if key.endswith("_N"):
        return 1e3, "kN"
    if key.endswith("_m"):
        return 1e-3, "mm"
    if key.endswith("_s"):
        return 1e-3, "ms"
    return 1.0, ""


def _fmt(level: Any) -> str:
    return f"{level:.4g}" if isinstance(level, float) else str(level)


def plot_tornado(effects: Sequence[dict[str, Any]], key: str, mean: float, *, title: str = "", dpi: float = 100.0) -> "Figure":
    """Horizontal bars from the lowest to the highest level mean of ``key`` for each axis
    (:func:`sbhm.report.study.main_effects`), largest effect on top, both ends labelled
    with their level; the vertical line is the mean over all finished runs."""
    from matplotlib.figure import Figure

    scale, unit = key_scale(key)
    rows = list(effects)[::-1]
    fig = Figure(figsize=(7.5, 1.2 + 0.45 * max(1, len(rows))), layout="constrained", dpi=dpi)
    ax = fig.add_subplot()
    for i, e in enumerate(rows):
        lo, hi = e["low"] / scale, e["high"] / scale
        ax.barh(i, hi - lo, left=lo, height=0.6, color="C0", alpha=0.8)
        ax.annotate(_fmt(e["low_level"]), (lo, i), xytext=(-4, 0), textcoords="offset points", ha="right", va="center", fontsize=7)
        ax.annotate(_fmt(e["high_level"]), (hi, i), xytext=(4, 0), textcoords="offset points", ha="left", va="center", fontsize=7)
    ax.axvline(mean / scale, color="0.3", lw=0.9, ls="--", label="mean of all runs")
    ax.set_yticks(range(len(rows)), [e["axis"] for e in rows], fontsize=8)
    ax.set_xlabel(f"mean {key} [{unit}] at the axis' lowest and highest level" if unit else f"mean {key}")
    ends = [v / scale for e in rows for v in (e["low"], e["high"])] + [mean / scale]
    span = (max(ends) - min(ends)) or 1.0
    ax.set_xlim(min(ends) - 0.15 * span, max(ends) + 0.15 * span)  # room for the level labels
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(title or f"Main effects on {key}", fontsize=9)
    return fig


def plot_heat_map(table: "pd.DataFrame", key: str, *, limit: float | None = None, title: str = "", dpi: float = 100.0) -> "Figure":
    """The mean of ``key`` over two axes (:func:`sbhm.report.study.heat_map`), each cell
    labelled with its value; with ``limit``, cells above it are outlined and marked ``>``."""
    from matplotlib.figure import Figure

    scale, unit = key_scale(key)
    values = table.to_numpy(dtype=float) / scale
    fig = Figure(figsize=(7.5, 1.6 + 0.5 * max(2, values.shape[0])), layout="constrained", dpi=dpi)
    ax = fig.add_subplot()
    image = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis")
    finite = values[np.isfinite(values)]
    mid = 0.5 * (finite.min() + finite.max()) if finite.size else 0.0
    for (r, c), v in np.ndenumerate(values):
        if not np.isfinite(v):
            continue
        over = limit is not None and v * scale > limit
        ax.text(c, r, f"{'>' if over else ''}{v:.3g}", ha="center", va="center", fontsize=8,
                color="white" if v < mid else "black", fontweight="bold" if over else "normal")
        if over:
            ax.add_patch(_cell(r, c))
    ax.set_xticks(range(values.shape[1]), [_fmt(v) for v in table.columns], fontsize=8)
    ax.set_yticks(range(values.shape[0]), [_fmt(v) for v in table.index], fontsize=8)
    ax.set_xlabel(str(table.columns.name))
    ax.set_ylabel(str(table.index.name))
    bar = fig.colorbar(image, ax=ax)
    bar.set_label(f"mean {key} [{unit}]" if unit else f"mean {key}", fontsize=8)
    if limit is not None:
        bar.ax.axhline(limit / scale, color="C3", lw=2)
    note = "" if limit is None else f"; outlined: above the limit {limit / scale:.4g} {unit}"
    fig.suptitle((title or f"{key} over {table.index.name} and {table.columns.name}") + note, fontsize=9)
    return fig


def _cell(r: int, c: int) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((c - 0.5, r - 0.5), 1.0, 1.0, fill=False, edgecolor="C3", lw=2.0)
