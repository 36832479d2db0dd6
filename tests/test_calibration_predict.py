"""Calibration that predicts: an out-of-family dummy, knots where the cases reach, peak terms,
peak targets, validation and leave-one-out cross-validation.

The hidden dummy is an SBHM whose buttock, lumbar and cervical characteristics follow smooth
curves of their own, ``k / k_lin = 1 + a (delta / delta_L - 1)^p`` beyond the linear range
(a, p = 0.5, 1.8; 0.9, 1.5; 0.6, 1.3), tabulated on 17 knots spaced geometrically from
``delta_L`` to ``14 delta_L`` (none at the default tables' ``2, 4, 8 delta_L`` but the first),
with other damping (buttock x1.2, lumbar x0.75, cervical x1.6). It is fitted from the default
SBHM tables at 5 and 10 m/s with its lumbar and cervical forces and predicts an unseen 7.5 m/s
upthrow and an unseen half-sine pulse (400 m/s², 30 ms). Stated tolerances (the issue's):
unseen lumbar and cervical compression peaks within 2 % (seen: 0.58 % at most), fitted-case
peaks within 0.5 % (seen: 0.01 %); the default tables miss the unseen peaks by 6-17 %.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import sbhm
from sbhm.calibration import (
    Parametrisation,
    ReferenceCase,
    TargetCase,
    auto_knots,
    compare,
    compare_targets,
    fit,
    is_monotonic,
    linear_block,
    linearity,
    load_cases_toml,
    reach_of,
    reference_from_result,
)
from sbhm.calibration.knots import linear_ranges
from sbhm.calibration.objective import Objective, crest_near, peak_fit, peak_of
from sbhm.elements import Contact, TabulatedStiffness
from sbhm.library import boileau_rakheja_1998 as br

WINDOW = 0.12
ELEMENTS = ("seat_base", "buttock", "lumbar", "thoracic", "cervical")
CURVES = {"buttock": (0.5, 1.8), "lumbar": (0.9, 1.5), "cervical": (0.6, 1.3)}
DAMPING = {"buttock": 1.2, "lumbar": 0.75, "cervical": 1.6}
RATIOS = tuple(float(r) for r in np.geomspace(1.0, 14.0, 17))
BR_K = {name: k for name, _, _, k, _, _ in br.SEGMENTS}


def out_of_family(model: sbhm.Model) -> sbhm.Model:
    """The hidden dummy (module docstring)."""
    for name, (a, p) in CURVES.items():
        el = model.element(name)
        spring = el.law.spring
        lo, hi = linear_block(spring, name)
        d_l, k_l = spring.deflection[hi], spring.stiffness[hi]
        xs = tuple(spring.deflection[: hi + 1]) + tuple(r * d_l for r in RATIOS[1:])
        ks = tuple(spring.stiffness[: hi + 1]) + tuple(k_l * (1 + a * (r - 1) ** p) for r in RATIOS[1:])
        law = dataclasses.replace(el.law, spring=TabulatedStiffness(xs, ks), damping=el.law.damping * DAMPING[name])
        model = model.with_element(dataclasses.replace(el, law=law))
    return model.replace(name="dummy")


@pytest.fixture(scope="module")
def default() -> sbhm.Model:
    return sbhm.load_model("sbhm")


@pytest.fixture(scope="module")
def dummy(default: sbhm.Model) -> sbhm.Model:
    return out_of_family(default)


@pytest.fixture(scope="module")
def dummy_cases(dummy: sbhm.Model) -> dict[str, ReferenceCase]:
    motions = {"v5": sbhm.upthrow(5.0), "v10": sbhm.upthrow(10.0), "v7.5": sbhm.upthrow(7.5),
               "halfsine": sbhm.half_sine(400.0, 0.03)}
    return {k: reference_from_result(sbhm.simulate(dummy, e, duration=WINDOW), e, ["lumbar", "cervical"], name=k)
            for k, e in motions.items()}


@pytest.fixture(scope="module")
def predicted(default, dummy_cases):  # type: ignore[no-untyped-def]
    """The default fit (knots where the cases reach, peak terms, roughness penalty), damping
    fitted too (the dummy's differs), validated on the unseen cases."""
    return fit(default, [dummy_cases["v5"], dummy_cases["v10"]], damping=ELEMENTS,
               validate=[dummy_cases["v7.5"], dummy_cases["halfsine"]])


# --------------------------------------------------------------------------- the out-of-family dummy


def test_the_dummy_is_out_of_family(default, dummy) -> None:  # type: ignore[no-untyped-def]
    for name in CURVES:
        knots, own = set(dummy.element(name).law.spring.deflection), default.element(name).law.spring.deflection
        assert len(knots - set(own)) >= 15, name  # bends elsewhere than the default knots
        assert dummy.element(name).law.damping != default.element(name).law.damping


def test_fit_of_an_out_of_family_dummy_predicts_unseen_cases(predicted, default) -> None:  # type: ignore[no-untyped-def]
    cal = predicted
    assert cal.success, cal.message
    assert cal.settings["knots"] == "auto" and cal.settings["peak_weight"] > 0 and cal.settings["smoothing"] > 0
    assert set(cal.knots_placed) == set(ELEMENTS)
    # fitted cases: compression peaks within 0.5 %
    assert {(s.case, s.channel) for s in cal.scores} == {(c, ch) for c in ("v5", "v10") for ch in ("lumbar", "cervical")}
    for s in cal.scores:
        assert s.peak_reference > 0, (s.case, s.channel)  # the compared extreme is the compression peak
        assert abs(s.peak_error_relative) <= 0.005, (s.case, s.channel, s.peak_error_relative)
    # unseen intermediate velocity and unseen excitation shape: within 2 %
    v = cal.validation
    assert v is not None and {s.case for s in v.scores} == {"v7.5", "halfsine"}
    for s in v.scores:
        assert s.peak_reference > 0
        assert abs(s.peak_error_relative) <= 0.02, (s.case, s.channel, s.peak_error_relative)
    assert v.passed and "within the tolerances" in v.message() and v.message() in cal.message
    # the test is about something: the default tables miss the unseen peaks
    assert max(abs(s.peak_error_relative) for s in v.initial_scores) > 0.05
    # guarantees kept: monotonic force, the linear range linear at the Boileau-Rakheja slope, laws kept
    for name in ELEMENTS:
        spring = cal.model.element(name).law.spring
        xs = np.asarray(spring.deflection)
        span = xs[-1] - xs[0]
        assert is_monotonic(spring, xs[0] - span, xs[-1] + span), name
        c = cal.constraints[name]
        assert c["monotonic"] and c["law_kept"] and c["linear_R"] > 0.9998, name
        if name in BR_K:
            assert c["linear_slope_N_m"] == pytest.approx(BR_K[name], rel=1e-9)
    assert isinstance(cal.model.element("buttock").law, Contact)
    # the report: validation scores with their ISO/TS 18571 ratings, JSON-ready
    data = json.loads(json.dumps(cal.to_dict()))
    assert data["validation"]["passed"] is True and len(data["validation"]["scores"]) == 4
    assert all("iso18571" in s for s in data["validation"]["scores"])
    assert data["cross_validation"] is None
    assert data["cost_parts"]["peak"] > 0 and data["cost_parts"]["roughness"] > 0


# --------------------------------------------------------------------------- knots and guarantees


def test_knots_are_placed_where_the_cases_reach(default) -> None:  # type: ignore[no-untyped-def]
    reach = {"lumbar": (0.032, 0.0), "cervical": (0.0028, 0.0015), "thoracic": (0.004, 0.0)}
    model, placed = auto_knots(default, reach, count=6, margin=1.5)
    lum0, lum = default.element("lumbar").law.spring, model.element("lumbar").law.spring
    d_l = lum0.deflection[-4]
    new = [x for x in lum.deflection if d_l < x <= 1.5 * 0.032 + 1e-12]
    assert np.allclose(new, np.linspace(d_l, 0.048, 7)[1:]) and placed["lumbar"] == pytest.approx(new)
    # the far knot (8 delta_L = 61 mm, beyond 1.5 x the reach) is kept; the linear range is untouched
    assert lum.deflection[-1] == lum0.deflection[-1] and lum.stiffness[-1] == lum0.stiffness[-1]
    assert lum.deflection[: 3] == lum0.deflection[: 3] and lum.stiffness[: 3] == lum0.stiffness[: 3]
    # the characteristic is sampled: equal at every new knot
    for x in lum.deflection:
        assert lum.force(x) == pytest.approx(lum0.force(x), rel=1e-12)
    # a bilateral table reached in tension gets knots on its tension side too, the linear range kept
    cerv = model.element("cervical").law.spring
    d_c = default.element("cervical").law.spring.deflection[-4]
    assert sum(1 for x in cerv.deflection if x < -d_c) == 6 and min(cerv.deflection) == pytest.approx(-1.5 * 0.0015)
    # a side not reached beyond its linear range keeps its knots (thoracic: 4 mm < delta_L = 5.4 mm)
    assert "thoracic" not in placed and model.element("thoracic") == default.element("thoracic")


def test_default_parametrisation_keeps_the_guarantees_at_random_points(default) -> None:  # type: ignore[no-untyped-def]
    """Knots placed on both sides (the new tension knots continue the linear stiffness, yet
    they are unknowns, not part of the fixed range), damping free: every point of the box
    is a non-decreasing force everywhere, the linear range exactly linear at its slope."""
    runs = [sbhm.simulate(default, sbhm.upthrow(10.0), duration=0.1, output_dt=None)]
    ranges = linear_ranges(default, ELEMENTS)
    model, placed = auto_knots(default, reach_of(runs, ELEMENTS), ranges=ranges)
    assert any(x < 0 for x in placed["seat_base"]) and any(x < 0 for x in placed["cervical"])
    par = Parametrisation(model, ELEMENTS, ELEMENTS, linear_ranges=ranges)
    assert sum(p.deflection is not None and p.deflection < 0 for p in par.parameters) >= 16
    rng = np.random.default_rng(15)
    for trial in range(30):
        u = rng.random(par.x0.size) ** (3 if trial % 2 else 1)
        x = par.lower + u * (np.minimum(par.upper, 20.0) - par.lower)
        m = par.model_at(par.lower if trial == 0 else x)
        for name in ELEMENTS:
            spring = m.element(name).law.spring
            xs = np.asarray(spring.deflection)
            span = xs[-1] - xs[0]
            assert is_monotonic(spring, xs[0] - 2 * span, xs[-1] + 2 * span), (trial, name)
            a, b = ranges[name]
            r, slope = linearity(spring, a, b)
            k_lin = default.element(name).law.spring.stiffness[linear_block(default.element(name).law.spring)[1]]
            assert r > 0.9998 and slope == pytest.approx(k_lin, rel=1e-9), (trial, name)
            assert type(m.element(name).law) is type(default.element(name).law)
        assert np.all(par.roughness(x) == par.roughness(x))  # finite
    # the ratio bound stays tight on the placed knots: just below it the force falls
    p = next(q for q in par.parameters if q.name.startswith("lumbar.k_ratio") and q.lower > 0.5)
    x = par.x0.copy()
    x[par.names.index(p.name)] = 0.9 * p.lower
    spring = par.model_at(x).element("lumbar").law.spring
    assert not is_monotonic(spring, 0.0, spring.deflection[-1])


# --------------------------------------------------------------------------- peak terms


def test_peak_estimates_and_residuals() -> None:
    t = np.linspace(0.0, 0.05, 501)
    y = np.maximum(0.0, 1000.0 - 4e6 * (t - 0.02137) ** 2)  # a parabolic top, its vertex between samples
    k = int(np.argmax(y))
    value, time = peak_fit(t, y, k, 0.002)
    assert value == pytest.approx(1000.0, rel=1e-12) and time == pytest.approx(0.02137, abs=1e-12)
    # noise averages out over the window, where the largest sample overstates the peak
    noisy = y + 20.0 * np.random.default_rng(1).standard_normal(t.size)
    v_noisy, _ = peak_fit(t, noisy, int(np.argmax(noisy)), 0.004)
    assert abs(v_noisy - 1000.0) < 0.5 * abs(noisy.max() - 1000.0)
    # the crest nearest the reference time, not the highest of two nearly equal crests
    two = np.exp(-((t - 0.015) / 0.002) ** 2) + 1.01 * np.exp(-((t - 0.030) / 0.002) ** 2)
    assert abs(t[crest_near(t, two, (0, t.size), 0.016)] - 0.015) < 1e-4
    # the peak residuals are the relative value and time errors (weight 1)
    ref = ReferenceCase("r", sbhm.upthrow(5.0), t, {"lumbar": y})
    pk = peak_of(t, y)
    class Scaled:  # a runner whose run reproduces the reference scaled by 1.01
        def sampled(self, result: object, case: object, channel: str) -> np.ndarray:
            return 1.01 * y

    obj = Objective([ref], Scaled(), None, 1.0)  # type: ignore[arg-type]
    assert [b.kind for b in obj.blocks] == ["history", "peak"]
    r = obj.residuals([None])
    assert r[-2] == pytest.approx(0.01, rel=1e-9) and r[-1] == pytest.approx(0.0, abs=1e-9)
    assert pk.scale > 0 and pk.value == pytest.approx(1000.0)


# --------------------------------------------------------------------------- peak targets


def _stiffer_lumbar(model: sbhm.Model, factor: float) -> sbhm.Model:
    el = model.element("lumbar")
    spring = el.law.spring
    lo, hi = linear_block(spring, "lumbar")
    k = [v * factor if j > hi else v for j, v in enumerate(spring.stiffness)]
    return model.with_element(dataclasses.replace(el, law=dataclasses.replace(el.law, spring=TabulatedStiffness(spring.deflection, tuple(k)))))


def test_peak_targets_recover_a_known_models_peaks(default, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    known = _stiffer_lumbar(default, 1.5)
    motions = {"five": "upthrow:peak_velocity=5", "ten": "upthrow:peak_velocity=10", "pulse": "halfsine:peak=300,duration=0.04"}
    from sbhm.excitation_spec import parse

    lines = []
    truth = {}
    for name, spec in motions.items():
        res = sbhm.simulate(known, parse(spec).excitation, duration=0.15, output_dt=None)
        truth[name] = {ch: res.peaks()[ch].max_compression_N for ch in ("lumbar", "cervical")}
        lines += ["[[case]]", f'name = "{name}"', f'excitation = "{spec}"', "duration = 0.15",
                  f'targets = {{ "lumbar.max_compression_N" = {truth[name]["lumbar"]!r}, '
                  f'"cervical.max_compression_N" = {truth[name]["cervical"]!r} }}', ""]
    toml = tmp_path / "targets.toml"
    toml.write_text("\n".join(lines))
    cases = load_cases_toml(toml)
    assert all(isinstance(c, TargetCase) for c in cases) and [c.name for c in cases] == list(motions)
    assert cases[0].duration == 0.15 and cases[0].excitation_spec == "upthrow:peak_velocity=5"
    start = compare_targets(default, cases)
    assert max(abs(s.error_relative) for s in start) > 0.04  # the start is off by 4.9 % (seen)
    cal = fit(default, cases, elements=["lumbar"])
    assert cal.success, cal.message
    assert cal.scores == () and len(cal.target_scores) == 6
    for s in cal.target_scores:
        assert abs(s.error_relative) <= 0.005, (s.case, s.key, s.error_relative)
        assert s.target == pytest.approx(truth[s.case][s.key.split(".")[0]])
    json.dumps(cal.to_dict())
    # and mixed with a history case (the 10 m/s lumbar history of the known model)
    hist = reference_from_result(sbhm.simulate(known, sbhm.upthrow(10.0), duration=0.1), sbhm.upthrow(10.0), ["lumbar"], name="hist")
    mixed = fit(default, [hist, cases[0], cases[2]], elements=["lumbar"])
    assert mixed.success, mixed.message
    assert [s.case for s in mixed.scores] == ["hist"] and {s.case for s in mixed.target_scores} == {"five", "pulse"}
    assert all(abs(s.error_relative) <= 0.005 for s in mixed.target_scores)
    assert abs(mixed.scores[0].peak_error_relative) <= 0.005


def test_target_cases_refuse_bad_input(default, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    toml = tmp_path / "t.toml"
    for body, match in (
        ('[[case]]\nexcitation = "upthrow:5"\ntargets = { "lumbar.peak" = 1.0 }\n', "'lumbar.peak' is no peak column"),
        ('[[case]]\nexcitation = "upthrow:5"\ntargets = { "lumbar.max_compression_N" = 0.0 }\n', "must be a finite non-zero number"),
        ('[[case]]\nexcitation = "upthrow:5"\ntargets = { "lumbar.max_compression_N" = "big" }\n', r"must be a number \[N\]"),
        ('[[case]]\ntargets = { "lumbar.max_compression_N" = 7.0 }\n', "needs an excitation"),
        ('[[case]]\nexcitation = "upthrow:5"\nreference = "r.csv"\ntargets = { "lumbar.max_compression_N" = 7.0 }\n', "not reference"),
        ('[[case]]\nexcitation = "upthrow:5"\ntargets = { "lumbar.max_compression_N" = 7.0 }\nduration = -1\n', "duration must be"),
        ('[[case]]\nexcitation = "sine:amplitude=1,frequency=2"\ntargets = { "lumbar.max_compression_N" = 7.0 }\n', "needs duration"),
        ('[[case]]\nspec = "r.csv:upthrow"\nduration = 0.1\n', "duration is for target cases"),
    ):
        toml.write_text(body)
        with pytest.raises(sbhm.InputError, match=match):
            load_cases_toml(toml)
    toml.write_text('[[case]]\nexcitation = "upthrow:5"\ntargets = { "neck.max_compression_N" = 7.0 }\n')
    (case,) = load_cases_toml(toml)
    assert case.name == "targets-upthrow" and case.duration == pytest.approx(0.075 + 0.1)
    with pytest.raises(sbhm.InputError, match="has no peak column 'neck.max_compression_N'"):
        fit(default, case)
    toml.write_text('[[case]]\nexcitation = "upthrow:5"\ntargets = { "cervical.max_compression_N" = 7.0 }\n')
    with pytest.raises(sbhm.InputError, match="score it with compare_targets"):
        compare(default, load_cases_toml(toml))


# --------------------------------------------------------------------------- validation and cross-validation


LUMBAR_ONLY = {"elements": ["lumbar"], "knots": 3, "solver": "rk4", "dt": 1e-4}


@pytest.fixture(scope="module")
def lumbar_cases(default) -> list[ReferenceCase]:  # type: ignore[no-untyped-def]
    known = _stiffer_lumbar(default, 1.4)
    return [reference_from_result(sbhm.simulate(known, sbhm.upthrow(v), duration=0.08, solver="rk4", dt=1e-4),
                                  sbhm.upthrow(v), ["lumbar"], name=f"v{v:g}") for v in (5.0, 7.5, 10.0)]


def test_leave_one_out_reports_the_error_of_the_actual_prediction(default, lumbar_cases) -> None:  # type: ignore[no-untyped-def]
    seen = []
    cal = fit(default, lumbar_cases, cross_validate=True, progress=seen.append, **LUMBAR_ONLY)
    cv = cal.cross_validation
    assert cv is not None and cv.kind == "cross-validation"
    assert [f.held_out for f in cv.folds] == ["v5", "v7.5", "v10"]
    assert {(p.fold, p.folds) for p in seen if p.folds} == {(1, 3), (2, 3), (3, 3)}
    for i, held in enumerate(lumbar_cases):
        others = lumbar_cases[:i] + lumbar_cases[i + 1:]
        alone = fit(default, others, **LUMBAR_ONLY)
        (actual,) = compare(alone.model, held, solver="rk4", dt=1e-4)
        (reported,) = [s for s in cv.scores if s.case == held.name]
        assert reported.peak_simulated == actual.peak_simulated and reported.nrmse == actual.nrmse
        assert reported.peak_error_relative == actual.peak_error_relative
        assert cv.folds[i].cost == alone.cost
    errors = [s.peak_error_relative for s in cv.scores]
    assert cv.worst_peak_error[0] == max(errors, key=abs)
    assert cv.rms_peak_error == pytest.approx(float(np.sqrt(np.mean(np.square(errors)))))
    assert cv.passed == (max(abs(e) for e in errors) <= 0.02 and max(s.nrmse for s in cv.scores) <= 0.10)
    assert "cross-validation (leave one case out, 3 folds)" in cal.message and f"{cv.worst_peak_error[0]:+.2%}" in cal.message
    assert cal.to_dict()["cross_validation"]["folds"][2]["held_out"] == "v10"
    with pytest.raises(sbhm.InputError, match="cross_validate needs two cases or more"):
        fit(default, lumbar_cases[:1], cross_validate=True, **LUMBAR_ONLY)


def test_validation_says_plainly_when_its_error_exceeds_the_tolerance(default, lumbar_cases) -> None:  # type: ignore[no-untyped-def]
    off = lumbar_cases[1]
    wrong = ReferenceCase("v7.5 x1.1", off.excitation, off.time, {"lumbar": 1.1 * off.channels["lumbar"]})
    cal = fit(default, [lumbar_cases[0], lumbar_cases[2]], validate=[wrong], **LUMBAR_ONLY)
    v = cal.validation
    assert v is not None and not v.passed
    err = v.scores[0].peak_error_relative
    assert err < -0.05
    assert "EXCEEDS the tolerance" in cal.message and f"peak error {abs(err):.2%} > 2.00%" in cal.message
    assert cal.success  # the fit itself is fine; the verdict on prediction is apart
    d = cal.to_dict()["validation"]
    assert d["passed"] is False and d["worst_peak_case"] == "v7.5 x1.1" and d["worst_peak_error_relative"] == err
    with pytest.raises(sbhm.InputError, match="has the name of a fitted case"):
        fit(default, lumbar_cases[:2], validate=[lumbar_cases[0]], **LUMBAR_ONLY)
