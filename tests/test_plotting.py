"""The report's figures (sbhm.plotting): the event window, the run figure, the assessment figure."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sbhm
from sbhm.assessment import assess
from sbhm.plotting import (
    FILTERED_STYLE,
    RAW_STYLE,
    event_window,
    plot_assessment,
    plot_run,
)

# --------------------------------------------------------------------------- event window

T = np.arange(0.0, 0.5 + 1e-12, 1e-4)


def _gauss(c: float, sigma: float, amplitude: float = 1.0) -> np.ndarray:
    return amplitude * np.exp(-((T - c) ** 2) / (2 * sigma**2))


def test_event_window_of_a_gaussian_pulse_matches_the_closed_form() -> None:
    """Onset where the pulse reaches 1 % of its height: c - sigma sqrt(2 ln 100); end where
    99 % of the integral of its square (a Gaussian of width sigma/sqrt 2) has passed:
    c + z_0.99 sigma/sqrt 2 with z_0.99 = 2.326348 (the normal quantile). Tolerance: one
    sample (1e-4 s) for the onset, which is taken at a sample. Without ``pad`` the window
    still gets its minimum margin of two samples on each side."""
    c, sigma, step = 0.2, 0.01, 1e-4
    f = 50.0 + _gauss(c, sigma, 1000.0)
    t0, t1 = event_window(T, [f], pad=0.0)
    onset, end = t0 + 2 * step, t1 - 2 * step
    assert onset == pytest.approx(c - sigma * math.sqrt(2 * math.log(100.0)), abs=1.01 * step)
    assert end == pytest.approx(c + 2.326348 * sigma / math.sqrt(2.0), abs=2e-6)
    padded = event_window(T, [f], pad=0.05)
    width = end - onset
    assert padded == pytest.approx((onset - 0.05 * width, end + 0.05 * width), abs=1e-9)


def test_event_window_scales_each_signal_by_its_own_peak() -> None:
    """A pulse 1000 times smaller than another still counts: each signal is measured against its own largest deviation."""
    big, small = _gauss(0.1, 0.005, 1e4), _gauss(0.3, 0.005, 10.0)
    t0, t1 = event_window(T, [big, small])
    assert t0 < 0.1 - 0.01 and t1 > 0.3
    alone = event_window(T, [big])
    assert alone[1] < 0.2


def test_event_window_keeps_given_times_and_falls_back_to_the_whole_record() -> None:
    f = _gauss(0.1, 0.005)
    assert event_window(T, [f], keep=[0.3], pad=0.0)[1] == pytest.approx(0.3 + 2e-4)  # + two samples' margin
    assert event_window(T, [np.full_like(T, 3.0)]) == (0.0, 0.5)  # nothing moves
    assert event_window(T, [np.sin(2 * np.pi * 20 * T)]) == (0.0, 0.5)  # active all along
    assert event_window(T, []) == (0.0, 0.5)
    with pytest.raises(sbhm.InputError, match="strictly increasing"):
        event_window(T[::-1], [f])
    with pytest.raises(sbhm.InputError, match="one value per time sample"):
        event_window(T, [f[:-1]])
    with pytest.raises(sbhm.InputError, match="fraction"):
        event_window(T, [f], fraction=1.5)


# --------------------------------------------------------------------------- run figure


@pytest.fixture(scope="module")
def roof_run() -> sbhm.Result:
    """A failing upthrow with a roof: every panel has limits, peaks and a crop."""
    model = sbhm.load_model("sbhm", headroom=0.05)
    return sbhm.simulate(model, sbhm.upthrow(peak_velocity=10.0), duration=0.4)


def _by_ylabel(fig, label: str):  # type: ignore[no-untyped-def]
    return next(ax for ax in fig.axes if ax.get_ylabel() == label)


def test_run_figure_panels_base_motion_and_crop(roof_run: sbhm.Result) -> None:
    fig = plot_run(roof_run, title="my title", dpi=90)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["base [g]", "lumbar [kN]", "cervical [kN]", "head_roof [kN]", "[m/s]"]
    base = _by_ylabel(fig, "base [g]")
    np.testing.assert_allclose(base.lines[0].get_ydata(), roof_run.node("base", "a") / 9.80665)
    np.testing.assert_allclose(_by_ylabel(fig, "[m/s]").lines[0].get_ydata(), roof_run.node("base", "v"))
    lumbar = _by_ylabel(fig, "lumbar [kN]")
    np.testing.assert_allclose(lumbar.lines[0].get_ydata(), roof_run.section("lumbar") / 1e3)  # every sample kept
    peaks = roof_run.peaks()
    keep = [peaks[s].t_max_compression_s for s in ("lumbar", "cervical", "head_roof")]
    keep += [peaks[s].t_max_tension_s for s in ("lumbar", "cervical") if peaks[s].max_tension_N > 0]
    t0, t1 = event_window(roof_run.time, [roof_run.section(s) for s in ("lumbar", "cervical", "head_roof")], keep=keep)
    assert t1 < 0.9 * 0.4  # the crop is real
    assert lumbar.get_xlim() == pytest.approx((t0 * 1e3, t1 * 1e3))
    assert fig.get_suptitle() == "my title"
    assert fig.dpi == 90
    full = plot_run(roof_run, window="full", base=False)
    assert [ax.get_ylabel() for ax in full.axes] == ["lumbar [kN]", "cervical [kN]", "head_roof [kN]"]
    assert full.axes[0].get_xlim() == pytest.approx((0.0, 400.0))


def test_run_figure_marks_peaks_with_their_values(roof_run: sbhm.Result) -> None:
    fig = plot_run(roof_run)
    for name in ("lumbar", "cervical"):
        ax = _by_ylabel(fig, f"{name} [kN]")
        pk = roof_run.peaks()[name]
        down = [ln for ln in ax.lines if ln.get_marker() == "v"]
        up = [ln for ln in ax.lines if ln.get_marker() == "^"]
        assert len(down) == 1 and len(up) == 1
        assert (down[0].get_xdata()[0], down[0].get_ydata()[0]) == pytest.approx((pk.t_max_compression_s * 1e3, pk.max_compression_N / 1e3))
        assert (up[0].get_xdata()[0], up[0].get_ydata()[0]) == pytest.approx((pk.t_max_tension_s * 1e3, -pk.max_tension_N / 1e3))
        texts = [t.get_text() for t in ax.texts]
        assert f"max compression {pk.max_compression_N / 1e3:.3g} kN at {pk.t_max_compression_s * 1e3:.1f} ms" in texts
    head = _by_ylabel(fig, "head_roof [kN]")
    assert not [ln for ln in head.lines if ln.get_marker() == "^"]  # a contact never pulls


def test_run_figure_draws_the_limits_that_apply(roof_run: sbhm.Result) -> None:
    criteria = assess(roof_run).criteria
    fig = plot_run(roof_run, criteria=criteria)

    def limits(label: str) -> dict[float, str]:
        ax = _by_ylabel(fig, label)
        return {round(float(ln.get_ydata()[0]), 6): ln.get_label() for ln in ax.lines if ln.get_linestyle() == "--"}

    lumbar = limits("lumbar [kN]")
    assert list(lumbar) == [6.672]
    assert ("FAIL" if not criteria["lumbar_compression"].passed else "pass") in lumbar[6.672]
    neck = limits("cervical [kN]")
    assert sorted(neck) == [-4.17, 4.0]
    assert "neck_tension" in neck[-4.17] and ("pass" if criteria["neck_tension"].passed else "FAIL") in neck[-4.17]
    assert limits("head_roof [kN]") == {}  # no criterion applies to the roof contact
    assert limits("base [g]") == {}


def test_run_figure_refuses_bad_arguments(roof_run: sbhm.Result) -> None:
    with pytest.raises(sbhm.InputError, match="no section named 'spine'"):
        plot_run(roof_run, sections=("spine",))
    with pytest.raises(sbhm.InputError, match="window must be"):
        plot_run(roof_run, window=(0.2, 0.1))
    with pytest.raises(sbhm.InputError, match="dpi must be from 10 to 1200"):
        plot_run(roof_run, dpi=0)


# --------------------------------------------------------------------------- assessment


def test_assessment_draws_raw_under_filtered_and_the_force_limits(roof_run: sbhm.Result) -> None:
    a = assess(roof_run)
    fig = plot_assessment(a, window=(0.0, 0.2), title="t")
    lumbar = _by_ylabel(fig, "lumbar force [kN]")
    raw, filtered = lumbar.lines[0], lumbar.lines[1]
    assert raw.get_label() == "raw" and filtered.get_label() == "CFC 600"
    np.testing.assert_allclose(raw.get_ydata(), a.channels["lumbar_force"].raw / 1e3)
    np.testing.assert_allclose(filtered.get_ydata(), a.channels["lumbar_force"].filtered / 1e3)
    # the raw trace lies under the filtered one and is wider, so it shows where they agree
    assert raw.get_zorder() < filtered.get_zorder() and raw.get_linewidth() > 2 * filtered.get_linewidth()
    assert RAW_STYLE["zorder"] < FILTERED_STYLE["zorder"]
    assert [round(float(ln.get_ydata()[0]), 6) for ln in lumbar.lines if ln.get_linestyle() == "--"] == [6.672]
    head = _by_ylabel(fig, "head [g]")
    assert [ln.get_label() for ln in head.lines[:2]] == ["raw", "CFC 1000"]
    assert lumbar.get_xlim() == pytest.approx((0.0, 200.0))
    assert fig.get_suptitle() == "t"
