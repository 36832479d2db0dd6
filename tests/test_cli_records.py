"""Records read from files by ``simulate --excitation table|csv`` and ``ride --input``:
units from the header exactly as calibration reads them, a contradicting ``--unit`` is an
error, an assumed unit is reported; ``--excitation`` also takes a whole spec."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app

runner = CliRunner()
SHORT = ["--duration", "0.05"]


def _record(path: Path, header: str, t: np.ndarray, y: np.ndarray) -> Path:
    path.write_text(header + "\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), y.tolist())))
    return path


@pytest.fixture()
def pulse() -> tuple[np.ndarray, np.ndarray]:
    """A 3 g, 20 ms half-sine base acceleration sampled at 1 kHz: times [s], values [g]."""
    t = np.linspace(0.0, 0.04, 41)
    return t, np.where(t < 0.02, 3.0 * np.sin(np.pi * t / 0.02), 0.0)


def _flat(sections: dict) -> dict:  # type: ignore[type-arg]
    """``{section: {key: value}}`` -> ``{"section.key": value}`` (for pytest.approx)."""
    return {f"{name}.{key}": value for name, peak in sections.items() for key, value in peak.items()}


def _peaks(*args: str) -> dict:  # type: ignore[type-arg]
    """The section peaks of a short Boileau-Rakheja run, flattened."""
    result = runner.invoke(app, ["simulate", "-m", "boileau-rakheja-1998", *SHORT, *args, "--json"])
    assert result.exit_code == 0, result.output
    return _flat(json.loads(result.stdout)["sections"])


def test_csv_record_reads_ms_and_g_from_the_header(tmp_path: Path, pulse: tuple[np.ndarray, np.ndarray]) -> None:
    """``time [ms],a [g]`` is the same record as ``time_s,a_m_s2`` in SI (it was read as
    seconds and m/s^2: a 1000x slower, 9.8x weaker motion)."""
    t, a_g = pulse
    si = _record(tmp_path / "si.csv", "time_s,a_m_s2", t, a_g * sbhm.GRAVITY)
    ms_g = _record(tmp_path / "msg.csv", "time [ms],a [g]", t * 1e3, a_g)
    reference = _peaks("-e", "csv", "--input", str(si))
    assert _peaks("-e", "csv", "--input", str(ms_g)) == pytest.approx(reference, rel=1e-12)
    # the library on the SI record is the exact reference
    direct = sbhm.simulate(sbhm.load_model("boileau-rakheja-1998"), sbhm.acceleration_record(t, a_g * sbhm.GRAVITY),
                           duration=0.05, output_dt=None).peaks_dict()["sections"]
    assert reference == pytest.approx(_flat(json.loads(json.dumps(direct))), rel=1e-12)


def test_table_record_reads_units_too(tmp_path: Path) -> None:
    t = np.array([0.0, 10.0, 20.0])
    mm_s = _record(tmp_path / "v.csv", "time [ms],v [mm/s]", t, np.array([0.0, 2000.0, 0.0]))
    si = _record(tmp_path / "v_si.csv", "time_s,v_m_s", t / 1e3, np.array([0.0, 2.0, 0.0]))
    assert _peaks("-e", "table", "--input", str(mm_s)) == pytest.approx(_peaks("-e", "table", "--input", str(si)), rel=1e-12)


def test_unit_option_for_a_bare_header_and_its_contradiction(tmp_path: Path, pulse: tuple[np.ndarray, np.ndarray]) -> None:
    t, a_g = pulse
    bare = _record(tmp_path / "bare.csv", "time,a", t, a_g)
    in_g = _record(tmp_path / "g.csv", "time,a [g]", t, a_g)
    assert _peaks("-e", "csv", "--input", str(bare), "--unit", "g") == pytest.approx(
        _peaks("-e", "csv", "--input", str(in_g)), rel=1e-12
    )
    out = tmp_path / "run"
    result = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, "-e", "csv", "--input", str(in_g), "--unit", "m/s2",
                                 "--out", str(out)])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "header says 'g'" in lines[0], result.stderr
    assert not out.exists()


@pytest.mark.parametrize("header", ["time [s],a [furlong]", "time [fortnight],a", "time [s],a [kN]"])
def test_bad_header_units_exit_2(tmp_path: Path, pulse: tuple[np.ndarray, np.ndarray], header: str) -> None:
    t, a_g = pulse
    path = _record(tmp_path / "bad.csv", header, t, a_g)
    result = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, "-e", "csv", "--input", str(path)])
    assert result.exit_code == 2, result.output
    assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith("error: ")


def test_simulate_says_which_units_it_assumed(tmp_path: Path, pulse: tuple[np.ndarray, np.ndarray]) -> None:
    t, a_g = pulse
    bare = _record(tmp_path / "bare.csv", "time,a", t, a_g * sbhm.GRAVITY)
    table = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, "-e", "csv", "--input", str(bare)])
    assert table.exit_code == 0, table.output
    assert "note: bare.csv: column 'time' has no unit; read as s (time)" in table.stdout
    assert "note: bare.csv: column 'a' has no unit; read as m/s2 (acceleration)" in table.stdout
    as_json = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, "-e", "csv", "--input", str(bare), "--json"])
    json.loads(as_json.stdout)  # stdout holds the JSON alone; the notes go to stderr
    assert "column 'a' has no unit" in as_json.stderr
    known = _record(tmp_path / "known.csv", "time [s],a [m/s2]", t, a_g)
    quiet = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, "-e", "csv", "--input", str(known)])
    assert "note:" not in quiet.stdout


def test_ride_reads_header_units(tmp_path: Path) -> None:
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    a = 0.08 * np.sin(2 * np.pi * 4 * t)  # in g
    si = _record(tmp_path / "si.csv", "time_s,a_m_s2", t, a * sbhm.GRAVITY)
    ms_g = _record(tmp_path / "msg.csv", "time [ms],a [g]", t * 1e3, a)
    results = []
    for path in (si, ms_g):
        res = runner.invoke(app, ["ride", "--model", "boileau-rakheja-1998", "--input", str(path), "--json"])
        assert res.exit_code == 0, res.output
        results.append(json.loads(res.stdout))
    assert results[1]["head"] == pytest.approx(results[0]["head"], rel=1e-9)
    assert results[1]["duration_s"] == pytest.approx(2.0)
    bare = _record(tmp_path / "bare.csv", "time,a", t, a)
    g = runner.invoke(app, ["ride", "--model", "boileau-rakheja-1998", "--input", str(bare), "--unit", "g", "--json"])
    assert json.loads(g.stdout)["head"] == pytest.approx(results[0]["head"], rel=1e-9)
    assert "column 'time' has no unit; read as s (time)" in g.stderr and "column 'a'" not in g.stderr


# --------------------------------------------------------------------------- --excitation SPEC


@pytest.mark.parametrize(
    "spec,flags",
    [
        ("upthrow:peak_velocity=7,rise_time=0.03", ["--peak-velocity", "7", "--rise-time", "0.03"]),
        ("upthrow:5", ["--peak-velocity", "5"]),
        ("halfsine:peak=100,duration=0.01,start=0.002", ["-e", "halfsine", "--peak-acceleration", "100",
                                                         "--pulse-duration", "0.01", "--start", "0.002"]),
        ("sine:amplitude=1,frequency=5", ["-e", "sine", "--amplitude", "1", "--frequency", "5"]),
        ("none", ["-e", "none"]),
    ],
)
def test_excitation_spec_is_the_flags(spec: str, flags: list[str]) -> None:
    assert _peaks("--excitation", spec) == _peaks(*flags)


@pytest.mark.parametrize(
    "args,words",
    [
        (["-e", "upthrow:peak_velocity=7", "--start", "0.01"], ("--start", "full spec")),
        (["-e", "halfsine", "--peak-velocity", "5"], ("--peak-velocity applies only to --excitation upthrow",)),
        (["-e", "halfsine", "--peak-acceleration", "100"], ("halfsine needs duration",)),
        (["-e", "upthrow:speed=7"], ("unknown key 'speed'",)),
        (["-e", "earthquake"], ("unknown kind 'earthquake'",)),
        (["-e", "upthrow:peak_velocity=-1"], ("peak_velocity [m/s] must be > 0",)),
    ],
)
def test_excitation_errors_name_the_field(args: list[str], words: tuple[str, ...]) -> None:
    result = runner.invoke(app, ["simulate", "-m", "sbhm", *SHORT, *args])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
