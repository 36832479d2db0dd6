"""`sbhm modes` and `sbhm response`: JSON keys, files, bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app

runner = CliRunner()


def test_modes_json_keys_and_values() -> None:
    result = runner.invoke(app, ["modes", "--model", "boileau-rakheja-1998", "--seat", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    modes = sbhm.modes(sbhm.load_model("boileau-rakheja-1998", seat=True))
    assert data == json.loads(json.dumps(modes.to_dict()))  # the library's JSON, not the CLI's own
    assert set(data) == {"model", "at", "natural_frequencies_hz", "damped", "overdamped", "mode_shapes"}
    assert all(set(d) == {"frequency_hz", "natural_frequency_hz", "damping_ratio"} for d in data["damped"])
    assert all(set(d) == {"decay_rate_1_s", "time_constant_s"} for d in data["overdamped"])
    np.testing.assert_allclose(data["natural_frequencies_hz"], modes.natural_frequencies_hz)
    assert set(data["mode_shapes"]) == {"seat", "pelvis", "lower_torso", "upper_torso", "head"}


def test_modes_table_runs() -> None:
    result = runner.invoke(app, ["modes", "--model", "sbhm"])
    assert result.exit_code == 0 and "natural frequencies [Hz]" in result.stdout


@pytest.mark.parametrize("quantity", ["stht", "apms", "dpmi"])
def test_response_json_keys_and_grid(quantity: str) -> None:
    result = runner.invoke(
        app, ["response", "--model", "wan-schimmels-1995", "--quantity", quantity, "--points", "11", "--fmin", "1", "--fmax", "11", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"model", "quantity", "at", "node", "unit", "frequency_hz", "magnitude", "phase_deg", "peak"}
    assert set(data["peak"]) == {"frequency_hz", "magnitude"}
    np.testing.assert_allclose(data["frequency_hz"], np.linspace(1, 11, 11))  # linear grid by default
    direct = sbhm.frequency_response(sbhm.load_model("wan-schimmels-1995"), np.linspace(1, 11, 11), quantity)
    np.testing.assert_allclose(data["magnitude"], direct.magnitude)
    assert data == json.loads(json.dumps(direct.to_dict()))  # the library's JSON, not the CLI's own


def test_response_log_grid_and_all_models_with_files(tmp_path: Path) -> None:
    out = tmp_path / "resp"
    result = runner.invoke(app, ["response", "--model", "all", "--seat", "--log", "--points", "5", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [d["model"] for d in data] == list(sbhm.MODEL_NAMES)
    np.testing.assert_allclose(data[0]["frequency_hz"], np.geomspace(0.5, 20.0, 5))
    assert sorted(p.name for p in out.iterdir()) == ["response.json", "response.png"]
    assert json.loads((out / "response.json").read_text()) == data


@pytest.mark.parametrize(
    "args",
    [
        ["response", "--model", "sbhm", "--fmin", "5", "--fmax", "1"],
        ["response", "--model", "sbhm", "--fmin", "-1"],
        ["response", "--model", "sbhm", "--points", "1"],
        ["response", "--model", "sbhm", "--quantity", "speed"],
        ["response", "--model", "nope"],
        ["modes", "--model", "nope"],
        ["modes", "--model", "sbhm", "--no-seat"],
    ],
    ids=lambda a: " ".join(a),
)
def test_vibration_bad_input(tmp_path: Path, args: list[str]) -> None:
    out = tmp_path / "o"
    extra = ["--out", str(out)] if args[0] == "response" else []
    result = runner.invoke(app, args + extra)
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert not out.exists()


def test_ride_command(tmp_path: Path) -> None:
    t = np.arange(0.0, 3.0 + 1e-9, 1e-3)
    csv = tmp_path / "floor.csv"
    csv.write_text("time_s,a_m_s2\n" + "\n".join(f"{a},{b}" for a, b in zip(t, 0.8 * np.sin(2 * np.pi * 4 * t))) + "\n")
    result = runner.invoke(app, ["ride", "--model", "boileau-rakheja-1998", "--seat", "--input", str(csv), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data["head"]) == {"a_w_m_s2", "mtvv_m_s2", "vdv_m_s175", "crest_factor"}
    assert data["duration_s"] == pytest.approx(3.0)
    table = runner.invoke(app, ["ride", "--model", "sbhm", "--input", str(csv)])
    assert table.exit_code == 0 and "a_w [m/s^2]" in table.stdout
    bad = runner.invoke(app, ["ride", "--model", "sbhm", "--input", str(csv), "--sample-rate", "100"])
    assert bad.exit_code == 2 and bad.stderr.startswith("error: ") and len(bad.stderr.splitlines()) == 1


# --------------------------------------------------------------------------- modes: one row per mode


@pytest.mark.parametrize("name", sbhm.MODEL_NAMES)
def test_modes_sorted_by_frequency_pairs_once_overdamped_once(name: str) -> None:
    md = sbhm.modes(sbhm.load_model(name))
    lin = sbhm.linearise(sbhm.load_model(name))
    # the library: oscillatory modes by damped frequency, then the real roots by decay rate
    freqs = [d.frequency_hz for d in md.oscillatory]
    assert freqs == sorted(freqs) and all(f > 0 for f in freqs)
    assert md.damped == md.oscillatory + md.overdamped
    rates = [-d.eigenvalue.real for d in md.overdamped]
    assert rates == sorted(rates) and all(r > 0 for r in rates)
    # every eigenvalue of the state matrix once: a conjugate pair is one mode, a real root one root
    assert 2 * len(md.oscillatory) + len(md.overdamped) == 2 * lin.dof
    data = md.to_dict()
    assert [d["frequency_hz"] for d in data["damped"]] == freqs
    assert [d["decay_rate_1_s"] for d in data["overdamped"]] == pytest.approx(rates)
    assert all(d["time_constant_s"] == pytest.approx(1.0 / d["decay_rate_1_s"]) for d in data["overdamped"])
    # the command prints one row per damped mode, in that order, and the overdamped roots once
    result = runner.invoke(app, ["modes", "--model", name])
    assert result.exit_code == 0, result.output
    rows = [ln.split("│") for ln in result.stdout.splitlines() if "│" in ln]
    numbered = [r for r in rows if r[0].strip().isdigit()]
    assert [int(r[0]) for r in numbered] == list(range(1, len(freqs) + 1))
    assert [float(r[1]) for r in numbered] == pytest.approx(freqs, abs=5e-4)
    assert all(float(r[1]) > 0 for r in numbered)  # no 0.000 Hz row for a real root
    overdamped = [r for r in rows if r[0].strip() == "overdamped"]
    assert len(overdamped) == (1 if rates else 0)
    if rates:
        shown = [float(x) for x in re.findall(r"[\d.]+(?:e[+-]?\d+)?", overdamped[0][2].split("decay rates")[1].split("1/s")[0])]
        assert shown == pytest.approx(rates, rel=1e-3)


def test_br_has_real_roots_and_they_are_not_listed_as_modes() -> None:
    """Boileau-Rakheja's heavy lumbar and thoracic dampers give real roots (docs/frequency.md):
    they used to print as damped modes "0.000 Hz, ratio 1.000" between the others."""
    md = sbhm.modes(sbhm.load_model("boileau-rakheja-1998"))
    assert len(md.overdamped) == 4 and len(md.oscillatory) == 2
    assert all(d["frequency_hz"] > 0 for d in md.to_dict()["damped"])


# --------------------------------------------------------------------------- response --log


def test_response_log_plots_a_log_axis(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sbhm.plotting

    seen: dict[str, object] = {}
    original = sbhm.plotting.plot_responses

    def spy(responses, **kwargs):  # type: ignore[no-untyped-def]
        fig = original(responses, **kwargs)
        seen["xscale"] = [ax.get_xscale() for ax in fig.axes]
        return fig

    monkeypatch.setattr(sbhm.plotting, "plot_responses", spy)
    for flag, scale in ((["--log"], "log"), ([], "linear")):
        out = tmp_path / f"r{scale}"
        result = runner.invoke(app, ["response", "--model", "sbhm", "--points", "7", *flag, "--out", str(out)])
        assert result.exit_code == 0, result.output
        assert seen["xscale"] == [scale, scale]
        grid = json.loads((out / "response.json").read_text())["frequency_hz"]
        expected = np.geomspace(0.5, 20.0, 7) if scale == "log" else np.linspace(0.5, 20.0, 7)
        np.testing.assert_allclose(grid, expected, rtol=1e-12)


def test_frequency_grid_checks_its_range() -> None:
    from sbhm.frequency import frequency_grid

    np.testing.assert_allclose(frequency_grid(1.0, 100.0, 3, log=True), [1.0, 10.0, 100.0], rtol=1e-12)
    for args in ((0.0, 1.0, 5), (5.0, 1.0, 5), (1.0, 2.0, 1), (1.0, 2.0, 100_001), (1.0, float("inf"), 5), (1.0, 2.0, 2.5)):
        with pytest.raises(sbhm.InputError):
            frequency_grid(*args)  # type: ignore[arg-type]
