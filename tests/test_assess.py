"""Assessment of simulation results and measured channels, and its command line."""

from __future__ import annotations

import json
import shutil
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
    a = assess_signal(t, force, "force", role="lumbar", filter=False)
    assert set(a.criteria) == {"lumbar_compression"}
    assert set(a.channels) == {"lumbar_force"}  # plotted once, as what it is
    assert a.criteria["lumbar_compression"].value == pytest.approx(7000.0, rel=1e-4)
    assert not a.criteria["lumbar_compression"].passed
    neck = assess_signal(t, force, "force", role="neck", filter=False)
    assert set(neck.criteria) == {"neck_tension", "neck_compression"} and set(neck.channels) == {"neck_force"}
    assert neck.criteria["neck_compression"].value == pytest.approx(7000.0, rel=1e-4)
    head = assess_signal(t, force / 100.0, "acceleration", role="head")
    assert set(head.criteria) == {"hic15", "hic36"} and head.dri is None
    seat = assess_signal(t, force / 100.0, "acceleration", role="seat")
    assert set(seat.criteria) == {"dri"} and seat.hic15 is None  # VDV needs 1 s: a note says so
    assert any(n.startswith("iso2631_vdv") for n in seat.notes)
    chosen = assess_signal(t, force, "force", criteria=["neck_compression"], filter=False)
    assert set(chosen.criteria) == {"neck_compression"}
    with pytest.raises(sbhm.InputError, match="role is not known"):
        assess_signal(t, force, "force")
    with pytest.raises(sbhm.InputError, match="role of a force channel must be lumbar or neck, got 'head'"):
        assess_signal(t, force, "force", role="head")
    with pytest.raises(sbhm.InputError, match="criterion 'hic15' does not judge a force"):
        assess_signal(t, force, "force", criteria=["hic15"])
    with pytest.raises(sbhm.InputError):
        assess_signal(t, force, "pressure", role="lumbar")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "name,kind,role",
    [
        ("lumbar", "force", "lumbar"), ("Lumbar Fz", "force", "lumbar"), ("T12-L1", "force", "lumbar"),
        ("upper neck Fz", "force", "neck"), ("cervical", "force", "neck"), ("head", "acceleration", "head"),
        ("Seat pan Az", "acceleration", "seat"), ("pelvis", "acceleration", "seat"),
        ("Fz", "force", None), ("a", "acceleration", None), ("head", "force", None),
        ("neck_lumbar", "force", None),  # two roles: ambiguous
        ("headrest", "acceleration", None),  # whole words only
    ],
)
def test_channel_role_from_its_name(name: str, kind: str, role: str | None) -> None:
    from sbhm.assessment import channel_role

    assert channel_role(name, kind) == role  # type: ignore[arg-type]


def test_assess_command_judges_a_channel_by_its_role(tmp_path: Path) -> None:
    """A lumbar channel is judged by the lumbar limit only; a neck channel by the neck
    limits; a name without a role needs --criterion (exit 2, one sentence, no file)."""
    t, f = _pulse(5000.0, 0.02)
    for header, expected in (("time [s],lumbar [N]", {"lumbar_compression"}),
                             ("time [s],upper neck Fz [N]", {"neck_tension", "neck_compression"})):
        path = _csv(tmp_path / "in.csv", header, list(zip(t, f)))
        out = tmp_path / "o"
        res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--json", "--out", str(out)])
        assert res.exit_code == 0, res.output
        assert set(json.loads(res.stdout)["criteria"]) == expected
        assert set(json.loads((out / "criteria.json").read_text())["criteria"]) == expected
        shutil.rmtree(out)
    path = _csv(tmp_path / "fz.csv", "time [s],Fz [N]", list(zip(t, f)))
    out = tmp_path / "o"
    res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--out", str(out)])
    assert res.exit_code == 2, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "column 'Fz' names no role of a force" in lines[0] and "--criterion" in lines[0]
    assert not out.exists()
    chosen = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--criterion", "lumbar_compression", "--json"])
    assert chosen.exit_code == 0, chosen.output
    assert json.loads(chosen.stdout)["criteria"]["lumbar_compression"]["value"] == pytest.approx(5000.0, rel=2e-2)
    wrong = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--criterion", "hic15"])
    assert wrong.exit_code == 2 and "--criterion: criterion 'hic15' does not judge a force" in wrong.stderr
    table = runner.invoke(app, ["assess", "--input", str(tmp_path / "in.csv"), "--kind", "force"])
    assert "note: channel 'upper neck Fz' is judged as a neck force (its name): neck_tension, neck_compression" in table.stdout


def test_simulate_assess_json_and_files(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = runner.invoke(
        app, ["simulate", "--model", "sbhm", "--duration", "0.2", "--peak-velocity", "5", "--assess", "--json", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"model", "solver", "warnings", "sections", "elements", "criteria"}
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
    flipped = value("--unit", "kN", "--tension-positive", "--criterion", "neck_tension", "--criterion", "lumbar_compression")
    assert flipped["neck_tension"]["value"] == pytest.approx(5000.0, rel=1e-4)
    assert flipped["lumbar_compression"]["value"] == 0.0
    # a header without a unit: --unit g scales by standard gravity (9.80665 m/s^2, exact)
    bare = _csv(tmp_path / "seat.csv", "time,a", list(zip(t, f_kn)))
    in_g = runner.invoke(app, ["assess", "--input", str(bare), "--kind", "acceleration", "--unit", "g", "--criterion", "dri", "--json"])
    in_ms2 = runner.invoke(app, ["assess", "--input", str(bare), "--kind", "acceleration", "--criterion", "dri", "--json"])
    dri_g = json.loads(in_g.stdout)["criteria"]["dri"]["value"]
    dri_ms2 = json.loads(in_ms2.stdout)["criteria"]["dri"]["value"]
    assert dri_g == pytest.approx(9.80665 * dri_ms2, rel=1e-9)  # DRI is linear in the input
    # the unit in the header (a_g) is read from the file, as --unit g would give it
    suffixed = _csv(tmp_path / "seat_g.csv", "time,a_g", list(zip(t, f_kn)))
    from_header = runner.invoke(app, ["assess", "--input", str(suffixed), "--kind", "acceleration", "--criterion", "dri", "--json"])
    assert json.loads(from_header.stdout)["criteria"]["dri"]["value"] == pytest.approx(dri_g, rel=1e-12)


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


# --------------------------------------------------------------------------- units from the header


def _pulse(peak: float, width: float, dt: float = 5e-5, end: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """A half-sine ``peak * sin(pi (t - 0.01) / width)`` from t = 10 ms, zero elsewhere."""
    t = np.arange(0.0, end + 1e-12, dt)
    on = (t > 0.01) & (t < 0.01 + width)
    return t, np.where(on, peak * np.sin(np.pi * (t - 0.01) / width), 0.0)


def test_assess_reads_g_from_the_header_hic_fails(tmp_path: Path) -> None:
    """The new user's case: ``time [s],head [g]`` is HIC15 ~ 770 (FAIL), not 2.6 (pass).

    A 120 g, 15 ms half-sine: its mean over the pulse is 2 * 120 / pi = 76.4 g, so HIC15
    >= 0.015 * 76.4**2.5 = 765 > 700 (FMVSS 208); read as m/s^2 it would be 9.80665**2.5 =
    301 times smaller. The library on the same record in SI is the exact reference."""
    t, a_g = _pulse(120.0, 0.015)
    path = _csv(tmp_path / "head.csv", "time [s],head [g]", list(zip(t, a_g)))
    res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "acceleration", "--no-filter", "--json"])
    assert res.exit_code == 0, res.output
    hic = json.loads(res.stdout)["criteria"]["hic15"]
    expected = assess_signal(t, a_g * sbhm.GRAVITY, "acceleration", role="head", filter=False).criteria["hic15"].value
    assert hic["value"] == pytest.approx(expected, rel=1e-12)
    assert hic["value"] >= 0.015 * (2 * 120 / np.pi) ** 2.5 * (1 - 1e-3)
    assert hic["passed"] is False


@pytest.mark.parametrize("header,scale", [("time [s],lumbar [kN]", 1.0), ("time (ms),lumbar (kN)", 1e3), ("time_s,lumbar_kN", 1.0)])
def test_assess_reads_kN_and_ms_from_the_header(tmp_path: Path, header: str, scale: float) -> None:
    """``lumbar [kN]`` at 33 kN is 33 000 N, a FAIL against 6 672 N (14 CFR 25.562), not 33 N."""
    t, f_kn = _pulse(33.0, 0.02)
    path = _csv(tmp_path / "lumbar.csv", header, list(zip(t * scale, f_kn)))
    res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--no-filter", "--json"])
    assert res.exit_code == 0, res.output
    lumbar = json.loads(res.stdout)["criteria"]["lumbar_compression"]
    assert lumbar["value"] == pytest.approx(33_000.0, rel=1e-6)
    assert lumbar["passed"] is False
    assert res.stderr == ""  # every unit came from the header: nothing assumed


@pytest.mark.parametrize(
    "header,args,words",
    [
        ("time [s],lumbar [kN]", ["--unit", "N"], ("header says 'kN'", "--unit says 'N'")),
        ("time [s],lumbar [furlong]", [], ("unknown unit 'furlong'",)),
        ("time [fortnight],lumbar [kN]", [], ("unknown unit 'fortnight'",)),
        ("time [s],lumbar [g]", [], ("force", "'g'")),
    ],
    ids=["contradicts", "unknown", "unknown-time", "wrong-quantity"],
)
def test_assess_header_unit_errors(tmp_path: Path, header: str, args: list[str], words: tuple[str, ...]) -> None:
    t, f_kn = _pulse(3.0, 0.02)
    path = _csv(tmp_path / "in.csv", header, list(zip(t, f_kn)))
    out = tmp_path / "o"
    res = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", *args, "--out", str(out)])
    assert res.exit_code == 2, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not out.exists()


def test_assess_says_which_unit_it_assumed(tmp_path: Path) -> None:
    t, f = _pulse(3000.0, 0.02)
    path = _csv(tmp_path / "in.csv", "time,lumbar", list(zip(t, f)))
    table = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--no-filter"])
    assert table.exit_code == 0, table.output
    notes = [ln for ln in table.stdout.splitlines() if ln.startswith("note: ")]
    assert "note: in.csv: column 'time' has no unit; read as s (time)" in notes
    assert "note: in.csv: column 'lumbar' has no unit; read as N (force)" in notes
    as_json = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--no-filter", "--json"])
    assert as_json.exit_code == 0
    json.loads(as_json.stdout)  # stdout stays pure JSON; the notes go to stderr
    assert "column 'lumbar' has no unit; read as N (force)" in as_json.stderr
    given = runner.invoke(app, ["assess", "--input", str(path), "--kind", "force", "--no-filter", "--unit", "kN"])
    assert "column 'lumbar'" not in given.stdout and "column 'time'" in given.stdout  # --unit is not assumed
