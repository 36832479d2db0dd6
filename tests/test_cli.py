"""The ``sbhm`` command line: every command runs, JSON has the documented form, files are
written atomically, and every bad input gives exit 2 with one ``error:`` line."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app

SHORT = ["--duration", "0.05"]  # 5 000 Euler steps: keeps the file fast
PEAK_KEYS = {"initial_N", "max_compression_N", "t_max_compression_s", "max_tension_N", "t_max_tension_s"}
DEFLECTION_KEYS = {"max_compression_m", "max_extension_m"}


@pytest.fixture(scope="module", autouse=True)
def compiled() -> None:
    """The kernel compiled (or loaded from its cache) before any test that expects a quiet
    stderr: a cold cache prints "compiling the solver (once)…" (tested below)."""
    sbhm.simulate(sbhm.load_model("boileau-rakheja-1998"), sbhm.no_motion(), duration=1e-3, output_dt=None)


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    try:  # click < 8.2 mixes stderr into stdout unless told otherwise
        return CliRunner(mix_stderr=False)  # type: ignore[call-arg]
    except TypeError:
        return CliRunner()


def run(runner: CliRunner, *args: str):  # type: ignore[no-untyped-def]
    return runner.invoke(app, list(args))


def ok(result) -> None:  # type: ignore[no-untyped-def]
    assert result.exit_code == 0, (result.exit_code, result.stdout, result.stderr, result.exception)
    assert "Traceback" not in result.stdout + result.stderr


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture()
def velocity_csv(tmp_path: Path) -> Path:
    return write(tmp_path / "vel.csv", "time_s,velocity_m_s\n0,0\n0.01,2\n0.02,0\n")


@pytest.fixture()
def accel_csv(tmp_path: Path) -> Path:
    t = np.linspace(0.0, 0.02, 21)
    a = 50.0 * np.sin(np.pi * t / 0.02)
    return write(tmp_path / "acc.csv", "# base acceleration\n" + "".join(f"{x:.6g},{y:.6g}\n" for x, y in zip(t, a)))


# --------------------------------------------------------------------------- help


@pytest.mark.parametrize("args", [[], ["models"], ["simulate"]], ids=["sbhm", "models", "simulate"])
def test_help(runner: CliRunner, args: list[str]) -> None:
    result = run(runner, *args, "--help")
    ok(result)
    assert "Usage" in result.stdout


def test_simulate_help_states_units(runner: CliRunner) -> None:
    text = " ".join(run(runner, "simulate", "--help").stdout.split())
    for unit in ("[m/s]", "[N/m]", "[N s/m]", "[m/s^2]", "[Hz]", "[s]", "[kg]"):
        assert unit in text, unit


# --------------------------------------------------------------------------- models


def test_models_plain(runner: CliRunner) -> None:
    result = run(runner, "models")
    ok(result)
    for name in sbhm.MODEL_NAMES:
        assert name in result.stdout
    for word in ("mass [kg]", "N/m", "N s/m", "citation", "Boileau", "Wan", "stiffness_table", "lumbar"):
        assert word in result.stdout, word


def test_models_json(runner: CliRunner) -> None:
    result = run(runner, "models", "--json")
    ok(result)
    data = json.loads(result.stdout)
    assert [m["name"] for m in data] == list(sbhm.MODEL_NAMES)
    for entry in data:
        expected = json.loads(json.dumps(sbhm.load_model(entry["name"]).to_dict()))
        assert entry == expected
        assert {"dof", "nodes", "elements", "sections", "citation"} <= set(entry)


# --------------------------------------------------------------------------- simulate


@pytest.mark.parametrize("name", sbhm.MODEL_NAMES)
def test_simulate_each_model(runner: CliRunner, name: str) -> None:
    result = run(runner, "simulate", "--model", name, *SHORT, "--solver", "euler")
    ok(result)
    out = result.stdout
    header = out.splitlines()[0]
    assert sbhm.load_model(name).description in header
    assert "upthrow 10 m/s" in header and "euler dt=1e-05 s" in header and "5 000 steps" in header
    assert "max compression [N]" in out and "at [ms]" in out and "max tension [N]" in out
    for section in sbhm.load_model(name).to_dict()["sections"]:
        assert section in out
    assert "wrote" not in out


def test_json_has_exactly_the_documented_keys(runner: CliRunner) -> None:
    result = run(runner, "simulate", "--model", "wan-schimmels-1995", *SHORT, "--solver", "euler", "--json")
    ok(result)
    assert result.stderr == ""
    data = json.loads(result.stdout)  # stdout holds the JSON object and nothing else
    assert set(data) == {"model", "solver", "warnings", "sections", "elements"}
    assert data["model"] == "wan-schimmels-1995"
    assert set(data["solver"]) == {"method", "dt", "steps", "rhs_evaluations"}
    assert data["solver"]["method"] == "euler"
    assert isinstance(data["solver"]["dt"], float)
    assert isinstance(data["solver"]["steps"], int) and isinstance(data["solver"]["rhs_evaluations"], int)
    assert set(data["sections"]) == {"buttock", "lumbar", "thoracic", "cervical"}
    assert set(data["elements"]) == {"buttock", "lower_torso", "upper_torso", "spine", "cervical"}
    for table, keys in ((data["sections"], PEAK_KEYS), (data["elements"], PEAK_KEYS | DEFLECTION_KEYS)):
        for peak in table.values():
            assert set(peak) == keys
            assert all(isinstance(v, float) and math.isfinite(v) for v in peak.values())
            assert peak["max_compression_N"] >= 0 and peak["max_tension_N"] >= 0


def test_cli_defaults_are_the_library_defaults(runner: CliRunner) -> None:
    """No options: the library's upthrow() and simulate() defaults, to the last digit."""
    result = run(runner, "simulate", "--model", "boileau-rakheja-1998", *SHORT, "--json")
    ok(result)
    model = sbhm.load_model("boileau-rakheja-1998")
    expected = sbhm.simulate(model, sbhm.upthrow(), duration=0.05, output_dt=None).peaks_dict()
    assert json.loads(result.stdout) == json.loads(json.dumps(expected))


def test_adaptive_json_dt_is_null(runner: CliRunner) -> None:
    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--solver", "adaptive", "--json")
    ok(result)
    solver = json.loads(result.stdout)["solver"]
    assert solver["method"] == "adaptive" and solver["dt"] is None and solver["steps"] > 0


@pytest.mark.parametrize(
    "args",
    [
        ["--peak-velocity", "5", "--rise-time", "0.01", "--flight-time", "0.02", "--stop-time", "0.004",
         "--restitution", "0.5", "--start", "0.005"],
        ["--excitation", "none"],
        ["--excitation", "halfsine", "--peak-acceleration", "100", "--pulse-duration", "0.01", "--start", "0.002"],
        ["--excitation", "sine", "--amplitude", "1", "--frequency", "5"],
        ["--solver", "rk4"],
        ["--solver", "rk4", "--dt", "5e-5"],
        ["--solver", "euler", "--dt", "5e-6"],
        ["--settle", "0.05"],
    ],
    ids=["upthrow-options", "none", "halfsine", "sine", "rk4", "rk4-dt", "euler-dt", "settle-seconds"],
)
def test_simulate_options(runner: CliRunner, args: list[str]) -> None:
    result = run(runner, "simulate", "--model", "sbhm", *SHORT, *args, "--json")
    ok(result)
    assert json.loads(result.stdout)["model"] == "sbhm"


def test_none_excitation_stays_at_static_load(runner: CliRunner) -> None:
    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "-e", "none", "--json")
    ok(result)
    lumbar = json.loads(result.stdout)["sections"]["lumbar"]
    # at rest in static equilibrium the lumbar carries the weight above it, unchanged
    weight = (8.62 + 28.49 + 5.31) * sbhm.GRAVITY
    assert lumbar["initial_N"] == pytest.approx(weight, rel=1e-9)
    assert lumbar["max_compression_N"] == pytest.approx(weight, rel=1e-6)


def test_table_excitation(runner: CliRunner, velocity_csv: Path) -> None:
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "-e", "table", "--input", str(velocity_csv))
    ok(result)
    assert "velocity table vel.csv" in result.stdout.splitlines()[0]


@pytest.mark.parametrize("quantity", [None, "acceleration", "velocity", "displacement"])
def test_csv_excitation(runner: CliRunner, accel_csv: Path, velocity_csv: Path, quantity: str | None) -> None:
    path = velocity_csv if quantity == "velocity" else accel_csv
    extra = [] if quantity is None else ["--quantity", quantity]
    result = run(runner, "simulate", "-m", "wan-schimmels-1995", *SHORT, "-e", "csv", "-i", str(path), *extra, "--json")
    ok(result)
    assert json.loads(result.stdout)["sections"]["lumbar"]["max_compression_N"] > 0


def test_csv_column_choice(runner: CliRunner, tmp_path: Path) -> None:
    path = write(tmp_path / "two.csv", "t,a1,a2\n0,0,0\n0.01,10,20\n0.02,0,0\n")
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "-e", "csv", "-i", str(path), "--column", "a2", "--json")
    ok(result)


def test_attachments(runner: CliRunner) -> None:
    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--seat", "--json")
    ok(result)
    assert "seat_base" in json.loads(result.stdout)["sections"]

    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--seat-mass", "20", "--json")
    ok(result)
    assert "seat_base" in json.loads(result.stdout)["sections"]

    result = run(runner, "simulate", "-m", "sbhm", "--duration", "0.1", "--seat-stiffness", "2e6", "--seat-damping", "1000",
                 "--headroom", "0.02", "--roof-stiffness", "1e6", "--roof-damping", "300", "--belt", "--json")
    ok(result)
    data = json.loads(result.stdout)
    assert "head_roof" in data["sections"] and "lap_belt" in data["elements"]
    # 10 m/s upthrow, 20 mm headroom: the head strikes the roof when the cab stops (~78 ms)
    assert data["sections"]["head_roof"]["max_compression_N"] > 0

    result = run(runner, "simulate", "-m", "wan-schimmels-1995", *SHORT, "--no-seat", "--json")
    ok(result)
    assert "seat_base" not in json.loads(result.stdout)["sections"]


def test_model_json_file(runner: CliRunner, tmp_path: Path) -> None:
    path = tmp_path / "my_model.json"
    sbhm.load_model("boileau-rakheja-1998").save(path)
    result = run(runner, "simulate", "--model", str(path), *SHORT, "--json")
    ok(result)
    assert json.loads(result.stdout)["model"] == "boileau-rakheja-1998"


# --------------------------------------------------------------------------- files


def test_out_writes_three_files(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "run1"
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "--out", str(out))
    ok(result)
    assert sorted(p.name for p in out.iterdir()) == ["forces.png", "peaks.json", "run.json", "timeseries.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run1"]  # no temporary folder left
    wrote = result.stdout.strip().splitlines()[-1]
    assert wrote.startswith("wrote ")
    for name in ("timeseries.csv", "peaks.json", "forces.png", "run.json"):
        assert str(out / name) in wrote
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time_s"
    assert {"seat_base", "buttock", "lumbar", "thoracic", "cervical"} <= set(header)
    rows = (out / "timeseries.csv").read_text().splitlines()[1:]
    assert len(rows) == 501  # 0.05 s every 1e-4 s (default --output-dt), both ends
    assert (out / "forces.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    peaks = json.loads((out / "peaks.json").read_text())
    assert set(peaks) == {"model", "solver", "warnings", "sections", "elements"}


def test_out_with_json_keeps_stdout_pure(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "nested" / "run"
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "--out", str(out), "--json", "--output-dt", "1e-3")
    ok(result)
    data = json.loads(result.stdout)
    assert data == json.loads((out / "peaks.json").read_text())
    assert result.stderr.startswith("wrote ")
    assert len((out / "timeseries.csv").read_text().splitlines()) == 1 + 51


def test_out_parquet(runner: CliRunner, tmp_path: Path) -> None:
    import pandas as pd

    out = tmp_path / "pq"
    result = run(runner, "simulate", "-m", "wan-schimmels-1995", *SHORT, "--out", str(out), "--format", "parquet")
    ok(result)
    assert sorted(p.name for p in out.iterdir()) == ["forces.png", "peaks.json", "run.json", "timeseries.parquet"]
    frame = pd.read_parquet(out / "timeseries.parquet")
    assert frame.index.name == "time_s"
    assert {"lumbar", "cervical", "spine.force_N"} <= set(frame.columns)


def test_out_into_existing_folder(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "existing"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    ok(run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--out", str(out)))
    assert sorted(p.name for p in out.iterdir()) == ["forces.png", "notes.txt", "peaks.json", "run.json", "timeseries.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing"]


def test_failed_write_leaves_nothing(runner: CliRunner, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(self, path):  # type: ignore[no-untyped-def]
        Path(path).write_text("partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(sbhm.result.Result, "save_peaks", boom)
    out = tmp_path / "deep" / "run"
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "--out", str(out))
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "No space left" in lines[0]
    assert list(tmp_path.iterdir()) == []  # no run, no partial folder, no created parent


# --------------------------------------------------------------------------- bad input


BAD_CSV = "time,accel\n0,0\n0.01,abc\n"


@pytest.mark.parametrize(
    "args",
    [
        ["--model", "no-such-model"],
        ["--model", "sbhm", "--peak-velocity", "-1"],
        ["--model", "sbhm", "--peak-velocity", "inf"],
        ["--model", "sbhm", "--dt", "nan"],
        ["--model", "sbhm", "--dt", "-1e-5"],
        ["--model", "sbhm", "--dt", "abc"],
        ["--model", "sbhm", "--duration", "0"],
        ["--model", "sbhm", "--dt", "0.01"],
        ["--model", "sbhm", "--solver", "rk4", "--dt", "0.01"],
        ["--model", "sbhm", "--solver", "leapfrog"],
        ["--model", "sbhm", "--excitation", "earthquake"],
        ["--model", "sbhm", "--excitation", "csv"],
        ["--model", "sbhm", "--excitation", "table"],
        ["--model", "sbhm", "--excitation", "csv", "--input", "BADCSV"],
        ["--model", "sbhm", "--excitation", "table", "--input", "BADCSV"],
        ["--model", "sbhm", "--excitation", "csv", "--input", "MISSING"],
        ["--model", "sbhm", "--excitation", "csv", "--input", "BADCSV", "--quantity", "jerk"],
        ["--model", "sbhm", "--excitation", "halfsine", "--peak-acceleration", "10"],
        ["--model", "sbhm", "--excitation", "sine", "--amplitude", "1", "--frequency", "0"],
        ["--model", "sbhm", "--amplitude", "1"],
        ["--model", "sbhm", "--restitution", "1.5"],
        ["--model", "sbhm", "--flight-time", "5"],
        ["--model", "sbhm", "--settle", "soon"],
        ["--model", "sbhm", "--settle", "-3"],
        ["--model", "sbhm", "--output-dt", "0"],
        ["--model", "sbhm", "--no-seat"],
        ["--model", "boileau-rakheja-1998", "--no-seat", "--seat-mass", "10"],
        ["--model", "boileau-rakheja-1998", "--seat-stiffness", "-5"],
        ["--model", "sbhm", "--headroom", "-0.01"],
        ["--model", "sbhm", "--roof-stiffness", "1e6"],
        ["--model", "sbhm", "--solver", "adaptive", "--dt", "1e-5"],
        ["--model", "BADCSV"],
        ["--model", "SEATED_JSON", "--seat"],
        ["--model", "BINARY"],
        ["--model", "sbhm", "--excitation", "csv", "--input", "BINARY"],
        ["--model", "sbhm", "--no-such-option"],
        ["--peak-velocity", "5"],
        ["--model", "sbhm", "--peak-velocity", "1e308"],
        ["--model", "sbhm", "--duration", "1e5"],
        ["--model", "sbhm", "--settle", "1e9"],
        ["--model", "sbhm", "--dt", "1e-12"],
        ["--model", "sbhm", "--seat-stiffness", "1e300"],
        ["--model", "sbhm", "--output-dt", "1", "--duration", "0.05"],
        ["--model", "sbhm", "--solver", "adaptive", "--output-dt", "1e-9"],
        ["--model", "LIST_SECTIONS"],
    ],
    ids=lambda a: " ".join(a),
)
def test_bad_input(runner: CliRunner, tmp_path: Path, args: list[str]) -> None:
    bad = write(tmp_path / "bad.csv", BAD_CSV)
    seated = tmp_path / "seated.json"
    sbhm.load_model("sbhm").save(seated)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00\x83garbage")
    data = sbhm.load_model("boileau-rakheja-1998").to_dict()
    data["sections"] = ["lumbar"]
    listed = tmp_path / "listed.json"
    listed.write_text(json.dumps(data))
    subst = {
        "BADCSV": str(bad), "MISSING": str(tmp_path / "missing.csv"), "SEATED_JSON": str(seated),
        "BINARY": str(binary), "LIST_SECTIONS": str(listed),
    }
    args = [subst.get(a, a) for a in args]
    out = tmp_path / "run"
    result = run(runner, "simulate", *args, "--out", str(out))
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.stdout + result.stderr
    assert result.stdout == ""
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "binary.json", "listed.json", "seated.json"]


@pytest.mark.parametrize("args", [["--format", "parquet"], ["--output-dt", "1e-3"]])
def test_file_options_need_out(runner: CliRunner, args: list[str]) -> None:
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, *args)
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ") and "--out" in result.stderr


def test_out_that_is_a_file(runner: CliRunner, tmp_path: Path) -> None:
    target = write(tmp_path / "file", "x")
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "--out", str(target))
    assert result.exit_code == 2 and result.stderr.startswith("error: --out")
    assert target.read_text() == "x"


def test_divergence_exits_1(runner: CliRunner, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    def diverge(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise sbhm.DivergenceError(0.0123, "element 'lumbar'")

    monkeypatch.setattr(sbhm, "simulate", diverge)
    result = run(runner, "simulate", "-m", "sbhm", *SHORT, "--out", str(tmp_path / "run"))
    assert result.exit_code == 1
    assert result.stderr.startswith("error: the run diverged at t = 0.0123 s in element 'lumbar'")
    assert len(result.stderr.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_unexpected_failure_is_one_line(runner: CliRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise ZeroDivisionError("oops")

    monkeypatch.setattr(sbhm, "simulate", broken)
    result = run(runner, "simulate", "-m", "sbhm", *SHORT)
    assert result.exit_code == 1
    assert result.stderr.startswith("error: unexpected failure (ZeroDivisionError: oops)")
    assert "Traceback" not in result.stderr


# --------------------------------------------------------------------------- as a process


def _env() -> dict[str, str]:
    """The environment, with this tree's sources first on the path (the test may run from
    another folder, where a relative PYTHONPATH=src would not find them)."""
    src = str(Path(sbhm.__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH")) if p)}


def test_python_m_sbhm(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "sbhm", "models", "--json"], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, env=_env())
    assert proc.returncode == 0, proc.stderr
    assert [m["name"] for m in json.loads(proc.stdout)] == list(sbhm.MODEL_NAMES)


def test_python_m_sbhm_cli(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "sbhm.cli", "simulate", "--model", "boileau-rakheja-1998", *SHORT, "--json"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path, env=_env())
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads(proc.stdout)) == {"model", "solver", "warnings", "sections", "elements"}

    bad = subprocess.run(
        [sys.executable, "-m", "sbhm.cli", "simulate", "--model", "sbhm", "--solver", "euler", "--dt", "0.01", "--out", "run"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path, env=_env(),
    )
    assert bad.returncode == 2
    assert bad.stderr.startswith("error: dt = 0.01 s is above the stability bound")
    assert "largest stable step" in bad.stderr
    assert len(bad.stderr.splitlines()) == 1 and bad.stdout == ""
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- the first compile


class _Index:
    def __init__(self, entries: dict) -> None:  # type: ignore[type-arg]
        self.entries = entries

    def _load_index(self) -> dict:  # type: ignore[type-arg]
        return self.entries


class _Cache:
    def __init__(self, entries: dict) -> None:  # type: ignore[type-arg]
        self._cache_file = _Index(entries)


class _Dispatcher:
    """What the notice reads of a numba dispatcher: its overloads and its cache index."""

    def __init__(self, overloads: dict, index: dict) -> None:  # type: ignore[type-arg]
        self.overloads = overloads
        self._cache = _Cache(index)


def test_is_cached_reads_overloads_and_the_index() -> None:
    from sbhm.cli.compile_notice import is_cached

    assert not is_cached(_Dispatcher({}, {}))  # never compiled, no (current) index on disk
    assert is_cached(_Dispatcher({"sig": object()}, {}))  # compiled in this process
    assert is_cached(_Dispatcher({}, {"sig": "entry"}))  # an index for the current source
    assert is_cached(object())  # not a numba dispatcher: never stop a run over a notice


def test_cold_cache_says_compiling_once(runner: CliRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    import sbhm.cli.compile_notice as notice

    monkeypatch.setattr(notice, "is_cached", lambda dispatcher: False)  # as after a fresh install
    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--json")
    ok(result)
    assert result.stderr.splitlines() == [notice.MESSAGE] == ["compiling the solver (once)…"]
    json.loads(result.stdout)  # stdout keeps the JSON alone


def test_warm_cache_says_nothing(runner: CliRunner) -> None:
    from sbhm.cli.compile_notice import cold_entry_points

    ok(run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--json"))  # compiled (or loaded) now
    assert cold_entry_points("euler") == []
    result = run(runner, "simulate", "-m", "boileau-rakheja-1998", *SHORT, "--json")
    ok(result)
    assert result.stderr == ""


def test_cold_cache_is_detected_without_compiling(tmp_path: Path) -> None:
    """In a fresh process with an empty numba cache every entry point is cold, and asking
    compiles nothing (the dispatchers stay without overloads; it takes well under a second
    of work, not the compile's tens of seconds; not timed here)."""
    code = (
        "from sbhm.cli.compile_notice import cold_entry_points, ENTRY_POINTS\n"
        "import sbhm.solvers.kernel as k\n"
        "cold = cold_entry_points('rk4')\n"
        "print(cold, [bool(getattr(k, n).overloads) for n in ENTRY_POINTS['rk4']])\n"
    )
    env = {**_env(), "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "['run_rk4', 'static_newton'] [False, False]"
