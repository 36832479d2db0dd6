"""Figures of a calibration: the reference against each model's simulated channel."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from sbhm.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from sbhm.calibration.scoring import ChannelScore


def plot_scores(curves: Mapping[str, Sequence["ChannelScore"]]) -> Any:
    """One panel per case and channel: the reference (black) and each labelled model's
    simulated channel on the reference grid (``{"start": scores, "fitted": scores}``).
    Forces in kN, accelerations in m/s²; time in ms. Returns the matplotlib Figure."""
    from matplotlib.figure import Figure

    labels = list(curves)
    if not labels:
        raise InputError("plot_scores needs at least one labelled list of scores")
    first = list(curves[labels[0]])
    fig = Figure(figsize=(7.5, 2.3 * max(1, len(first))), layout="constrained")
    styles = {"linear": ":", "start": "--", "fitted": "-"}
    for i, ref in enumerate(first):
        ax = fig.add_subplot(len(first), 1, i + 1)
        div, unit = (1e3, "kN") if ref.unit == "N" else (1.0, ref.unit)
        ax.plot(ref.time * 1e3, ref.reference / div, color="k", lw=1.6, label="reference")
        for label in labels:
            match = next((s for s in curves[label] if s.case == ref.case and s.channel == ref.channel), None)
            if match is not None:
                ax.plot(match.time * 1e3, match.simulated / div, styles.get(label, "-"), lw=1.1,
                        label=f"{label} (NRMSE {match.nrmse:.3f})")
        ax.set_ylabel(f"{ref.channel} [{unit}]")
        ax.set_title(f"{ref.case}", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    fig.axes[-1].set_xlabel("time [ms]")
    return fig


__all__ = ["plot_scores"]
