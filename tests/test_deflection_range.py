"""Element deflection ranges (largest compression and extension [m]) taken during the run."""

from __future__ import annotations

import numpy as np
import pytest

import sbhm


def _series_range(res: sbhm.Result) -> np.ndarray:
    d = res.deflection
    return np.stack([np.maximum(d.max(axis=0), 0.0), np.maximum((-d).max(axis=0), 0.0)])


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_fixed_step_range_is_the_extreme_of_every_step(solver: str) -> None:
    # stored at every step (output_dt = dt), the series' extremes are exactly the tracked range
    model = sbhm.load_model("sbhm", headroom=0.05)
    dt = 1e-5 if solver == "euler" else 1e-4
    res = sbhm.simulate(model, sbhm.upthrow(10.0), duration=0.2, solver=solver, dt=dt, output_dt=dt)
    np.testing.assert_array_equal(res.deflection_array, _series_range(res))


def test_adaptive_range_matches_a_fine_fixed_step_run() -> None:
    # The adaptive solver takes the range at step ends and at the extremes of the Hermite
    # interpolant between them; a 1e-6 s RK4 run sampled at every step is the reference.
    # 3e-4 relative: the adaptive solver's own accuracy at its default tolerances (its
    # cervical tension force peak is 1.8e-4 off the same reference, and the deflection
    # range 1.8e-4: the tracking adds nothing measurable).
    model = sbhm.load_model("sbhm", headroom=0.05)
    fine = sbhm.simulate(model, sbhm.upthrow(10.0), duration=0.2, solver="rk4", dt=1e-6, output_dt=1e-6)
    res = sbhm.simulate(model, sbhm.upthrow(10.0), duration=0.2, solver="adaptive", output_dt=None)
    np.testing.assert_allclose(res.deflection_array, _series_range(fine), rtol=3e-4, atol=1e-12)


def test_peaks_json_carries_the_range_for_elements_only() -> None:
    res = sbhm.simulate(sbhm.load_model("boileau-rakheja-1998", seat=True), sbhm.upthrow(5.0), duration=0.1)
    data = res.peaks_dict()
    assert set(data["elements"]["seat_base"]) >= {"max_compression_m", "max_extension_m"}
    assert "max_compression_m" not in data["sections"]["lumbar"]


def test_peaks_only_result_refuses_series_outputs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    res = sbhm.simulate(sbhm.load_model("sbhm"), sbhm.upthrow(5.0), duration=0.05, output_dt=None)
    assert not res.has_series
    for call in (res.to_pandas, res.plot, lambda: res.save(tmp_path / "x.csv"), lambda: res.section("lumbar")):
        with pytest.raises(sbhm.InputError, match="peaks only"):
            call()
    assert not (tmp_path / "x.csv").exists()
    assert res.peaks()["lumbar"].max_compression_N > 0
