"""`sbhm calibrate` and `sbhm compare`: a self-generated reference is recovered, files are
written whole, the fitted model loads everywhere, and bad input exits 2."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app
from sbhm.elements import SpringDamper, TabulatedStiffness

runner = CliRunner()


@pytest.fixture(scope="module")
def refs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """References from an SBHM whose lumbar stiffening is 1.3x the default (known truth)."""
    folder = tmp_path_factory.mktemp("refs")
    model = sbhm.load_model("sbhm")
    el = model.element("lumbar")
    law = el.law
    assert isinstance(law, SpringDamper) and isinstance(law.spring, TabulatedStiffness)
    k = list(law.spring.stiffness)
    k[-3:] = [1.3 * x for x in k[-3:]]
    truth = model.with_element(
        dataclasses.replace(el, law=dataclasses.replace(law, spring=TabulatedStiffness(law.spring.deflection, tuple(k))))
    )
    for v in (5, 10, 7.5):
        sbhm.simulate(truth, sbhm.upthrow(peak_velocity=v), duration=0.12, output_dt=1e-4).save(folder / f"ref{v:g}.csv")
    return folder


def test_calibrate_recovers_and_compare_predicts(refs: Path, tmp_path: Path) -> None:
    out = tmp_path / "fitted.json"
    plot = tmp_path / "fit.png"
    args = ["calibrate", "--model", "sbhm", "--case", f"{refs}/ref5.csv:upthrow:peak_velocity=5",
            "--case", f"{refs}/ref10.csv:upthrow:peak_velocity=10", "--channels", "lumbar,cervical",
            "--elements", "lumbar", "--out", str(out), "--plot", str(plot), "--json"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["success"] is True
    assert "iteration" in result.stderr  # progress is shown on stderr
    assert out.is_file() and plot.is_file()
    # the fitted model loads through load_model and the CLI, with its provenance
    data = json.loads(out.read_text())
    assert data["provenance"]["success"] is True
    assert len(data["provenance"]["cases"]) == 2
    fitted = sbhm.load_model(out)
    # the unseen 7.5 m/s case is predicted within 2 % peak lumbar force
    cmp = runner.invoke(app, ["compare", "--model", str(out), "--case", f"{refs}/ref7.5.csv:upthrow:7.5",
                              "--channels", "lumbar", "--json"])
    assert cmp.exit_code == 0, cmp.output
    score = json.loads(cmp.stdout)["scores"][0]
    assert abs(score["peak_error_relative"]) < 0.02
    assert score["iso18571"]["grade"] in ("excellent", "good")
    sim = runner.invoke(app, ["simulate", "--model", str(out), "--duration", "0.05", "--json"])
    assert sim.exit_code == 0 and json.loads(sim.stdout)["model"] == fitted.name


def test_cases_from_toml(refs: Path, tmp_path: Path) -> None:
    toml = tmp_path / "cases.toml"
    toml.write_text(
        f'[[case]]\nspec = "{refs}/ref5.csv:upthrow:peak_velocity=5"\nchannels = ["lumbar"]\nname = "five"\n'
    )
    result = runner.invoke(app, ["compare", "--model", "sbhm", "--cases", str(toml), "--json"])
    assert result.exit_code == 0, result.output
    scores = json.loads(result.stdout)["scores"]
    assert [(s["case"], s["channel"]) for s in scores] == [("five", "lumbar")]


def test_unmatchable_reference_is_an_honest_failure(tmp_path: Path) -> None:
    # a constant "lumbar force" cannot be produced by an upthrow: the fit ends, reports
    # success False and exits 1, with the best model still written and marked so
    t = np.arange(0.0, 0.08 + 1e-12, 1e-4)
    ref = tmp_path / "const.csv"
    ref.write_text("time_s,lumbar\n" + "".join(f"{float(a)!r},3000.0\n" for a in t))
    out = tmp_path / "fitted.json"
    result = runner.invoke(app, ["calibrate", "--model", "sbhm", "--case", f"{ref}:upthrow:5", "--channels", "lumbar",
                                 "--elements", "lumbar", "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert "did NOT meet the tolerance" in result.stdout
    assert json.loads(out.read_text())["provenance"]["success"] is False


@pytest.mark.parametrize(
    "args",
    [
        ["calibrate", "--model", "sbhm", "--out", "OUT"],
        ["calibrate", "--model", "sbhm", "--case", "REF5", "--out", "OUT", "--starts", "0"],
        ["calibrate", "--model", "sbhm", "--case", "nothing.csv:upthrow:5", "--out", "OUT"],
        ["calibrate", "--model", "sbhm", "--case", "REF5_NOEXC", "--out", "OUT"],
        ["calibrate", "--model", "sbhm", "--case", "REF5", "--units", "lumbar", "--out", "OUT"],
        ["calibrate", "--model", "nope", "--case", "REF5", "--out", "OUT"],
        ["compare", "--model", "sbhm", "--case", "REF5", "--channels", "knee"],
        ["compare", "--model", "sbhm", "--cases", "BADTOML"],
    ],
    ids=["no-case", "starts", "missing-file", "no-excitation", "units", "model", "channel", "toml"],
)
def test_calibration_bad_input(refs: Path, tmp_path: Path, args: list[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[[case]]\nfile = 3\n")
    subst = {"OUT": str(tmp_path / "fitted.json"), "REF5": f"{refs}/ref5.csv:upthrow:5", "REF5_NOEXC": f"{refs}/ref5.csv",
             "BADTOML": str(bad)}
    result = runner.invoke(app, [subst.get(a, a) for a in args])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert not (tmp_path / "fitted.json").exists()


# --------------------------------------------------------------------------- cases, --out, progress


@pytest.fixture(scope="module")
def runs(refs: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Two references written by `simulate --out` into a/ and b/: both are timeseries.csv."""
    folder = tmp_path_factory.mktemp("runs")
    for sub, v in (("a", "5"), ("b", "10")):
        (folder / sub).mkdir()
        (folder / sub / "timeseries.csv").write_bytes((refs / f"ref{v}.csv").read_bytes())
    return folder / "a" / "timeseries.csv", folder / "b" / "timeseries.csv"


def test_two_timeseries_csv_get_unique_names(runs: tuple[Path, Path]) -> None:
    a, b = runs
    result = runner.invoke(app, ["compare", "--model", "sbhm", "--case", f"{a}:upthrow:5", "--case", f"{b}:upthrow:10",
                                 "--channels", "lumbar", "--json"])
    assert result.exit_code == 0, result.output
    assert [s["case"] for s in json.loads(result.stdout)["scores"]] == ["a/timeseries", "b/timeseries"]


def test_case_names_given_on_the_command_line(runs: tuple[Path, Path], tmp_path: Path) -> None:
    a, b = runs
    out = tmp_path / "cmp"
    result = runner.invoke(app, ["compare", "--model", "sbhm", "--case", f"five={a}:upthrow:5",
                                 "--case", f"ten={b}:upthrow:peak_velocity=10", "--channels", "lumbar", "--json",
                                 "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [s["case"] for s in data["scores"]] == ["five", "ten"]
    assert sorted(p.name for p in out.iterdir()) == ["scores.json", "scores.png"]
    assert json.loads((out / "scores.json").read_text()) == data
    assert result.stderr.startswith("wrote ")


@pytest.mark.parametrize("target", ["missing-folder/fitted.json", "is-a-folder"])
def test_calibrate_checks_out_before_the_fit(refs: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, target: str) -> None:
    import sbhm.calibration

    def no_fit(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("the fit ran before --out was checked")

    monkeypatch.setattr(sbhm.calibration, "fit", no_fit)
    (tmp_path / "is-a-folder").mkdir()
    out = tmp_path / target
    result = runner.invoke(app, ["calibrate", "--model", "sbhm", "--case", f"{refs}/ref5.csv:upthrow:5", "--out", str(out)])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --out "), result.stderr
    assert ".partial" not in lines[0]


def _progress(stage: str, start: int, starts: int, iteration: int, cost: float):  # type: ignore[no-untyped-def]
    from sbhm.calibration import FitProgress

    return FitProgress(stage, start, starts, iteration, 3 * iteration, 100, 10 * iteration + start, cost, cost)  # type: ignore[arg-type]


def _feed(display, starts: int, iterations: int) -> None:  # type: ignore[no-untyped-def]
    """The callbacks of fit(): per start "start", its iterations and "start_done", then "done"."""
    cost = 1.0
    for s in range(1, starts + 1):
        display(_progress("start", s, starts, 0, cost))
        for i in range(1, iterations + 1):
            cost *= 0.5
            display(_progress("iteration", s, starts, i, cost))
        display(_progress("start_done", s, starts, iterations, cost))
    display(_progress("done", starts, starts, iterations, cost))


def test_progress_plain_lines_off_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    """Off a terminal: a line per start begun and ended (not one per iteration), numbered
    1/2 and 2/2 (they read "start 2/1" before)."""
    from sbhm.cli.calibrate import FitDisplay

    with FitDisplay(live=False) as display:
        _feed(display, starts=2, iterations=50)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 5, lines
    assert lines[0].startswith("start 1/2 begins") and "cost 1" in lines[0]
    assert lines[1].startswith("start 1/2 ended") and lines[1].endswith("· 50 iterations")
    assert lines[2].startswith("start 2/2 begins")
    assert lines[3].startswith("start 2/2 ended") and lines[3].endswith("· 50 iterations")
    assert "fit done" in lines[4]
    assert not any("2/1" in ln or "3/2" in ln for ln in lines)


def test_progress_one_live_display_a_bar_per_start() -> None:
    from sbhm.cli.calibrate import FitDisplay

    with FitDisplay(live=True) as display:
        _feed(display, starts=3, iterations=4)
        tasks = display.progress.tasks
        assert [t.fields["which"] for t in tasks] == ["1/3", "2/3", "3/3"]
        assert all(t.finished for t in tasks)  # a bar per start, full once the start ended
        assert all("cost" in t.fields["status"] for t in tasks)
        assert "iteration 4" in tasks[-1].fields["status"]


def test_progress_bar_fills_with_the_evaluation_budget() -> None:
    from sbhm.cli.calibrate import FitDisplay

    with FitDisplay(live=True) as display:
        display(_progress("start", 1, 1, 0, 1.0))
        display(_progress("iteration", 1, 1, 10, 0.5))  # 30 of 100 evaluations
        (task,) = display.progress.tasks
        assert task.completed == pytest.approx(0.3) and not task.finished
