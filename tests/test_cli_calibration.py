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
from sbhm.elements import TabulatedStiffness

runner = CliRunner()


@pytest.fixture(scope="module")
def refs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """References from an SBHM whose lumbar stiffening is 1.3x the default (known truth)."""
    folder = tmp_path_factory.mktemp("refs")
    model = sbhm.load_model("sbhm")
    el = model.element("lumbar")
    k = list(el.law.spring.stiffness)
    k[-3:] = [1.3 * x for x in k[-3:]]
    truth = model.with_element(
        dataclasses.replace(el, law=dataclasses.replace(el.law, spring=TabulatedStiffness(el.law.spring.deflection, tuple(k))))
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
