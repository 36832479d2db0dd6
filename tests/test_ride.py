"""Ride records: ISO 2631-1 metrics of a simulated record against the frequency domain."""

from __future__ import annotations

import numpy as np
import pytest

import sbhm
from sbhm.criteria.iso2631_1 import weighting_response
from sbhm.ride import ride


def test_sine_record_metrics_match_weighting_and_transmissibility() -> None:
    # A 4 Hz, 1 m/s^2 cab-floor record sampled at 1 kHz for 20 s through the linear
    # Boileau-Rakheja model (no seat: the base is the seat surface). In steady state the
    # weighted r.m.s. is |Wk(4 Hz)| A / sqrt(2) at the floor and |Wk| |STHT(4 Hz)| A / sqrt(2)
    # at the head. Tolerance 1 %: the start-up transients (filter, body) last well under 1 s
    # of the 20 s record.
    f, amp = 4.0, 1.0
    t = np.arange(0.0, 20.0 + 1e-9, 1e-3)
    record = sbhm.acceleration_record(t, amp * np.cos(2 * np.pi * f * t))
    model = sbhm.load_model("boileau-rakheja-1998")
    report = ride(model, record)
    wk = abs(weighting_response(np.array([f]), "k")[0])
    stht = sbhm.transmissibility(model, [f]).magnitude[0]
    assert report.floor.a_w == pytest.approx(wk * amp / np.sqrt(2), rel=1e-2)
    assert report.seat.a_w == report.floor.a_w  # no seat DOF: the seat surface is the base
    assert report.head.a_w == pytest.approx(wk * stht * amp / np.sqrt(2), rel=1e-2)
    assert report.duration_s == pytest.approx(20.0)
    assert report.sample_rate_hz == pytest.approx(1000.0)
    # the lumbar section carries the weight above it on average, plus a vibration part
    weight = (8.62 + 28.49 + 5.31) * sbhm.GRAVITY
    assert report.sections["lumbar"].mean_N == pytest.approx(weight, rel=1e-3)
    assert report.sections["lumbar"].rms_N > 0.0


def test_seat_dof_is_evaluated_at_the_seat_node() -> None:
    t = np.arange(0.0, 3.0 + 1e-9, 1e-3)
    record = sbhm.acceleration_record(t, 0.5 * np.sin(2 * np.pi * 3.0 * t))
    report = ride(sbhm.load_model("sbhm"), record)
    assert report.seat.a_w != report.floor.a_w
    assert set(report.to_dict()) == {
        "model", "duration_s", "sample_rate_hz", "weighting", "solver", "floor", "seat", "head", "sections"
    }


def test_ride_needs_a_duration_for_analytic_excitations() -> None:
    with pytest.raises(sbhm.InputError, match="duration"):
        ride(sbhm.load_model("sbhm"), sbhm.sine(1.0, 4.0))
