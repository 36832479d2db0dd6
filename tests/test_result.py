"""Result: named series, peaks from every step, tables and files."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

import sbhm


@pytest.fixture(scope="module")
def run() -> sbhm.Result:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True)
    return sbhm.simulate(model, sbhm.upthrow(peak_velocity=5.0), duration=0.2, solver="euler", output_dt=1e-3)


def test_peaks_come_from_every_step_not_from_samples(run: sbhm.Result) -> None:
    # The same run sampled every 1e-5 s: the decimated run must report the same peaks
    # (taken at every step), which the 1 ms samples alone cannot reach.
    fine = sbhm.simulate(sbhm.load_model("boileau-rakheja-1998", seat=True), sbhm.upthrow(peak_velocity=5.0),
                         duration=0.2, solver="euler", output_dt=1e-5)
    for name, peak in run.peaks().items():
        f = fine.section(name)
        assert peak.max_compression_N == pytest.approx(max(f.max(), 0.0), rel=1e-12)
        assert peak.max_tension_N == pytest.approx(max(-f.min(), 0.0), rel=1e-12)
        assert peak.t_max_compression_s == pytest.approx(fine.time[np.argmax(f)], abs=1e-12)
    lumbar = run.section("lumbar")
    assert lumbar.max() < run.peaks()["lumbar"].max_compression_N


def test_peaks_only_run_matches_recorded_run(run: sbhm.Result) -> None:
    bare = sbhm.simulate(sbhm.load_model("boileau-rakheja-1998", seat=True), sbhm.upthrow(peak_velocity=5.0),
                         duration=0.2, solver="euler", output_dt=None)
    assert bare.time.size == 0
    np.testing.assert_array_equal(bare.peak_array, run.peak_array)


def test_series_shapes_and_names(run: sbhm.Result) -> None:
    n = run.time.size
    assert n == 201 and run.time[1] == pytest.approx(1e-3)
    assert run.displacement.shape == (n, 6) and run.node_names[0] == "base"
    assert run.section_force.shape == (n, 5)
    np.testing.assert_allclose(run.section("lumbar"), run.element("lumbar"))
    assert run.peaks()["lumbar"].initial_N == pytest.approx(run.section("lumbar")[0])
    with pytest.raises(sbhm.InputError, match="no section named"):
        run.section("knee")


def test_node_acceleration_is_consistent_with_velocity(run: sbhm.Result) -> None:
    v = run.node("head", "v")
    a = run.node("head", "a")
    dv = np.gradient(v, run.time)
    # central differences over 1 ms on a smooth signal: a few percent of the peak
    assert np.max(np.abs(dv[5:-5] - a[5:-5])) < 0.05 * np.max(np.abs(a))


def test_to_pandas_and_files(run: sbhm.Result, tmp_path) -> None:  # type: ignore[no-untyped-def]
    frame = run.to_pandas()
    assert frame.index.name == "time_s"
    assert {"lumbar", "cervical", "lumbar.force_N", "head.u_m", "base.a_m_s2"} <= set(frame.columns)
    csv = run.save(tmp_path / "ts.csv")
    back = pd.read_csv(csv, index_col="time_s")
    np.testing.assert_allclose(back["lumbar"].to_numpy(), run.section("lumbar"), rtol=1e-8)
    parquet = run.save(tmp_path / "ts.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(parquet), frame)
    with pytest.raises(sbhm.InputError, match=".csv or .parquet"):
        run.save(tmp_path / "ts.xlsx")
    peaks = json.loads(run.save_peaks(tmp_path / "peaks.json").read_text())
    assert set(peaks) == {"model", "solver", "warnings", "sections", "elements"}
    assert peaks["sections"]["lumbar"]["max_compression_N"] == run.peaks()["lumbar"].max_compression_N


def test_plot_returns_figure_with_lumbar_and_cervical(run: sbhm.Result) -> None:
    fig = run.plot()
    assert isinstance(fig, Figure)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["lumbar [kN]", "cervical [kN]"]
    line = fig.axes[0].lines[0]
    np.testing.assert_allclose(line.get_ydata(), run.section("lumbar") / 1e3)
