"""The public anchor (docs/validation.md): the Yoganandan 2021 seat pulses, the models against the
published T12–L1 forces, the momentum bound, and the second SBHM parameter set fitted to them.

Published numbers: peak T12–L1 force 7 640, 5 280, 3 300 N under the 50, 100, 200 ms pulses
(Yoganandan et al. 2021, Table 2, male model; docs/data/yoganandan2021/README.md).
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import sbhm
from sbhm.calibration import check_constraints, is_monotonic, linear_block, linearity
from sbhm.calibration.bounds import least_peak_force, travel_at
from sbhm.elements import Contact
from sbhm.library import sbhm_yoganandan_2021 as anchor

ROOT = Path(__file__).resolve().parents[1]


def _make_validation():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("make_validation", ROOT / "docs" / "make_validation.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def mv():  # type: ignore[no-untyped-def]
    return _make_validation()


def test_the_pulses_are_the_published_ones(mv) -> None:  # type: ignore[no-untyped-def]
    for f, e, target, window in mv.pulses():
        assert hashlib.sha256((mv.DATA / f).read_bytes()).hexdigest() == anchor.PROVENANCE["pulses_sha256"][f]
        _, v, a = e.evaluate(np.array([1.0]))
        assert 12.4 < v[0] < 12.8  # "about 12.5 m/s" (README)
        peak_g = {"pulse_50ms.csv": 43.7, "pulse_100ms.csv": 22.0, "pulse_200ms.csv": 11.2}[f]
        t = np.linspace(0, window, 20001)
        assert float(np.max(e.evaluate(t)[2])) / 9.80665 == pytest.approx(peak_g, abs=0.1)
    assert [t for _, t, _ in anchor.TARGETS] == [7640.0, 5280.0, 3300.0]


def test_validation_page_is_up_to_date(mv) -> None:  # type: ignore[no-untyped-def]
    assert mv.main(["--check"]) == 0


def test_the_second_sbhm_set_as_documented() -> None:
    assert anchor.NAME in sbhm.MODEL_NAMES and "sbhm" in sbhm.MODEL_NAMES
    model, default = sbhm.load_model(anchor.NAME), sbhm.load_model("sbhm")
    mv = _make_validation()
    for f, e, target, window in mv.pulses():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            peak = sbhm.simulate(model, e, duration=window, output_dt=None).peaks()["lumbar"]
        value, t_peak, error = anchor.FITTED[f]
        assert peak.max_compression_N == pytest.approx(value, abs=0.1) and peak.t_max_compression_s == pytest.approx(t_peak, abs=1e-4)
        assert peak.max_compression_N / target - 1 == pytest.approx(error, abs=1e-4)
        # honest: the set comes closer than the default tables but does not reach the targets (docs/validation.md)
        assert 0.02 < error < 0.35
    # its guarantees: the linear range is Boileau-Rakheja's, the force monotonic, the buttock a contact
    checks = check_constraints(model, default, ["buttock", "lumbar"])
    for name, c in checks.items():
        assert c["law_kept"] and c["monotonic"] and c["linear_R"] > 0.9998 and c["linear_slope_ratio"] == pytest.approx(1.0, rel=1e-12)
    assert isinstance(model.element("buttock").law, Contact)
    for name in ("seat_base", "thoracic", "cervical"):
        assert model.element(name) == default.element(name)
    # linearised at rest it is the default SBHM (so Boileau-Rakheja on the seat): the same natural frequencies
    assert np.allclose(sbhm.modes(model).natural_frequencies_hz, sbhm.modes(default).natural_frequencies_hz, rtol=1e-9)
    with pytest.raises(sbhm.InputError, match="always has its seat"):
        sbhm.load_model(anchor.NAME, seat=False)
    seat = sbhm.Seat(mass=15.0)
    assert sbhm.load_model(anchor.NAME, seat=seat).node("seat").mass == 15.0


def test_the_bound_has_its_closed_form() -> None:
    # base accelerating at A to dV: a mass following at a < A lags by dV^2/2 (1/a - 1/A)
    accel, dv, mass = 200.0, 10.0, 30.0
    ramp = sbhm.velocity_table([0.0, dv / accel, 5.0], [0.0, dv, dv])
    for travel in (0.02, 0.05, 0.2):
        a = dv**2 / (2 * travel + dv**2 / accel)
        assert least_peak_force(ramp, mass, travel, 1.0) == pytest.approx(mass * (a + 9.80665), rel=1e-6)
        assert travel_at(ramp, a, 1.0) == pytest.approx(travel, rel=1e-4)
    with pytest.raises(sbhm.InputError, match="mass"):
        least_peak_force(ramp, -1.0, 0.1, 1.0)


def test_every_model_stays_above_the_bound_at_its_own_travel(mv) -> None:  # type: ignore[no-untyped-def]
    """The momentum bound holds for every model run: its lumbar peak is at least the least
    peak for the travel of the seat ahead of the centre of the mass above its lumbar cut."""
    for name in mv.MODELS:
        model = sbhm.load_model(name)
        above = [n.name for n in model.nodes if n.name not in ("seat", "pelvis")]
        masses = np.array([model.node(n).mass for n in above])
        for f, e, target, window in mv.pulses():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = sbhm.simulate(model, e, duration=window, output_dt=1e-4)
            centre = sum(m * res.node(n, "u") for m, n in zip(masses, above)) / masses.sum()
            travel = float(np.max(res.node("base", "u") - centre - (res.node("base", "u")[0] - centre[0])))
            bound = least_peak_force(e, float(masses.sum()), travel, window)
            peak = res.peaks()["lumbar"].max_compression_N
            assert peak >= bound * (1 - 1e-3), (name, f, peak, bound)
            assert math.isfinite(bound)
    # and the SBHM's 42.4 kg needs more than 0.2 m of travel to reach any published force
    for row in mv.bounds():
        assert row[0.2] > row["target"], row


def test_the_fitted_tables_are_monotonic_at_large_deflection() -> None:
    model = sbhm.load_model(anchor.NAME)
    for name in ("buttock", "lumbar"):
        spring = model.element(name).law.spring
        assert is_monotonic(spring, spring.deflection[0], 1.0)
        lo, hi = linear_block(spring, name)
        r, slope = linearity(spring, spring.deflection[lo], spring.deflection[hi])
        assert r > 0.9998
