"""Sensitivities against analytic functions; the run plan's ids and designs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import sbhm
from sbhm.studies.plan import lhs_unit, make_plan, saltelli_unit
from sbhm.studies.runner import run_study
from sbhm.studies.spec import read_study_file
from sbhm.studies.summary import first_order_given_data, sobol, sobol_indices, summarise, tornado


def _ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def _ishigami_indices(a: float = 7.0, b: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Analytic Sobol indices of the Ishigami function on [-pi, pi]^3 (Ishigami and
    Homma 1990; Saltelli et al. 2008, Global Sensitivity Analysis, 4.5)."""
    pi4, pi8 = math.pi**4, math.pi**8
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * pi8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def test_saltelli_design_and_estimators_reproduce_the_ishigami_indices() -> None:
    n, d = 2**14, 3
    unit = saltelli_unit(d, n, seed=1)
    assert unit.shape == (n * (d + 2), d)
    a, b = unit[:n], unit[n : 2 * n]
    for i in range(d):  # AB_i is A with column i from B
        ab = unit[(2 + i) * n : (3 + i) * n]
        np.testing.assert_array_equal(np.delete(ab, i, axis=1), np.delete(a, i, axis=1))
        np.testing.assert_array_equal(ab[:, i], b[:, i])
    y = _ishigami(-math.pi + 2 * math.pi * unit)
    s1, st = sobol_indices(y[:n], y[n : 2 * n], y[2 * n :].reshape(d, n))
    s1_exact, st_exact = _ishigami_indices()  # S1 = 0.314, 0.442, 0; ST = 0.558, 0.442, 0.244
    # the standard error of these estimators at N = 2^14 quasi-random base samples is
    # below 0.01 for the Ishigami function (Saltelli et al. 2010, their Fig. 2)
    np.testing.assert_allclose(s1, s1_exact, atol=0.02)
    np.testing.assert_allclose(st, st_exact, atol=0.02)


def test_sobol_of_a_linear_function_through_the_study_summary() -> None:
    # y = x1 + 2 x2 (+ 0 x3) on [0, 1]^3: S1 = ST = a_i^2 / sum(a^2) = 0.2, 0.8, 0
    n, d = 2**12, 3
    unit = saltelli_unit(d, n, seed=3)
    frame = pd.DataFrame({"run": np.arange(unit.shape[0]), "p.a": unit[:, 0], "p.b": unit[:, 1], "p.c": unit[:, 2]})
    frame["y"] = unit[:, 0] + 2 * unit[:, 1]
    design = {"method": "sobol", "per_scenario": unit.shape[0], "ranges": ["p.a", "p.b", "p.c"]}
    out = sobol(frame, {"axes": ["p.a", "p.b", "p.c"]}, design, "y")["scenarios"][0]["indices"]
    for name, exact in (("p.a", 0.2), ("p.b", 0.8), ("p.c", 0.0)):
        assert out[name]["S1"] == pytest.approx(exact, abs=0.02)
        assert out[name]["ST"] == pytest.approx(exact, abs=0.02)
    assert out["p.c"]["ST"] == 0.0  # y does not depend on x3 at all: f(A) == f(AB_3) exactly


def test_given_data_first_order_indices_on_a_latin_hypercube() -> None:
    x = lhs_unit(3, 4096, seed=0)
    y = x[:, 0] + 2 * x[:, 1]
    s1 = first_order_given_data(x, y)
    # 64 bins of 64 samples: the between-bin variance is biased up by about
    # (bins - 1) / N (1 - S1) = 0.015 at most, hence the tolerance
    np.testing.assert_allclose(s1, [0.2, 0.8, 0.0], atol=0.03)
    s1_ish = first_order_given_data(-math.pi + 2 * math.pi * lhs_unit(3, 2**14, seed=2),
                                    _ishigami(-math.pi + 2 * math.pi * lhs_unit(3, 2**14, seed=2)))
    np.testing.assert_allclose(s1_ish, _ishigami_indices()[0], atol=0.03)


def test_lhs_is_seeded_and_stratified() -> None:
    x = lhs_unit(2, 10, seed=5)
    np.testing.assert_array_equal(x, lhs_unit(2, 10, seed=5))
    for i in range(2):  # one point in each tenth of every axis
        assert sorted(np.floor(x[:, i] * 10).astype(int)) == list(range(10))


def test_tornado_moves_one_axis_at_a_time_about_the_middle_run() -> None:
    a, b = [0.0, 1.0, 2.0], [10.0, 20.0]
    grid = pd.DataFrame([(i * 2 + j, x, y) for i, x in enumerate(a) for j, y in enumerate(b)], columns=["run", "a", "b"])
    grid["m"] = 3 * grid["a"] + grid["b"] ** 2 / 100
    t = tornado(grid, [{"name": "a", "values": a}, {"name": "b", "values": b}], "m")
    assert t["baseline_run"] == 1 * 2 + 1 and t["baseline"] == {"a": 1.0, "b": 20.0}
    bars = {bar["axis"]: bar for bar in t["bars"]}
    assert bars["a"]["range"] == pytest.approx(6.0) and bars["b"]["range"] == pytest.approx(3.0)
    assert [bar["axis"] for bar in t["bars"]] == ["a", "b"]  # largest effect first


def test_plan_ids_cross_scenarios_with_the_design(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text('[model]\nname = "boileau-rakheja-1998"\n[occupants]\npresets = ["5F", "95M"]\n'
                    '[excitation]\nkind = "sine"\namplitude = 1.0\nfrequency = [2.0, 4.0, 8.0]\n'
                    '[parameters]\n"elements.lumbar.law.damping" = { low = 1000.0, high = 5000.0 }\n'
                    '[sampling]\nmethod = "sobol"\nsamples = 4\nseed = 9\n')
    plan = make_plan(read_study_file(path))
    assert (plan.scenarios, plan.per_scenario, plan.runs) == (6, 4 * 3, 72)
    cols = plan.columns(0, 72)
    assert list(cols["occupant"][[0, 35, 36, 71]]) == ["5F", "5F", "95M", "95M"]
    assert list(cols["excitation.frequency"][[0, 11, 12, 24]]) == [2.0, 2.0, 4.0, 8.0]
    damping = cols["elements.lumbar.law.damping"]
    np.testing.assert_array_equal(damping[:12], damping[12:24])  # the same design in every scenario
    assert damping.min() >= 1000.0 and damping.max() <= 5000.0
    part = plan.columns(30, 40)
    np.testing.assert_array_equal(part["elements.lumbar.law.damping"], damping[30:40])


def test_a_sampled_study_summary_gives_sobol_indices(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text('[study]\nsolver = "rk4"\nduration = 0.05\n[model]\nname = "boileau-rakheja-1998"\nseat = true\n'
                    '[excitation]\nkind = "halfsine"\npeak = 300.0\nduration = 0.01\n'
                    '[parameters]\n"elements.seat_base.law.damping" = { low = 1000.0, high = 4000.0 }\n'
                    '"nodes.head.mass" = { low = 4.0, high = 6.0 }\n'
                    '[sampling]\nmethod = "sobol"\nsamples = 8\n')
    store = run_study(read_study_file(path), tmp_path / "out")
    info = summarise(store.root, metric="lumbar.max_compression_N")
    assert info["runs"] == 8 * 4 and info["sobol"]["method"] == "sobol"
    idx = info["sobol"]["scenarios"][0]["indices"]
    assert set(idx) == {"elements.seat_base.law.damping", "nodes.head.mass"}
    frame = sbhm.load_study(store.root)
    assert frame.to_xarray().sizes["run"] == 32  # a sampled study opens over its runs
    with pytest.raises(sbhm.InputError, match="is not a result column"):
        summarise(store.root, metric="nope")
