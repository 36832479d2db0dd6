"""simulate_batch equals single runs, number for number."""

from __future__ import annotations

import numpy as np
import pytest

import sbhm
from sbhm.batch import PEAK_FIELDS


def _seat_variants(stiffnesses: list[float]) -> list[sbhm.Model]:
    return [sbhm.load_model("boileau-rakheja-1998", seat=sbhm.Seat(stiffness=k)) for k in stiffnesses]


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_batch_equals_single_runs_bit_for_bit(solver: str) -> None:
    models = _seat_variants([5e5, 1e6, 2e6])
    excitations = [sbhm.upthrow(peak_velocity=v) for v in (5.0, 7.5, 10.0)]
    table = sbhm.simulate_batch(models, excitations, duration=0.1, solver=solver)
    assert list(table.index) == [0, 1, 2]
    for i, (m, e) in enumerate(zip(models, excitations)):
        peaks = sbhm.simulate(m, e, duration=0.1, solver=solver, output_dt=None).peaks()
        for name, peak in peaks.items():
            assert table.loc[i, f"{name}.max_compression_N"] == peak.max_compression_N
            assert table.loc[i, f"{name}.t_max_compression_s"] == peak.t_max_compression_s
            assert table.loc[i, f"{name}.max_tension_N"] == peak.max_tension_N
            assert table.loc[i, f"{name}.initial_N"] == peak.initial_N


def test_batch_broadcasts_mixed_excitations_and_one_model() -> None:
    model = sbhm.load_model("sbhm")
    excitations = [sbhm.upthrow(peak_velocity=5.0), sbhm.half_sine(200.0, 0.01), sbhm.sine(3.0, 4.0), sbhm.no_motion()]
    table = sbhm.simulate_batch(model, excitations, duration=0.05, settle=0.02, workers=1)
    for i, e in enumerate(excitations):
        single = sbhm.simulate(model, e, duration=0.05, settle=0.02, output_dt=None)
        got = table.loc[i, [f"lumbar.{f}" for f in PEAK_FIELDS]].to_numpy()
        np.testing.assert_array_equal(got, single.peak_array[:, len(model.elements) + 2])


def test_batch_refuses_mixed_structures_and_bad_lengths() -> None:
    br = sbhm.load_model("boileau-rakheja-1998", seat=True)
    ws = sbhm.load_model("wan-schimmels-1995", seat=True)
    with pytest.raises(sbhm.InputError, match="differs in structure"):
        sbhm.simulate_batch([br, ws], sbhm.upthrow(), duration=0.01)
    with pytest.raises(sbhm.InputError, match="expected 1 or 3"):
        sbhm.simulate_batch(_seat_variants([1e6, 2e6, 3e6]), [sbhm.upthrow()] * 2, duration=0.01)
    with pytest.raises(sbhm.InputError, match="solver must be one of euler, rk4, adaptive"):
        sbhm.simulate_batch(br, sbhm.upthrow(), solver="implicit")  # type: ignore[arg-type]


def test_variants_equal_single_runs_of_the_same_parameters() -> None:
    # Variants are written into the kernel arrays directly; model_at(i) builds the same
    # parameters as a Model. Only the static start differs (compiled Newton vs scipy),
    # at round-off, so peaks agree to 1e-12 relative (the bound).
    model = sbhm.load_model("sbhm")
    variants = sbhm.model_variants(
        model,
        {
            "seat_base.damping": [1500.0, 2000.0, 3000.0],
            "head.mass": [4.5, 5.31, 6.0],
            "lumbar.table_scale": [0.8, 1.0, 1.3],
            "buttock.damping": [1000.0, 2064.0, 3000.0],
        },
    )
    assert variants.runs == 3
    table = sbhm.simulate_batch(variants, sbhm.upthrow(peak_velocity=8.0), duration=0.1, solver="euler")
    for i in range(3):
        single = sbhm.simulate(variants.model_at(i), sbhm.upthrow(peak_velocity=8.0), duration=0.1, solver="euler", output_dt=None)
        for name, peak in single.peaks().items():
            assert table.loc[i, f"{name}.max_compression_N"] == pytest.approx(peak.max_compression_N, rel=1e-12)
            assert table.loc[i, f"{name}.max_tension_N"] == pytest.approx(peak.max_tension_N, rel=1e-12, abs=1e-9)
            assert table.loc[i, f"{name}.initial_N"] == pytest.approx(peak.initial_N, rel=1e-12)
            assert table.loc[i, f"{name}.t_max_compression_s"] == pytest.approx(peak.t_max_compression_s, abs=1e-12)
    # the parameters reached the runs: a heavier head loads the cervical section more at rest
    assert table["cervical.initial_N"].is_monotonic_increasing


def test_variants_absorber_parameters_and_settle() -> None:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True).with_element(
        sbhm.Element("seat_base", "base", "seat", sbhm.CrushAbsorber(1e6, 8000.0, 0.05, 1e8))
    )
    variants = sbhm.model_variants(model, {"seat_base.crush_force": [5000.0, 8000.0, 1e5], "seat_base.stroke": [0.5, 0.5, 0.05]})
    table = sbhm.simulate_batch(variants, sbhm.upthrow(), duration=0.1, settle=0.2)
    for i in range(3):
        single = sbhm.simulate(variants.model_at(i), sbhm.upthrow(), duration=0.1, settle=0.2, output_dt=None)
        assert table.loc[i, "lumbar.max_compression_N"] == pytest.approx(single.peaks()["lumbar"].max_compression_N, rel=1e-12)
    # with a long stroke (no bottoming, no damping) the seat base carries exactly the
    # crush force while crushing; a crush force above the load never crushes
    assert table.loc[0, "seat_base.max_compression_N"] == pytest.approx(5000.0, rel=1e-9)
    assert table.loc[1, "seat_base.max_compression_N"] == pytest.approx(8000.0, rel=1e-9)
    assert table.loc[2, "seat_base.max_compression_N"] > 8000.0


@pytest.mark.parametrize(
    "parameters,message",
    [
        ({"seat_base.k": [1.0]}, "has no parameter 'k'"),  # sbhm seat base is tabulated
        ({"knee.mass": [1.0]}, "no free node 'knee'"),
        ({"head.mass": [0.0]}, "must be > 0 kg"),
        ({"lumbar.damping": [float("nan")]}, "must be finite"),
        ({"lumbar.gap": [0.0]}, "has no parameter 'gap'"),
        ({"lumbar.colour": [1.0]}, "has no parameter 'colour'; it has damping, table_scale"),
        ({"lumbar.damping": [1.0, 2.0], "head.mass": [5.0]}, "same number"),
        ({}, "at least one column"),
    ],
)
def test_variants_refuse_bad_parameters(parameters: dict, message: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(sbhm.InputError, match=message):
        sbhm.model_variants(sbhm.load_model("sbhm"), parameters)


def test_variants_stability_and_equilibrium_checked_per_run() -> None:
    model = sbhm.load_model("boileau-rakheja-1998", seat=True)
    stiff = sbhm.model_variants(model, {"seat_base.k": [1e6, 1e12]})
    with pytest.raises(sbhm.InputError, match="run 1 of the variants"):
        sbhm.simulate_batch(stiff, sbhm.upthrow(), duration=0.01, solver="euler")


@pytest.mark.parametrize("kind", ["models", "variants"])
def test_adaptive_batch_equals_single_adaptive_runs(kind: str) -> None:
    # Each run of the adaptive batch takes its own steps, as sbhm.simulate does alone: the
    # same peaks and deflection ranges bit for bit for Model lists; variants start from the
    # compiled static Newton solve (round-off, see above), so 1e-9 relative there.
    model = sbhm.load_model("sbhm", headroom=0.05)
    excitations = [sbhm.upthrow(5.0), sbhm.upthrow(10.0), sbhm.half_sine(150.0, 0.02)]
    dampings = [1000.0, 2000.0, 4000.0]
    variants = sbhm.model_variants(model, {"seat_base.damping": dampings})
    models = [variants.model_at(i) for i in range(3)]
    table = sbhm.simulate_batch(models if kind == "models" else variants, excitations, duration=0.2, solver="adaptive")
    assert list(table["status"]) == ["ok"] * 3
    for i, (m, e) in enumerate(zip(models, excitations)):
        single = sbhm.simulate(m, e, duration=0.2, solver="adaptive", output_dt=None)
        for name, peak in single.peaks().items():
            for field in PEAK_FIELDS:
                got, want = table.loc[i, f"{name}.{field}"], getattr(peak, field)
                if kind == "models":
                    assert got == want, (name, field)
                else:
                    assert got == pytest.approx(want, rel=1e-9, abs=1e-9), (name, field)
        for name, rng in single.deflection_ranges().items():
            assert table.loc[i, f"{name}.max_compression_m"] == pytest.approx(rng.max_compression_m, rel=1e-9, abs=1e-15)
            assert table.loc[i, f"{name}.max_extension_m"] == pytest.approx(rng.max_extension_m, rel=1e-9, abs=1e-15)


def test_batch_element_columns_only_where_no_section_has_the_name() -> None:
    model = sbhm.load_model("wan-schimmels-1995", seat=True)  # elements spine, lower_torso are no section
    table = sbhm.simulate_batch(model, sbhm.upthrow(5.0), duration=0.05)
    single = sbhm.simulate(model, sbhm.upthrow(5.0), duration=0.05, output_dt=None)
    assert table.loc[0, "spine.max_compression_N"] == single.peaks("elements")["spine"].max_compression_N
    assert "lumbar.max_compression_N" in table.columns  # the section
    assert table.loc[0, "lumbar.max_compression_N"] == single.peaks()["lumbar"].max_compression_N
    for e in model.elements:
        assert f"{e.name}.max_compression_m" in table.columns


def test_diverging_run_is_recorded_not_raised_when_asked() -> None:
    # a negative-stiffness table grows without bound (as in test_solvers); beside it, the
    # same structure with a positive table runs normally (damped: explicit Euler is
    # refused on an undamped oscillator over a run this long)
    def one_mass(force: tuple[float, float]) -> sbhm.Model:
        table = sbhm.TabulatedForce((-1.0, 1.0), force)
        return sbhm.Model("one", (sbhm.Node("mass", 1.0),),
                          (sbhm.Element("spring", sbhm.BASE, "mass", sbhm.SpringDamper(table, 50.0)),),
                          (sbhm.Section("spring", ("spring",)),))

    models = [one_mass((-1e5, 1e5)), one_mass((1e9, -1e9))]
    for solver in ("euler", "adaptive"):
        with pytest.raises(sbhm.DivergenceError):
            sbhm.simulate_batch(models, sbhm.upthrow(5.0), duration=0.5, solver=solver)
        table = sbhm.simulate_batch(models, sbhm.upthrow(5.0), duration=0.5, solver=solver, on_divergence="record")
        assert table.loc[0, "status"] == "ok"
        assert table.loc[1, "status"].startswith("the run diverged at t = ")
        assert "run 1, " in table.loc[1, "status"]
        assert np.isnan(table.loc[1, "spring.max_compression_N"])
        assert not np.isnan(table.loc[0, "spring.max_compression_N"])
