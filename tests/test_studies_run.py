"""Study results equal single ``sbhm.simulate`` runs with the same parameters, on every
axis kind; failed runs do not stop a study; results files are reproducible."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.library import with_belt, with_roof
from sbhm.studies import paths as P
from sbhm.studies.commands import app
from sbhm.studies.population import occupant_limits
from sbhm.studies.runner import run_study
from sbhm.studies.spec import read_study_file

DURATION = 0.1
FIELDS = ("initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s")

# every axis kind at once, in a Latin hypercube so that every run has its own values:
# occupants (preset and mass), an excitation list, a variant parameter (damping), a
# table point and a node mass (models of their own), seat, roof and belt fields, and a
# parameter of the roof element placed after the roof
EVERY_AXIS = f"""\
[study]
name = "every-axis"
solver = "euler"
duration = {DURATION}

[model]
name = "sbhm"
headroom = 0.05
belt = true

[occupants]
presets = ["5F"]
masses = [90.0]

[excitation]
kind = "upthrow"
peak_velocity = [5.0, 8.0]

[parameters]
"elements.seat_base.law.damping" = {{ low = 1000.0, high = 4000.0 }}
"elements.lumbar.law.spring.stiffness[2]" = {{ low = 3.0e5, high = 5.0e5 }}
"nodes.head.mass" = {{ low = 4.0, high = 6.0 }}
"seat.mass" = {{ low = 8.0, high = 16.0 }}
"roof.headroom" = {{ low = 0.02, high = 0.08 }}
"belt.slack" = {{ low = 0.0, high = 0.02 }}
"elements.head_roof.law.damping" = {{ low = 100.0, high = 900.0 }}
"elements.cervical.law.damping" = 350.0

[sampling]
method = "lhs"
samples = 3
seed = 7
"""


def _reference_model(row: pd.Series) -> sbhm.Model:
    """The run's model built by hand, in the order docs/studies.md states."""
    model = sbhm.load_model("sbhm", seat=sbhm.Seat(mass=float(row["seat.mass"])))
    model = sbhm.scale_occupant(model, preset="5F") if row["occupant"] == "5F" else sbhm.scale_occupant(model, 90.0)
    model = model.replace(nodes=tuple(sbhm.Node(n.name, float(row["nodes.head.mass"])) if n.name == "head" else n for n in model.nodes))
    lumbar = model.element("lumbar")
    k = list(lumbar.law.spring.stiffness)
    k[2] = float(row["elements.lumbar.law.spring.stiffness[2]"])
    spring = dataclasses.replace(lumbar.law.spring, stiffness=tuple(k))
    model = model.with_element(dataclasses.replace(lumbar, law=dataclasses.replace(lumbar.law, spring=spring)))
    for name, value in (("seat_base", row["elements.seat_base.law.damping"]), ("cervical", 350.0)):
        e = model.element(name)
        model = model.with_element(dataclasses.replace(e, law=dataclasses.replace(e.law, damping=float(value))))
    model = with_belt(with_roof(model, sbhm.Roof(float(row["roof.headroom"]))), sbhm.Belt(slack=float(row["belt.slack"])))
    e = model.element("head_roof")
    return model.with_element(dataclasses.replace(e, law=dataclasses.replace(e.law, damping=float(row["elements.head_roof.law.damping"]))))


@pytest.fixture(scope="module")
def every_axis(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, pd.DataFrame]:
    root = tmp_path_factory.mktemp("every")
    path = root / "study.toml"
    path.write_text(EVERY_AXIS)
    store = run_study(read_study_file(path), root / "out", chunk=5)
    return root, sbhm.load_study(store.root)


def test_every_axis_kind_equals_single_simulate_runs(every_axis: tuple[Path, pd.DataFrame]) -> None:
    _, frame = every_axis
    assert list(frame["run"]) == list(range(12))  # 2 occupants x 2 velocities x 3 samples
    assert (frame["status"] == "ok").all()
    for r in (0, 4, 8, 11):
        row = frame.loc[r]
        model = _reference_model(row)
        res = sbhm.simulate(model, sbhm.upthrow(float(row["excitation.peak_velocity"])), solver="euler",
                            duration=DURATION, output_dt=1e-5)
        # the seat-base damping and the roof damping reach the kernel through
        # sbhm.model_variants, whose compiled static equilibrium agrees with scipy's to
        # round-off (1e-12 relative): that, not the physics, sets the tolerance
        for name, peak in res.peaks().items():
            for f in FIELDS:
                got, want = row[f"{name}.{f}"], getattr(peak, f)
                if f.startswith("t_"):
                    assert got == pytest.approx(want, abs=1e-12), (r, name, f)
                else:
                    assert got == pytest.approx(want, rel=1e-9, abs=1e-6), (r, name, f)
        elements = res.peaks("elements")
        for name in ("head_roof", "lap_belt"):  # elements that are no section of their own
            assert row[f"{name}.max_compression_N"] == pytest.approx(elements[name].max_compression_N, rel=1e-9, abs=1e-6)
            assert row[f"{name}.max_tension_N"] == pytest.approx(elements[name].max_tension_N, rel=1e-9, abs=1e-6)
        # deflection ranges: the history at every step (output_dt = dt) gives them exactly
        for i, name in enumerate(res.element_names):
            d = res.deflection[:, i]
            assert row[f"{name}.max_compression_m"] == pytest.approx(max(0.0, d.max()), rel=1e-9, abs=1e-12), (r, name)
            assert row[f"{name}.max_extension_m"] == pytest.approx(max(0.0, -d.min()), rel=1e-9, abs=1e-12), (r, name)
        who = sbhm.OCCUPANT_PRESETS["5F"] if row["occupant"] == "5F" else None
        limits = occupant_limits(who) if who else None
        assert row["criteria.lumbar_compression.value"] == row["lumbar.max_compression_N"]
        assert row["criteria.neck_tension.value"] == row["cervical.max_tension_N"]
        if limits:
            assert row["criteria.neck_tension.limit"] == limits["neck_tension"].value == 2620.0
            assert not row["criteria.neck_tension.scaled"] and row["criteria.lumbar_compression.scaled"]
        assert bool(row["criteria.lumbar_compression.passed"]) == (row["lumbar.max_compression_N"] <= row["criteria.lumbar_compression.limit"])


def test_study_criteria_are_those_of_assess_without_the_filter(every_axis: tuple[Path, pd.DataFrame]) -> None:
    _, frame = every_axis
    row = frame.loc[3]
    res = sbhm.simulate(_reference_model(row), sbhm.upthrow(float(row["excitation.peak_velocity"])), solver="euler",
                        duration=DURATION, output_dt=1e-5)
    crit = sbhm.assess(res, filter=False).criteria
    for name in ("lumbar_compression", "neck_tension", "neck_compression"):
        assert row[f"criteria.{name}.value"] == pytest.approx(crit[name].value, rel=1e-9)


ADAPTIVE = """\
[study]
name = "adaptive"
duration = 0.1

[model]
name = "boileau-rakheja-1998"
seat = { mass = 10.0 }

[occupants]
presets = ["95M"]

[excitation]
kind = "halfsine"
peak = [200.0, 400.0]
duration = 0.01

[parameters]
"elements.seat_base.law.damping" = [1500.0, 2500.0]
"""


def test_an_adaptive_study_equals_simulate(tmp_path: Path) -> None:
    path = tmp_path / "study.toml"
    path.write_text(ADAPTIVE)
    frame = sbhm.load_study(run_study(read_study_file(path), tmp_path / "out").root)
    assert len(frame) == 4 and (frame["status"] == "ok").all()
    for r in range(4):
        row = frame.loc[r]
        model = sbhm.scale_occupant(sbhm.load_model("boileau-rakheja-1998", seat=sbhm.Seat(mass=10.0)), preset="95M")
        e = model.element("seat_base")
        model = model.with_element(dataclasses.replace(e, law=dataclasses.replace(e.law, damping=float(row["elements.seat_base.law.damping"]))))
        res = sbhm.simulate(model, sbhm.half_sine(float(row["excitation.peak"]), 0.01), solver="adaptive", duration=DURATION, output_dt=None)
        for name, peak in res.peaks().items():
            for f in FIELDS:
                assert row[f"{name}.{f}"] == getattr(peak, f), (r, name, f)  # the same call: bit for bit
        sampled = sbhm.simulate(model, sbhm.half_sine(float(row["excitation.peak"]), 0.01), solver="adaptive",
                                duration=DURATION, output_dt=1e-5)
        for i, name in enumerate(sampled.element_names):
            d = sampled.deflection[:, i]
            # the adaptive kernel takes peaks at step ends, step midpoints and parabola
            # vertices, the 10 us samples by Hermite interpolation of the steps: the two
            # agree to the solver's accuracy (0.05 % seen here), not bit for bit
            assert row[f"{name}.max_compression_m"] == pytest.approx(max(0.0, d.max()), rel=1e-3, abs=1e-9), (r, name)
            assert row[f"{name}.max_extension_m"] == pytest.approx(max(0.0, -d.min()), rel=1e-3, abs=1e-9), (r, name)


TWO_STAGE = """\
[study]
name = "two-stage"
duration = 0.15

[model]
file = "{model}"

[excitation]
kind = "upthrow"
peak_velocity = [6.0, 9.0]

[parameters]
"elements.seat_base.law.bottoming_stiffness" = [6.0e6, 1.2e7]
"elements.seat_base.law.crush_force[1]" = [6500.0, 8000.0]
"""


def test_a_load_stroke_absorber_study_equals_simulate(tmp_path: Path) -> None:
    """A scalar of a tabulated absorber is a kernel variant (one model for its axis), a
    point of its table is not (a model per value): both equal single simulate runs."""
    model_file = Path(__file__).parents[1] / "examples" / "sbhm_two_stage_absorber.json"
    path = tmp_path / "study.toml"
    path.write_text(TWO_STAGE.format(model=model_file.as_posix()))
    study = read_study_file(path)
    base = sbhm.load_model(model_file)
    assert P.variant_name(P.parse("elements.seat_base.law.bottoming_stiffness"), base) == "seat_base.bottoming_stiffness"
    assert P.variant_name(P.parse("elements.seat_base.law.crush_force[1]"), base) is None
    frame = sbhm.load_study(run_study(study, tmp_path / "out").root)
    assert len(frame) == 8 and (frame["status"] == "ok").all()
    for r in range(8):
        row = frame.loc[r]
        model = P.apply(base, P.parse("elements.seat_base.law.bottoming_stiffness"),
                        float(row["elements.seat_base.law.bottoming_stiffness"]))
        model = P.apply(model, P.parse("elements.seat_base.law.crush_force[1]"), float(row["elements.seat_base.law.crush_force[1]"]))
        res = sbhm.simulate(model, sbhm.upthrow(float(row["excitation.peak_velocity"])), duration=0.15, output_dt=None)
        for name, peak in res.peaks().items():
            for f in FIELDS:
                assert row[f"{name}.{f}"] == getattr(peak, f), (r, name, f)  # the same kernel call: bit for bit


CLASH = """\
[study]
name = "clash"
duration = 0.1

[model]
file = "clash.json"

[excitation]
kind = "upthrow"
peak_velocity = [6.0, 9.0]

[parameters]
"elements.cervical.law.damping" = [300.0, 500.0]
"""


def test_element_and_deflection_columns_come_from_the_batch_bit_for_bit(tmp_path: Path) -> None:
    """An adaptive study (damping variants over excitations) gives exactly the peaks,
    element peaks and deflection ranges of single ``sbhm.simulate`` runs, also for an
    element named like a section of other elements (``elements.<name>.<field>``)."""
    import json

    base = sbhm.load_model("wan-schimmels-1995")
    # the spine element renamed "lumbar": the section lumbar (lower_torso + lumbar) now
    # shares its name with an element that is not all of it
    elements = tuple(dataclasses.replace(e, name="lumbar") if e.name == "spine" else e for e in base.elements)
    sections = tuple(sbhm.Section(s.name, tuple("lumbar" if x == "spine" else x for x in s.elements)) for s in base.sections)
    model = base.replace(name="clash", elements=elements, sections=sections)
    (tmp_path / "clash.json").write_text(json.dumps(model.to_dict()))
    (tmp_path / "study.toml").write_text(CLASH)
    frame = sbhm.load_study(run_study(read_study_file(tmp_path / "study.toml"), tmp_path / "out").root)
    assert len(frame) == 4 and (frame["status"] == "ok").all()
    assert "spine.max_compression_N" not in frame.columns and "elements.lumbar.max_compression_N" in frame.columns
    for r in range(4):
        row = frame.loc[r]
        e = model.element("cervical")
        mr = model.with_element(dataclasses.replace(e, law=dataclasses.replace(e.law, damping=float(row["elements.cervical.law.damping"]))))
        res = sbhm.simulate(mr, sbhm.upthrow(float(row["excitation.peak_velocity"])), duration=DURATION, output_dt=None)
        for name, peak in res.peaks().items():
            for f in FIELDS:
                assert row[f"{name}.{f}"] == getattr(peak, f), (r, name, f)
        own = {x.name: x.elements for x in model.sections}
        for name, peak in res.peaks("elements").items():
            prefix = f"elements.{name}" if name in own and own[name] != (name,) else name
            for f in FIELDS:
                assert row[f"{prefix}.{f}"] == getattr(peak, f), (r, name, f)
        for name, rng in res.deflection_ranges().items():
            assert row[f"{name}.max_compression_m"] == rng.max_compression_m, (r, name)
            assert row[f"{name}.max_extension_m"] == rng.max_extension_m, (r, name)
        assert row["criteria.lumbar_compression.value"] == res.peaks()["lumbar"].max_compression_N


def test_a_diverging_run_gets_its_sentence_and_the_study_goes_on(tmp_path: Path) -> None:
    path = tmp_path / "study.toml"
    path.write_text('[study]\nsolver = "euler"\nduration = 0.1\n[model]\nname = "sbhm"\n'
                    "[excitation]\nkind = \"upthrow\"\npeak_velocity = [5.0, 1e300, 7.0]\n")
    frame = sbhm.load_study(run_study(read_study_file(path), tmp_path / "out", chunk=3).root)
    assert list(frame["status"][[0, 2]]) == ["ok", "ok"]
    assert frame["status"][1].startswith("the run diverged at t = ") and "run 0" not in frame["status"][1]
    assert np.isnan(frame.loc[1, "lumbar.max_compression_N"]) and pd.isna(frame.loc[1, "criteria.lumbar_compression.passed"])
    single = sbhm.simulate(sbhm.load_model("sbhm"), sbhm.upthrow(7.0), solver="euler", duration=0.1, output_dt=None)
    assert frame.loc[2, "lumbar.max_compression_N"] == single.peaks()["lumbar"].max_compression_N
    with pytest.raises(sbhm.DivergenceError):
        sbhm.simulate(sbhm.load_model("sbhm"), sbhm.upthrow(1e300), solver="euler", duration=0.1, output_dt=None)


GRID = """\
[study]
name = "grid"
solver = "euler"
duration = 0.05
[model]
name = "sbhm"
[occupants]
presets = ["5F", "50M"]
[excitation]
kind = "upthrow"
peak_velocity = [5.0, 10.0]
[parameters]
"elements.seat_base.law.damping" = [1000.0, 2000.0, 4000.0]
"""


def test_same_study_twice_gives_identical_files_and_a_grid_opens_as_xarray(tmp_path: Path) -> None:
    path = tmp_path / "study.toml"
    path.write_text(GRID)
    a = run_study(read_study_file(path), tmp_path / "a")
    b = run_study(read_study_file(path), tmp_path / "b", workers=1)
    assert (a.root / "results.parquet").read_bytes() == (b.root / "results.parquet").read_bytes()
    frame = sbhm.load_study(a.root)
    assert list(frame["run"]) == list(range(12))
    # product order, the last axis fastest
    assert list(frame["elements.seat_base.law.damping"][:3]) == [1000.0, 2000.0, 4000.0]
    assert list(frame["occupant"][::6]) == ["5F", "50M"]
    ds = frame.to_xarray()
    assert dict(ds.sizes) == {"occupant": 2, "excitation.peak_velocity": 2, "elements.seat_base.law.damping": 3}
    value = ds["lumbar.max_compression_N"].sel(occupant="50M", **{"excitation.peak_velocity": 10.0,
                                                                "elements.seat_base.law.damping": 2000.0})
    assert float(value) == frame.loc[10, "lumbar.max_compression_N"]


def test_cli_run_status_summary(tmp_path: Path) -> None:
    path = tmp_path / "study.toml"
    path.write_text(GRID)
    out = tmp_path / "s"
    runner = CliRunner()
    result = runner.invoke(app, ["run", str(path), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.stderr
    assert "worst case: run" in result.stdout and "lumbar_compression" in result.stdout
    frame = sbhm.load_study(out)
    worst = int(frame["run"][(frame["criteria.lumbar_compression.value"] / frame["criteria.lumbar_compression.limit"]).idxmax()])
    assert f"run {worst}" in result.stdout
    status = runner.invoke(app, ["status", str(out)])
    assert status.exit_code == 0 and "12 of 12 runs done" in status.stdout and "finished" in status.stdout
    import json

    summary = runner.invoke(app, ["summary", str(out), "--json", "--out", str(tmp_path / "fig")])
    info = json.loads(summary.stdout)
    assert info["criteria"]["lumbar_compression"]["worst"]["run"] == worst
    assert info["tornado"]["baseline_run"] == 1 * 6 + 1 * 3 + 1  # every axis at its middle value
    assert (tmp_path / "fig" / "tornado.png").is_file()
    again = runner.invoke(app, ["run", str(path), "--out", str(out), "--quiet"])  # resume a finished study: nothing to do
    assert again.exit_code == 0
    bad = runner.invoke(app, ["run", str(path), "--out", str(out), "--chunk", "5"])
    assert bad.exit_code == 2 and "differs from the chunk size" in bad.stderr
    missing = runner.invoke(app, ["summary", str(tmp_path)])
    assert missing.exit_code == 2 and "is not a study folder" in missing.stderr
