"""Study reports: statistics against closed forms on a synthetic full grid, and the page.

The grid: peak velocity v in {5, 7.5, 10} m/s x seat damping c in {1000, 2000, 4000} N s/m x
occupant in {5F, 50M, 95M}, with lumbar = 1000 v + 0.5 c + offset(occupant) [N] (offsets 0,
500, 1000 N) and dri = 2 v. On a full grid of an additive function the main effect of an axis
is the range of its own term: 5000 N for v, 1500 N for c, 1000 N for the occupant; a cell of
the (v, c) heat map is 1000 v + 0.5 c + 500 N (the mean offset). One more run diverged and
must be left out of every statistic.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app
from sbhm.report.render import render_study
from sbhm.report.study import heat_map, levels, load_study, main_effects, pass_rates, worst_runs

V = (5.0, 7.5, 10.0)
C = (1000.0, 2000.0, 4000.0)
OCCUPANT = {"5F": 0.0, "50M": 500.0, "95M": 1000.0}
LUMBAR_LIMIT = 6672.0
DRI_LIMIT = 17.7


def lumbar(v: float, c: float, o: str) -> float:
    return 1000.0 * v + 0.5 * c + OCCUPANT[o]


def grid_results() -> pd.DataFrame:
    """The synthetic grid of the module docstring as results.parquet holds it."""
    rows: list[dict[str, Any]] = []
    for i, (v, c, o) in enumerate(itertools.product(V, C, OCCUPANT)):
        f = lumbar(v, c, o)
        rows.append({
            "run": i, "excitation.peak_velocity": v, "elements.seat_base.law.damping": c, "occupant": o,
            "lumbar.max_compression_N": f, "lumbar.t_max_compression_s": 0.08, "cervical.max_compression_N": 0.3 * f,
            "seat_base.max_compression_m": 1e-5 * c,
            "criteria.lumbar_compression.value": f, "criteria.lumbar_compression.limit": LUMBAR_LIMIT,
            "criteria.lumbar_compression.passed": f <= LUMBAR_LIMIT,
            "criteria.dri.value": 2 * v, "criteria.dri.limit": DRI_LIMIT, "criteria.dri.passed": 2 * v <= DRI_LIMIT,
            "status": "ok",
        })
    rows.append({"run": len(rows), "excitation.peak_velocity": 12.0, "elements.seat_base.law.damping": 1000.0, "occupant": "50M",
                 "status": "diverged"})
    return pd.DataFrame(rows)


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    out = tmp_path / "study"
    out.mkdir()
    grid_results().to_parquet(out / "results.parquet")
    (out / "study.toml").write_text('[study]\nname = "grid"\n[excitation]\nkind = "upthrow"\npeak_velocity = [5.0, 7.5, 10.0]\n')
    return out


def test_columns_are_read_as_axes_peaks_and_criteria(folder: Path) -> None:
    study = load_study(folder)
    assert study.name == "grid"
    assert study.axes == ("excitation.peak_velocity", "elements.seat_base.law.damping", "occupant")
    assert study.peaks == ("lumbar.max_compression_N", "lumbar.t_max_compression_s", "cervical.max_compression_N",
                           "seat_base.max_compression_m")
    assert study.criteria == ("lumbar_compression", "dri")
    assert len(study.results) == 28 and len(study.ok) == 27


def test_main_effects_are_the_ranges_of_the_additive_terms(folder: Path) -> None:
    effects = main_effects(load_study(folder), "lumbar.max_compression_N")
    assert [e["axis"] for e in effects] == ["excitation.peak_velocity", "elements.seat_base.law.damping", "occupant"]
    assert [e["effect"] for e in effects] == pytest.approx([5000.0, 1500.0, 1000.0], abs=1e-9)
    v = effects[0]
    assert (v["low_level"], v["high_level"]) == (5.0, 10.0)
    mean_c, mean_o = np.mean([0.5 * c for c in C]), np.mean(list(OCCUPANT.values()))
    assert v["low"] == pytest.approx(5000.0 + mean_c + mean_o) and v["high"] == pytest.approx(10000.0 + mean_c + mean_o)
    assert (effects[2]["low_level"], effects[2]["high_level"]) == ("5F", "95M")


def test_pass_rates_overall_and_per_occupant(folder: Path) -> None:
    rates = {r["criterion"]: r for r in pass_rates(load_study(folder))}
    grid = list(itertools.product(V, C, OCCUPANT))
    ok_lumbar = [lumbar(v, c, o) <= LUMBAR_LIMIT for v, c, o in grid]
    ok_dri = [2 * v <= DRI_LIMIT for v, _, _ in grid]
    assert (rates["lumbar_compression"]["passed"], rates["lumbar_compression"]["runs"]) == (sum(ok_lumbar), 27)
    assert (rates["dri"]["passed"], rates["dri"]["runs"]) == (sum(ok_dri), 27)
    assert rates["all"]["passed"] == sum(a and b for a, b in zip(ok_lumbar, ok_dri))
    per = {g["level"]: g for g in rates["lumbar_compression"]["groups"]}
    assert list(per) == list(OCCUPANT)
    for o in OCCUPANT:
        expected = sum(lumbar(v, c, o) <= LUMBAR_LIMIT for v, c in itertools.product(V, C))
        assert (per[o]["passed"], per[o]["runs"]) == (expected, 9)
        assert per[o]["rate"] == pytest.approx(expected / 9)


def test_worst_runs_and_heat_map(folder: Path) -> None:
    study = load_study(folder)
    worst = worst_runs(study, "lumbar.max_compression_N", n=3)
    assert [w["key"] for w in worst] == [13000.0, 12500.0, 12000.0]
    assert worst[0]["axes"] == {"excitation.peak_velocity": 10.0, "elements.seat_base.law.damping": 4000.0, "occupant": "95M"}
    assert worst[0]["failed"] == ["lumbar_compression", "dri"]
    table = heat_map(study, "lumbar.max_compression_N", "elements.seat_base.law.damping", "excitation.peak_velocity")
    assert list(table.index) == list(V) and list(table.columns) == list(C)
    for v, c in itertools.product(V, C):
        assert table.loc[v, c] == pytest.approx(1000 * v + 0.5 * c + 500.0)
    with pytest.raises(sbhm.InputError, match="key must be one of the study's peak columns"):
        worst_runs(study, "lumbar")
    with pytest.raises(sbhm.InputError, match="two different axes"):
        heat_map(study, "lumbar.max_compression_N", "occupant", "occupant")


def test_a_sampled_axis_is_binned_into_quantiles() -> None:
    values = pd.Series(np.linspace(0.0, 1.0, 100))
    binned = levels(values, bins=5)
    assert binned.nunique() == 5 and (binned.value_counts() == 20).all()
    assert levels(pd.Series([1.0, 2.0, 1.0])).tolist() == [1.0, 2.0, 1.0]  # few values stay as they are


def test_bad_study_folders_are_refused(folder: Path, tmp_path: Path) -> None:
    frame = grid_results()
    frame.drop(columns="status").to_parquet(folder / "results.parquet")
    with pytest.raises(sbhm.InputError, match="the column 'status' is missing"):
        load_study(folder)
    frame.assign(run=0).to_parquet(folder / "results.parquet")
    with pytest.raises(sbhm.InputError, match="run ids must be unique"):
        load_study(folder)
    frame.drop(columns="criteria.dri.limit").to_parquet(folder / "results.parquet")
    with pytest.raises(sbhm.InputError, match="criterion dri needs the column criteria.dri.limit"):
        load_study(folder)
    with pytest.raises(sbhm.InputError, match="has no results.parquet"):
        load_study(tmp_path / "nothing")


def _tree(path: Path) -> Any:
    import html5lib

    parser = html5lib.HTMLParser(strict=True, namespaceHTMLElements=False)
    tree = parser.parse(path.read_text())
    assert parser.errors == []
    return tree


def _text(el: Any) -> str:
    return " ".join("".join(el.itertext()).split())


def test_study_page(folder: Path) -> None:
    result = CliRunner().invoke(app, ["report", str(folder), "--dpi", "60"])
    assert result.exit_code == 0, result.output
    tree = _tree(folder / "report.html")
    assert tree.findall(".//script") == []
    assert all((el.get("src") or "data:").startswith("data:") for el in tree.iter())
    study = load_study(folder)
    rates = {r["criterion"]: r for r in pass_rates(study)}
    failing = 27 - rates["all"]["passed"]
    banner = _text(tree.find(".//header/p[@id='verdict']"))
    assert banner == f"FAIL {failing} of 27 finished runs ({failing / 27 * 100:.1f} %) exceed at least one limit."
    rows = tree.findall(".//table[@id='pass-rates']/tbody/tr")
    assert [r.get("data-criterion") for r in rows] == ["lumbar_compression", "dri", "all"]
    cells = rows[0].findall("td")
    r = rates["lumbar_compression"]
    assert _text(cells[1]) == f"{r['rate'] * 100:.1f} % ({r['passed']}/27)"
    assert [_text(th) for th in tree.findall(".//table[@id='pass-rates']/thead/tr/th")][2:] == [f"occupant {o}" for o in OCCUPANT]
    worst = tree.findall(".//table[@id='worst']/tbody/tr")
    assert len(worst) == 10 and worst[0].get("data-run") == "26"
    assert {f.get("id") for f in tree.findall(".//figure")} == {"fig-tornado", "fig-heatmap"}
    assert "1 of 28 runs gave no numbers (1 diverged)" in _text(tree.find(".//ul[@id='warnings']"))
    assert [a.get("data-axis") for a in tree.findall(".//table[@id='axes']/tbody/tr")] == list(study.axes)


def test_study_page_without_criteria(folder: Path, tmp_path: Path) -> None:
    frame = grid_results()
    frame[[c for c in frame.columns if not c.startswith("criteria.")]].to_parquet(folder / "results.parquet")
    (folder / "study.toml").unlink()
    (folder / "study.json").write_text(json.dumps({"kind": "study", "name": "plain", "sbhm_version": "0.1.0", "created": "today"}))
    out = render_study(folder, tmp_path / "plain.html", key="seat_base.max_compression_m", heatmap=("occupant", "excitation.peak_velocity"))
    tree = _tree(out)
    assert _text(tree.find(".//header/p[@id='verdict']")).startswith("NOT ASSESSED")
    assert tree.find(".//table[@id='pass-rates']") is None
    assert "Study report: plain" in _text(tree.find(".//h1"))
    assert "seat_base.max_compression_m [mm]" in _text(tree.find(".//table[@id='worst']/thead"))
    assert "no study.toml" in _text(tree.find(".//ul[@id='warnings']"))
