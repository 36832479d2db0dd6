"""Calibration: reference data in, the constrained parametrisation, the fit, and its output.

Identifiability and noise tests use references that sbhm itself generates from known
perturbed SBHM tables (lumbar stiffening ordinates x1.3, buttock x0.8) over a 0.15 s
window with RK4 at 1e-4 s (the fit uses the same solver, so the truth is reachable).
Stated tolerances:

* noise-free: the force at every knot the reference motion reaches within 1e-4 relative
  (seen: 1.4e-5); unseen 7.5 m/s peak lumbar force within 2 %, and within 1e-4 (seen: 4e-7),
  where the default tables miss it by 4.3 %;
* 2 % Gaussian noise (of each channel's peak, seeded): knot forces within 6 % (seen: 0.4 %;
  up to 2.7 % with other seeds), the unseen 7.5 m/s peak lumbar force within 1.5 % (seen:
  0.04 %), final NRMSE between 1 % and 3 % (the noise level).

These fits keep the model's own knots and no roughness penalty (``knots="table",
smoothing=0``, :data:`TABLE_FIT`): they test that the parametrisation identifies a truth it
can represent exactly. The default fit (knots placed where the cases reach, a roughness
penalty, peak terms) is tested on an out-of-family dummy in tests/test_calibration_predict.py.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import sbhm
from sbhm.calibration import (
    FitProgress,
    Parametrisation,
    ReferenceCase,
    check_constraints,
    compare,
    default_names,
    fit,
    is_monotonic,
    linear_block,
    linearity,
    load_case,
    load_cases,
    load_cases_toml,
    load_reference,
    parse_case,
    parse_case_spec,
    read_cases_toml,
    reference_from_result,
    refine_table,
)
from sbhm.calibration.reference import channel_kind, leading_sign, split_header
from sbhm.elements import Contact, TabulatedForce, TabulatedStiffness
from sbhm.library import boileau_rakheja_1998 as br

SOLVER = {"solver": "rk4", "dt": 1e-4}
#: the model's own knots, unregularised: a truth the parametrisation represents exactly
TABLE_FIT = {"knots": "table", "smoothing": 0.0}
WINDOW = 0.15
FITTED = ("lumbar", "buttock")


def perturbed(model: sbhm.Model, factors: dict[str, float]) -> sbhm.Model:
    """``model`` with the stiffness at every knot beyond each element's linear range scaled."""
    for name, f in factors.items():
        el = model.element(name)
        spring = el.law.spring
        lo, hi = linear_block(spring, name)
        k = [v * f if (j < lo or j > hi) else v for j, v in enumerate(spring.stiffness)]
        law = dataclasses.replace(el.law, spring=TabulatedStiffness(spring.deflection, tuple(k)))
        model = model.with_element(dataclasses.replace(el, law=law))
    return model


@pytest.fixture(scope="module")
def default() -> sbhm.Model:
    return sbhm.load_model("sbhm")


@pytest.fixture(scope="module")
def truth(default: sbhm.Model) -> sbhm.Model:
    return perturbed(default, {"lumbar": 1.3, "buttock": 0.8})


@pytest.fixture(scope="module")
def truth_runs(truth: sbhm.Model) -> dict[float, sbhm.Result]:
    return {v: sbhm.simulate(truth, sbhm.upthrow(v), duration=WINDOW, output_dt=1e-4, **SOLVER) for v in (5.0, 10.0)}


@pytest.fixture(scope="module")
def references(truth_runs: dict[float, sbhm.Result]) -> list[ReferenceCase]:
    return [
        reference_from_result(r, sbhm.upthrow(v), ["lumbar", "buttock"], name=f"v{v:g}") for v, r in truth_runs.items()
    ]


@pytest.fixture(scope="module")
def clean_fit(default: sbhm.Model, references: list[ReferenceCase]):  # type: ignore[no-untyped-def]
    seen = []
    cal = fit(default, references, elements=FITTED, progress=seen.append, **SOLVER, **TABLE_FIT)
    return cal, seen


def reached_knots(truth_runs: dict[float, sbhm.Result], model: sbhm.Model, name: str) -> list[int]:
    """Indices of the knots beyond zero that the reference motion reaches."""
    r0 = next(iter(truth_runs.values()))
    i = r0.element_names.index(name)
    reach = max(float(r.deflection[:, i].max()) for r in truth_runs.values())
    x = model.element(name).law.spring.deflection
    return [j for j, xj in enumerate(x) if 0 < xj <= reach]


def peak_lumbar(model: sbhm.Model, v: float) -> float:
    return sbhm.simulate(model, sbhm.upthrow(v), duration=WINDOW, output_dt=None, **SOLVER).peaks()["lumbar"].max_compression_N


def assert_constraints(cal, start: sbhm.Model) -> None:  # type: ignore[no-untyped-def]
    """Every fitted table: monotonic force, linear range exactly linear at the BR slope, law kept."""
    br_k = {name: k for name, _, _, k, _, _ in br.SEGMENTS}
    for name in cal.settings["elements"]:
        spring = cal.model.element(name).law.spring
        x = np.asarray(spring.deflection)
        span = x[-1] - x[0]
        assert is_monotonic(spring, x[0] - span, x[-1] + span), name
        lo, hi = linear_block(start.element(name).law.spring, name)
        r, slope = linearity(spring, x[lo], x[hi])
        assert r > 0.9998, name
        assert slope == pytest.approx(br_k[name], rel=0.01), name
        assert type(cal.model.element(name).law) is type(start.element(name).law)
        c = cal.constraints[name]
        assert c["monotonic"] and c["law_kept"] and c["linear_R"] > 0.9998
    assert isinstance(cal.model.element("buttock").law, Contact)


# --------------------------------------------------------------------------- identifiability


def test_fit_recovers_the_perturbed_tables_and_predicts_an_unseen_velocity(clean_fit, truth, truth_runs, default) -> None:  # type: ignore[no-untyped-def]
    cal, seen = clean_fit
    assert cal.success, cal.message
    assert cal.cost < 1e-8 * cal.initial_cost
    assert cal.worst_nrmse < 1e-5
    for name in FITTED:
        knots = reached_knots(truth_runs, truth, name)
        assert len(knots) >= 2, name  # the test is about something: at least one stiffening knot reached
        for j in knots:
            x = truth.element(name).law.spring.deflection[j]
            f_true = truth.element(name).law.spring.force(x)
            f_fit = cal.model.element(name).law.spring.force(x)
            assert f_fit == pytest.approx(f_true, rel=1e-4), (name, j)
            # and the start really was off there (by the 1.3 / 0.8 factors) beyond the linear range
            if x > cal.constraints[name]["linear_range_m"][1]:
                assert abs(default.element(name).law.spring.force(x) / f_true - 1) > 0.15
    # the unseen 7.5 m/s case: the default tables miss by > 3 %, the fit within 2 %
    p_true, p_fit, p_start = peak_lumbar(truth, 7.5), peak_lumbar(cal.model, 7.5), peak_lumbar(default, 7.5)
    assert abs(p_start / p_true - 1) > 0.03
    assert p_fit == pytest.approx(p_true, rel=0.02)
    assert p_fit == pytest.approx(p_true, rel=1e-4)
    # progress: one report per accepted point, costs of the best start non-increasing
    stages = [p.stage for p in seen]
    assert stages[0] == "start" and stages[-1] == "done" and stages.count("iteration") >= 3
    assert all(b <= a * (1 + 1e-9) for a, b in zip(cal.cost_history, cal.cost_history[1:]))
    assert_constraints(cal, default)


def test_knots_beyond_the_reach_of_the_data_are_reported(clean_fit) -> None:  # type: ignore[no-untyped-def]
    cal, _ = clean_fit
    lumbar = cal.knots["lumbar"]
    reach = cal.reach["lumbar"][0]
    assert [row["reached"] for row in lumbar if row["deflection_m"] > 0] == [
        row["deflection_m"] <= reach for row in lumbar if row["deflection_m"] > 0
    ]
    # the lumbar's last knot (8 delta_L = 61 mm) is not reached at 10 m/s (about 30 mm)
    assert any("61.33 mm" in w and "do not constrain" in w for w in cal.warnings)


def test_noisy_references_degrade_gracefully(default, truth, truth_runs) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(2024)
    noisy = []
    for v, run in truth_runs.items():
        clean = reference_from_result(run, sbhm.upthrow(v), ["lumbar", "buttock"], name=f"v{v:g}")
        chans = {k: x + 0.02 * np.max(np.abs(x)) * rng.standard_normal(x.size) for k, x in clean.channels.items()}
        noisy.append(ReferenceCase(clean.name, clean.excitation, clean.time, chans))
    cal = fit(default, noisy, elements=FITTED, **SOLVER, **TABLE_FIT)
    assert cal.success, cal.message
    # the residual is the noise: NRMSE about 2 % of peak / range, not more
    assert all(0.01 < s.nrmse < 0.03 for s in cal.scores)
    for name in FITTED:
        for j in reached_knots(truth_runs, truth, name):
            x = truth.element(name).law.spring.deflection[j]
            assert cal.model.element(name).law.spring.force(x) == pytest.approx(
                truth.element(name).law.spring.force(x), rel=0.06
            ), (name, j)
    assert peak_lumbar(cal.model, 7.5) == pytest.approx(peak_lumbar(truth, 7.5), rel=0.015)
    assert_constraints(cal, default)


# --------------------------------------------------------------------------- constraints


def test_every_parameter_value_within_the_bounds_gives_a_monotonic_table(default) -> None:  # type: ignore[no-untyped-def]
    tension_table = TabulatedStiffness((-0.04, -0.02, -0.01, 0.0, 0.01, 0.02, 0.04), (5e5, 2e5, 1e5, 1e5, 1e5, 3e5, 4e5))
    force_table = TabulatedForce((-0.01, 0.0, 0.01, 0.03, 0.05), (-1000.0, 0.0, 1000.0, 5000.0, 6000.0))
    model = default.with_element(dataclasses.replace(default.element("thoracic"), law=sbhm.SpringDamper(tension_table, 4750.0)))
    model = model.with_element(dataclasses.replace(model.element("cervical"), law=sbhm.SpringDamper(force_table, 400.0)))
    par = Parametrisation(model, damping=["lumbar"], free_linear=True)
    assert set(par.elements) == {"seat_base", "buttock", "lumbar", "thoracic", "cervical"}
    # the tension-side knots of the thoracic table are unknowns too, mirrored
    assert {"thoracic.k_ratio[0]", "thoracic.k_ratio[1]", "thoracic.k_ratio[5]", "cervical.slope[3]"} <= set(par.names)
    rng = np.random.default_rng(7)
    for trial in range(40):
        u = rng.random(par.x0.size) ** 3 if trial % 2 else rng.random(par.x0.size)
        x = par.lower + u * (np.minimum(par.upper, 20.0) - par.lower)
        x[[0, -1]] = par.lower[[0, -1]] if trial == 0 else x[[0, -1]]
        m = par.model_at(x if trial else par.lower)
        for name in par.elements:
            spring = m.element(name).law.spring
            xs = np.asarray(spring.deflection)
            span = xs[-1] - xs[0]
            assert is_monotonic(spring, xs[0] - 2 * span, xs[-1] + 2 * span), (trial, name)
        assert isinstance(m.element("buttock").law, Contact)
    # the bound is tight: a ratio just below it makes the force fall inside the segment
    p = next(q for q in par.parameters if q.name == "lumbar.k_ratio[4]")
    x = par.x0.copy()
    x[par.names.index(p.name)] = p.lower * 0.9
    spring = par.model_at(x).element("lumbar").law.spring
    assert not is_monotonic(spring, 0.0, spring.deflection[-1])


def test_linear_range_and_literature_bounds(default) -> None:  # type: ignore[no-untyped-def]
    par = Parametrisation(default, ["lumbar", "thoracic"], ["cervical", "lumbar"], free_linear=True, literature_bounds=True)
    by = {p.name: p for p in par.parameters}
    assert by["lumbar.linear_scale"].lower * 162_800 == pytest.approx(100e3)
    assert by["lumbar.linear_scale"].upper * 162_800 == pytest.approx(300e3)
    assert by["thoracic.linear_scale"].lower * 183_000 == pytest.approx(150e3)
    assert (by["lumbar.damping"].lower, by["lumbar.damping"].upper) == (500.0, 4000.0)
    # the cervical damping (400 N s/m, Boileau-Rakheja) lies below the literature range: clipped, and said so
    assert par.x0[par.names.index("cervical.damping")] == 500.0
    assert any("cervical.damping started at 400" in n for n in par.notes)
    # the linear range stays linear under its scale factor
    x = par.x0.copy()
    x[par.names.index("lumbar.linear_scale")] = 1.5
    spring = par.model_at(x).element("lumbar").law.spring
    r, slope = linearity(spring, -0.0076658, 0.0076658)
    assert r > 0.9998 and slope == pytest.approx(1.5 * 162_800, rel=1e-9)
    # without free_linear there is no linear-range parameter
    assert not any(p.kind == "linear_scale" for p in Parametrisation(default).parameters)


# --------------------------------------------------------------------------- honest failure


def test_a_reference_that_cannot_be_matched_ends_with_an_honest_report(default, references) -> None:  # type: ignore[no-untyped-def]
    ref = references[1]
    wrong = ReferenceCase("wrong", ref.excitation, ref.time, {"lumbar": -3.0 * ref.channels["lumbar"]})
    cal = fit(default, wrong, elements=FITTED, **SOLVER)
    assert not cal.success
    assert "cannot match" in cal.message and "'lumbar'" in cal.message
    assert cal.worst_nrmse > 0.1
    assert_constraints(cal, default)
    const = ReferenceCase("flat", ref.excitation, ref.time, {"lumbar": np.full(ref.time.size, 5000.0)})
    cal = fit(default, const, elements=["lumbar"], **SOLVER)
    assert not cal.success and "cannot match" in cal.message
    assert any("constant" in w for w in cal.warnings)


def test_bad_settings_and_names_are_input_errors(default, references) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(sbhm.InputError, match="stability bound"):
        fit(default, references, elements=["lumbar"], solver="rk4", dt=5e-2)
    with pytest.raises(sbhm.InputError, match="no table to fit"):
        fit(sbhm.load_model("boileau-rakheja-1998", seat=True), references, elements=["lumbar"], **SOLVER)
    with pytest.raises(sbhm.InputError, match="names no section"):
        fit(default, ReferenceCase("x", references[0].excitation, references[0].time,
                                   {"lumbr": references[0].channels["lumbar"]}), **SOLVER)
    with pytest.raises(sbhm.InputError, match="named 'v5'"):
        fit(default, [references[0], references[0]], **SOLVER)
    with pytest.raises(sbhm.InputError, match="has no channel 'cervical'"):
        fit(default, references, channels=["cervical"], **SOLVER)


def test_multi_start_is_deterministic(default, references, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    one = references[1].select(["lumbar"])
    # the paper's Euler at its default 1e-5 s (the reference grid is every 10th step)
    seen: list[FitProgress] = []
    a = fit(default, one, elements=["lumbar"], starts=3, seed=5, progress=seen.append, out=tmp_path / "a.json",
            solver="euler")
    b = fit(default, one, elements=["lumbar"], starts=3, seed=5, solver="euler")
    assert a.settings["solver"] == "euler" and a.settings["dt"] == 1e-5
    assert len(a.start_costs) == 3
    assert np.array_equal(a.values, b.values) and a.start_costs == b.start_costs
    assert a.cost == min(a.start_costs)
    # out= saved the calibration, and nothing else is left in the folder
    assert sbhm.load_model(str(tmp_path / "a.json")).to_dict() == a.model.to_dict()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
    # progress (issue 11: the command line printed "start 2/1", "4/3"): starts count 1..3, each
    # bracketed by "start" and "start_done", iterations 1, 2, ... within each start, then "done"
    assert all(p.starts == 3 and 1 <= p.start <= 3 for p in seen)
    assert [(p.stage, p.start) for p in seen if p.stage in ("start", "start_done", "done")] == [
        ("start", 1), ("start_done", 1), ("start", 2), ("start_done", 2), ("start", 3), ("start_done", 3), ("done", 3)]
    for k in (1, 2, 3):
        its = [p.iteration for p in seen if p.stage == "iteration" and p.start == k]
        assert its == list(range(1, len(its) + 1)) and its
    assert [p.cost for p in seen if p.stage == "start_done"] == list(a.start_costs)
    assert seen[-1].cost == a.cost and seen[-1].best_cost <= min(p.cost for p in seen)
    assert all(0 <= p.evaluations <= p.max_evaluations == 100 * len(a.parameters) and 0.0 <= p.fraction <= 1.0 for p in seen)
    assert seen[-1].fraction == 1.0 and seen[-1].runs == a.runs
    assert seen[0].line().startswith("start 1/3 begins · ") and "iteration 1 ·" in seen[1].line()


def test_out_is_checked_before_any_run(default, references, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    # issue 11: `calibrate --out` was checked only after the whole fit, naming an internal .partial path
    seen: list[FitProgress] = []
    missing = tmp_path / "no such folder" / "fitted.json"
    with pytest.raises(sbhm.InputError, match=r"^out .*fitted.json: the folder .*no such folder does not exist$") as info:
        fit(default, references, elements=FITTED, progress=seen.append, out=missing, **SOLVER)
    assert seen == [] and ".partial" not in str(info.value)
    with pytest.raises(sbhm.InputError, match="is a folder"):
        fit(default, references, elements=FITTED, progress=seen.append, out=tmp_path, **SOLVER)
    assert seen == []


# --------------------------------------------------------------------------- output


def test_saved_calibration_loads_as_a_model_and_keeps_its_provenance(clean_fit, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    cal, _ = clean_fit
    path = cal.save(tmp_path / "fitted.json")
    loaded = sbhm.load_model(str(path))
    assert loaded.to_dict() == cal.model.to_dict()
    data = json.loads(path.read_text())
    prov = data["provenance"]
    assert prov["sbhm_version"] == sbhm.__version__
    assert prov["date"][:2] == "20" and "T" in prov["date"]
    assert [c["name"] for c in prov["cases"]] == ["v5", "v10"]
    assert prov["cases"][0]["excitation"]["label"] == "upthrow 5 m/s"
    assert {s["channel"] for s in prov["scores"]} == {"lumbar", "buttock"}
    assert prov["success"] is True
    # the saved model reproduces the fit
    assert peak_lumbar(loaded, 10.0) == pytest.approx(peak_lumbar(cal.model, 10.0), rel=1e-12)


def test_compare_scores_peak_and_nrmse(default, references) -> None:  # type: ignore[no-untyped-def]
    scores = compare(default, references, **SOLVER)
    assert [(s.case, s.channel) for s in scores] == [("v5", "lumbar"), ("v5", "buttock"), ("v10", "lumbar"), ("v10", "buttock")]
    s = scores[2]
    assert s.peak_reference == pytest.approx(float(np.max(references[1].channels["lumbar"])))
    assert s.peak_simulated == pytest.approx(float(np.max(s.simulated)))
    assert s.nrmse == pytest.approx(np.sqrt(np.mean((s.simulated - s.reference) ** 2)) / np.ptp(s.reference))
    assert s.peak_error == s.peak_simulated - s.peak_reference and s.peak_error != 0.0
    assert s.peak_error_relative == pytest.approx(s.peak_error / s.peak_reference)
    assert s.t_peak_reference == pytest.approx(float(references[1].time[np.argmax(references[1].channels["lumbar"])]))
    same = compare(default, reference_from_result(
        sbhm.simulate(default, sbhm.upthrow(5.0), duration=WINDOW, **SOLVER), sbhm.upthrow(5.0), ["lumbar"], name="self"), **SOLVER)
    assert same[0].nrmse == 0.0 and same[0].peak_error == 0.0
    # a grid that is no multiple of the step (offset, 4 kHz) is interpolated from every step
    fine = sbhm.simulate(default, sbhm.upthrow(5.0), duration=WINDOW, output_dt=1e-4, **SOLVER)
    t = np.arange(5e-5, 0.14, 2.5e-4)
    odd = ReferenceCase("odd", sbhm.upthrow(5.0), t, {"lumbar": np.interp(t, fine.time, fine.section("lumbar"))})
    got = compare(default, odd, **SOLVER)[0]
    assert got.nrmse < 1e-12 and np.array_equal(got.time, t)


# --------------------------------------------------------------------------- reference files


def test_units_from_header_suffix_or_argument(tmp_path: Path, references) -> None:  # type: ignore[no-untyped-def]
    ref = references[0]
    t, lum = ref.time, ref.channels["lumbar"]
    head_a = np.sin(40 * t)
    lines = ["time [ms],lumbar [kN],buttock_N,head.a [g]"] + [
        f"{a * 1e3:.10g},{b / 1e3:.10g},{c:.10g},{d / 9.80665:.10g}" for a, b, c, d in zip(t, lum, ref.channels["buttock"], head_a)
    ]
    p = tmp_path / "ref.csv"
    p.write_text("\n".join(lines) + "\n")
    case = load_reference(p, ref.excitation)
    assert case.name == "ref" and case.units == {"lumbar": "kN", "buttock": "N", "head.a": "g"}
    assert np.allclose(case.time, t, rtol=1e-9) and np.allclose(case.channels["lumbar"], lum, rtol=1e-9)
    assert np.allclose(case.channels["head.a"], head_a, rtol=1e-8, atol=1e-12)
    assert len(case.sha256) == 64
    # units by argument, a mapping from model channels to file columns, and contradictions
    q = tmp_path / "plain.csv"
    q.write_text("t,Lumbar Fz\n" + "\n".join(f"{a:.10g},{b / 1e3:.10g}" for a, b in zip(t, lum)) + "\n")
    case = load_reference(q, ref.excitation, channels={"lumbar": "Lumbar Fz"}, units={"lumbar": "kN"})
    assert np.allclose(case.channels["lumbar"], lum, rtol=1e-9)
    with pytest.raises(sbhm.InputError, match="header says 'kN' but units= says 'N'"):
        load_reference(p, ref.excitation, units={"lumbar": "N"})
    r = tmp_path / "head.csv"
    r.write_text("time,head.a\n" + "\n".join(f"{a:.10g},{b:.10g}" for a, b in zip(t, head_a)) + "\n")
    with pytest.raises(sbhm.InputError, match="'head.a' holds acceleration values but its unit is 'kN'; use m/s2 or g"):
        load_reference(r, ref.excitation, units={"head.a": "kN"})
    with pytest.raises(sbhm.InputError, match="unknown unit 'furlong'"):
        load_reference(r, ref.excitation, units={"head.a": "furlong"})
    with pytest.raises(sbhm.InputError, match="units given for 'cervical'"):
        load_reference(r, ref.excitation, units={"cervical": "kN"})
    with pytest.raises(sbhm.InputError, match="has no column 'cervical'; its columns are lumbar \\[kN\\], buttock_N, head.a \\[g\\]"):
        load_reference(p, ref.excitation, channels=["cervical"])
    assert split_header("head.a_m_s2") == ("head.a", "m/s2")
    assert split_header("seat_base") == ("seat_base", None)
    assert split_header("lumbar (kN)") == ("lumbar", "kN")
    assert channel_kind("head.a").target == "node" and channel_kind("lumbar").quantity == "force"


def test_sbhm_timeseries_csv_is_a_valid_reference(tmp_path: Path, default) -> None:  # type: ignore[no-untyped-def]
    res = sbhm.simulate(default, sbhm.upthrow(5.0), duration=0.05, **SOLVER)
    path = res.save(tmp_path / "timeseries.csv")
    case = load_reference(path, sbhm.upthrow(5.0), channels=["lumbar", "head.a", "lumbar.force"])
    assert case.units == {"lumbar": "N", "head.a": "m/s2", "lumbar.force": "N"}
    assert np.allclose(case.channels["head.a"], res.node("head", "a"), rtol=1e-8)
    scores = compare(default, case, **SOLVER)
    assert max(s.nrmse for s in scores) < 1e-7


def test_tension_positive_references_need_the_flag(tmp_path: Path, references) -> None:  # type: ignore[no-untyped-def]
    ref = references[1]
    flipped = ReferenceCase("sae", ref.excitation, ref.time, {"lumbar": -ref.channels["lumbar"]})
    p = flipped.to_csv(tmp_path / "sae.csv")
    with pytest.raises(sbhm.InputError, match="looks tension positive .* tension_positive=True"):
        load_reference(p, ref.excitation)
    case = load_reference(p, ref.excitation, tension_positive=True)
    assert case.tension_positive and np.allclose(case.channels["lumbar"], ref.channels["lumbar"])
    good = ref.select(["lumbar"]).to_csv(tmp_path / "good.csv")
    with pytest.raises(sbhm.InputError, match="compression positive already"):
        load_reference(good, ref.excitation, tension_positive=True)
    assert load_reference(p, ref.excitation, check_sign=False).channels["lumbar"][0] < 0
    # a linear model glued to its seat peaks in tension, but its first excursion is compression: accepted
    br_run = sbhm.simulate(sbhm.load_model("boileau-rakheja-1998", seat=True), sbhm.upthrow(5.0), duration=0.15, **SOLVER)
    assert br_run.peaks()["lumbar"].max_tension_N > br_run.peaks()["lumbar"].max_compression_N
    assert leading_sign(br_run.section("lumbar")) == 1
    br_case = reference_from_result(br_run, sbhm.upthrow(5.0), ["lumbar"], name="br")
    load_reference(br_case.to_csv(tmp_path / "br.csv"), sbhm.upthrow(5.0))


def test_case_specs(tmp_path: Path, references) -> None:  # type: ignore[no-untyped-def]
    path, exc = parse_case("ref5.csv:upthrow:peak_velocity=5,rise_time=0.02")
    assert path == Path("ref5.csv") and exc.label == "upthrow 5 m/s"
    assert np.array_equal(exc.a, sbhm.upthrow(5.0, rise_time=0.02).a)
    assert np.array_equal(parse_case("r.csv:upthrow:7.5")[1].a, sbhm.upthrow(7.5).a)
    assert np.array_equal(parse_case(r"C:\data\r.csv:upthrow")[1].a, sbhm.upthrow().a)
    assert parse_case(r"C:\data\r.csv:upthrow")[0] == Path(r"C:\data\r.csv")
    assert parse_case("r.csv:halfsine:peak=100,duration=0.01")[1].peak == 100.0
    floor = tmp_path / "floor.csv"
    floor.write_text("time,a\n0,0\n0.01,50\n0.02,0\n0.1,0\n")
    p, exc = parse_case(f"ref.csv:csv:{floor},quantity=acceleration", base_dir=tmp_path)
    assert p == tmp_path / "ref.csv" and exc.label == "acceleration record"
    ref = references[0].select(["lumbar"])
    ref.to_csv(tmp_path / "ref5.csv")
    case = load_case("ref5.csv:upthrow:peak_velocity=5", base_dir=tmp_path)
    assert case.excitation_spec == "upthrow:peak_velocity=5"
    assert case.describe()["excitation"]["t_s"] == sbhm.upthrow(5.0).t.tolist()
    case = load_case(f"ref5.csv:csv:{floor}", base_dir=tmp_path, check_sign=False)
    assert list(case.excitation_files.values())[0] == __import__("hashlib").sha256(floor.read_bytes()).hexdigest()
    for bad, match in (
        ("ref.csv", "must be REFERENCE"),
        ("ref.csv:shake", "name the excitation"),
        ("ref.csv:upthrow:speed=5", "unknown key 'speed'"),
        ("ref.csv:upthrow:peak_velocity=fast", "must be a number"),
        ("ref.csv:halfsine:peak=3", "needs duration"),
        ("ref.csv:csv:missing.csv", "does not exist"),
    ):
        with pytest.raises(sbhm.InputError, match=match):
            parse_case(bad, base_dir=tmp_path)


def test_named_case_specs_and_unique_default_names(tmp_path: Path, references) -> None:  # type: ignore[no-untyped-def]
    # issue 11: two references written by `simulate --out` are both timeseries.csv and collided
    ref = references[0].select(["lumbar"])
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        ref.to_csv(tmp_path / folder / "timeseries.csv")
    spec = parse_case_spec("five=a/timeseries.csv:upthrow:5", base_dir=tmp_path)
    assert spec.name == "five" and spec.reference == tmp_path / "a" / "timeseries.csv"
    assert spec.excitation.to_spec() == "upthrow:peak_velocity=5"
    assert parse_case_spec(r"C:\data\r.csv:upthrow").name is None  # a drive letter is no name
    assert parse_case_spec("r=1.csv:upthrow").reference == Path("1.csv")
    cases = load_cases(["a/timeseries.csv:upthrow:5", "b/timeseries.csv:upthrow:5"], base_dir=tmp_path)
    assert [c.name for c in cases] == ["a/timeseries", "b/timeseries"]
    cases = load_cases(["five=a/timeseries.csv:upthrow:5", "b/timeseries.csv:upthrow:5", "b/timeseries.csv:upthrow:5"],
                       base_dir=tmp_path)
    assert [c.name for c in cases] == ["five", "timeseries", "timeseries #2"]
    assert cases[0].excitation_spec == "upthrow:peak_velocity=5" and cases[0].source == tmp_path / "a" / "timeseries.csv"
    assert default_names(["x/ref.csv", "y/ref.csv", "z/other.csv"]) == ["x/ref", "y/ref", "other"]
    assert default_names(["ref.csv"], taken=["ref"])[0].endswith("/ref")
    with pytest.raises(sbhm.InputError, match="two reference cases are named 'x'"):
        load_cases(["x=a/timeseries.csv:upthrow:5", "x=b/timeseries.csv:upthrow:5"], base_dir=tmp_path)
    with pytest.raises(sbhm.InputError, match="must be REFERENCE.csv:EXCITATION or NAME=REFERENCE.csv:EXCITATION"):
        parse_case_spec("five=a/timeseries.csv")
    with pytest.raises(sbhm.InputError, match=r"case a/timeseries.csv: excitation 'sine:amplitude=1': sine needs frequency="):
        parse_case_spec("a/timeseries.csv:sine:amplitude=1", base_dir=tmp_path)
    sine_case = parse_case_spec("a/timeseries.csv:sine:amplitude=1,frequency=4", base_dir=tmp_path)
    assert sine_case.excitation.excitation == sbhm.sine(1.0, 4.0)


def test_case_files_in_toml(tmp_path: Path, references) -> None:  # type: ignore[no-untyped-def]
    references[0].to_csv(tmp_path / "ref5.csv")
    (tmp_path / "sub").mkdir()
    references[1].to_csv(tmp_path / "sub" / "ref5.csv")
    toml = tmp_path / "cases.toml"
    toml.write_text(
        '[[case]]\nspec = "ref5.csv:upthrow:peak_velocity=5"\nchannels = ["lumbar"]\n\n'
        '[[case]]\nreference = "sub/ref5.csv"\nexcitation = { kind = "upthrow", peak_velocity = 10 }\n'
        'units = { lumbar = "N" }\n'
    )
    specs = read_cases_toml(toml)
    assert [s.name for s in specs] == [None, None] and specs[0].channels == ["lumbar"]
    cases = load_cases_toml(toml)
    assert [c.name for c in cases] == [f"{tmp_path.name}/ref5", "sub/ref5"]
    assert list(cases[0].channels) == ["lumbar"] and list(cases[1].channels) == ["lumbar", "buttock"]
    assert cases[1].excitation_spec == "upthrow:peak_velocity=10"
    np.testing.assert_array_equal(cases[1].excitation.a, sbhm.upthrow(10.0).a)
    for body, match in (
        ('[[case]]\nspec = "ref5.csv:upthrow"\nexcitation = "none"\n', "either spec or reference and excitation"),
        ('[[case]]\nreference = "ref5.csv"\n', "has no spec"),
        ('[[case]]\nfile = 3\n', "unknown key 'file'"),
        ('[[case]]\nspec = "ref5.csv:upthrow"\ntension_positive = "yes"\n', "tension_positive must be true or false"),
        ('[[case]]\nreference = "ref5.csv"\nexcitation = { kind = "halfsine", peak = 3 }\n', "halfsine needs duration="),
        ('case = 3\n', "needs at least one"),
    ):
        toml.write_text(body)
        with pytest.raises(sbhm.InputError, match=match):
            load_cases_toml(toml)


def test_constraint_report_covers_every_fitted_element(clean_fit, default) -> None:  # type: ignore[no-untyped-def]
    cal, _ = clean_fit
    assert set(cal.constraints) == set(FITTED)
    again = check_constraints(cal.model, default, FITTED)
    assert again == cal.constraints
    assert cal.to_dict()["parameters"][0]["name"] == "lumbar.k_ratio[3]"
    json.dumps(cal.to_dict())


def test_plot_shows_reference_start_fitted_and_the_linear_model(clean_fit) -> None:  # type: ignore[no-untyped-def]
    cal, _ = clean_fit
    fig = cal.plot(linear_model=sbhm.load_model("boileau-rakheja-1998", seat=True))
    assert len(fig.axes) == len(cal.scores)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert labels[0] == "reference" and [lab.split(" ")[0] for lab in labels[1:]] == ["linear", "start", "fitted"]


def test_refine_table_adds_knots_without_changing_the_characteristic(default) -> None:  # type: ignore[no-untyped-def]
    d_l = default.element("lumbar").law.spring.deflection[2]
    finer = refine_table(default, "lumbar", [1.5 * d_l, 3 * d_l, 12 * d_l])
    old, new = default.element("lumbar").law.spring, finer.element("lumbar").law.spring
    assert len(new.deflection) == len(old.deflection) + 3
    d = np.linspace(-0.02, 0.12, 701)
    assert np.allclose([new.force(x) for x in d], [old.force(x) for x in d], rtol=1e-12, atol=1e-9)
    assert len(Parametrisation(finer, ["lumbar"]).parameters) == 6
    with pytest.raises(sbhm.InputError, match="inside the linear range"):
        refine_table(default, "lumbar", [0.5 * d_l])


def test_fit_with_free_linear_range_literature_bounds_and_damping(default, references) -> None:  # type: ignore[no-untyped-def]
    cal = fit(default, references[1].select(["lumbar"]), elements=["lumbar"], damping=["lumbar", "cervical"],
              free_linear=True, literature_bounds=True, **SOLVER)
    values = cal.parameter_values()
    assert 100e3 <= values["lumbar.linear_scale"] * 162_800 <= 300e3
    assert 500.0 <= values["lumbar.damping"] <= 4000.0 and 500.0 <= values["cervical.damping"] <= 4000.0
    assert cal.model.element("cervical").law.damping == values["cervical.damping"]
    c = cal.constraints["lumbar"]
    assert c["monotonic"] and c["linear_R"] > 0.9998
    assert c["linear_slope_N_m"] == pytest.approx(values["lumbar.linear_scale"] * 162_800, rel=1e-9)
    assert cal.cost < cal.initial_cost
    assert any("cervical.damping started at 400" in w for w in cal.warnings)
    assert cal.settings["literature_source"].startswith("source paper")
