"""Assessment of simulation results and measured channels, and its command line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.assessment import assess, assess_signal
from sbhm.cli import app
from sbhm.criteria import dri

runner = CliRunner()
NAMES = {"dri", "lumbar_compression", "neck_tension", "neck_compression", "hic15", "hic36"}


@pytest.fixture(scope="module")
def run() -> sbhm.Result:
    return sbhm.simulate(sbhm.load_model("boileau-rakheja-1998", seat=True), sbhm.upthrow(peak_velocity=5.0), duration=0.3)


def test_criteria_of_a_run_read_the_right_channels(run: sbhm.Result) -> None:
    raw = assess(run, filter=False)
    assert set(raw.criteria) == NAMES
    peaks = run.peaks()
    # unfiltered, the force criteria are the sampled section extremes (samples every 0.1 ms)
    assert raw.criteria["lumbar_compression"].value == pytest.approx(run.section("lumbar").max())
    assert raw.criteria["neck_tension"].value == pytest.approx(-run.section("cervical").min())
    assert raw.criteria["neck_compression"].value == pytest.approx(peaks["cervical"].max_compression_N, rel=1e-3)
    # DRI from the seat node's acceleration
    assert raw.criteria["dri"].value == pytest.approx(dri(run.node("seat", "a"), run.time).value)
    limit = raw.criteria["lumbar_compression"]
    assert limit.limit == 6672.0 and limit.margin == pytest.approx((6672.0 - limit.value) / 6672.0)
    # filtering at CFC 600 barely changes a smooth 6.8 kN peak sampled at 10 kHz
    filtered = assess(run)
    assert filtered.criteria["lumbar_compression"].value == pytest.approx(limit.value, rel=2e-2)
    assert filtered.channels["lumbar_force"].cfc == 600


def test_assess_needs_series_and_a_fine_enough_sampling() -> None:
    model = sbhm.load_model("sbhm")
    with pytest.raises(sbhm.InputError, match="stored time series"):
        assess(sbhm.simulate(model, sbhm.upthrow(), duration=0.1, output_dt=None))
    coarse = sbhm.simulate(model, sbhm.upthrow(), duration=0.1, output_dt=1e-3)
    with pytest.raises(sbhm.InputError, match="seat acceleration: sample rate fs .* >= 10 x CFC = 10000 Hz"):
        assess(coarse)
    assert set(assess(coarse, filter=False).criteria) == NAMES


def test_assess_signal_kinds() -> None:
    t = np.arange(0.0, 0.2, 1e-4)
    force = np.where((t > 0.01) & (t < 0.03), 7000.0 * np.sin(np.pi * (t - 0.01) / 0.02), 0.0)
    a = assess_signal(t, force, "force", filter=False)
    assert set(a.criteria) == {"lumbar_compression", "neck_tension", "neck_compression"}
    assert a.criteria["lumbar_compression"].value == pytest.approx(7000.0, rel=1e-4)
    assert not a.criteria["lumbar_compression"].passed
    acc = assess_signal(t, force / 100.0, "acceleration")
    assert set(acc.criteria) == {"dri", "hic15", "hic36"}
    with pytest.raises(sbhm.InputError):
        assess_signal(t, force, "pressure")  # type: ignore[arg-type]


def test_simulate_assess_json_and_files(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = runner.invoke(
        app, ["simulate", "--model", "sbhm", "--duration", "0.2", "--peak-velocity", "5", "--assess", "--json", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"model", "solver", "sections", "elements", "criteria"}
    assert set(data["criteria"]) == NAMES
    for entry in data["criteria"].values():
        assert set(entry) == {"value", "limit", "unit", "source", "passed", "margin"}
    assert sorted(p.name for p in out.iterdir()) == [
        "assessment.png", "criteria.json", "forces.png", "peaks.json", "run.json", "timeseries.csv"
    ]
    table = runner.invoke(app, ["simulate", "--model", "sbhm", "--duration", "0.1", "--assess"])
    assert table.exit_code == 0 and "lumbar_compression" in table.stdout and "margin" in table.stdout


def _csv(path: Path, header: str, rows: list[tuple[float, ...]]) -> Path:
    path.write_text(header + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    return path


def test_assess_command_units_and_sign(tmp_path: Path) -> None:
    t = np.arange(0.0, 0.1, 1e-4)
    f_kn = np.where((t > 0.01) & (t < 0.03), 5.0 * np.sin(np.pi * (t - 0.01) / 0.02), 0.0)
    path = _csv(tmp_path / "lumbar.csv", "time,lumbar_kN", list(zip(t, f_kn)))

    def value(*args: str) -> dict:  # type: ignore[type-arg]
        res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--no-filter", "--json", *args])
        assert res.exit_code == 0, res.output
        return json.loads(res.stdout)["criteria"]

    assert value("--unit", "kN")["lumbar_compression"]["value"] == pytest.approx(5000.0, rel=1e-4)
    flipped = value("--unit", "kN", "--tension-positive")
    assert flipped["neck_tension"]["value"] == pytest.approx(5000.0, rel=1e-4)
    assert flipped["lumbar_compression"]["value"] == 0.0
    g_path = _csv(tmp_path / "seat.csv", "time,a_g", list(zip(t, f_kn)))
    in_g = runner.invoke(app, ["assess", "--input", str(g_path), "--kind", "acceleration", "--unit", "g", "--json"])
    in_ms2 = runner.invoke(app, ["assess", "--input", str(g_path), "--kind", "acceleration", "--json"])
    dri_g = json.loads(in_g.stdout)["criteria"]["dri"]["value"]
    dri_ms2 = json.loads(in_ms2.stdout)["criteria"]["dri"]["value"]
    assert dri_g == pytest.approx(9.80665 * dri_ms2, rel=1e-9)  # DRI is linear in the input


@pytest.mark.parametrize(
    "content,args",
    [
        ("time,f\n0,1\n0.001,2\n0.002,3\n", ["--kind", "force", "--unit", "g"]),
        ("time,f\n0,1\n0.001,2\n0.002,3\n", ["--kind", "pressure"]),
        ("time,f\n0,1\n0.001,2\n0.002,3\n", ["--kind", "acceleration", "--tension-positive"]),
        ("", ["--kind", "force"]),
        ("time,f\n0,1\n0.002,2\n0.001,3\n", ["--kind", "force", "--no-filter"]),
        ("time,f\n0,1\n0.001,nan\n0.002,3\n", ["--kind", "force", "--no-filter"]),
        ("time,f\n0,1\n", ["--kind", "force", "--no-filter"]),
        ("time,f,g\n0,1,1\n0.001,2,2\n0.002,3,3\n", ["--kind", "force"]),
        ("time,f\n0,1\n0.001,2\n0.002,3\n", ["--kind", "force"]),  # 1 kHz is too coarse for CFC 600
    ],
    ids=["unit", "kind", "sign", "empty", "order", "nan", "short", "columns", "rate"],
)
def test_assess_command_bad_input(tmp_path: Path, content: str, args: list[str]) -> None:
    path = tmp_path / "in.csv"
    path.write_text(content)
    out = tmp_path / "o"
    result = runner.invoke(app, ["assess", "--input", str(path), *args, "--out", str(out)])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.output
    assert not out.exists()
