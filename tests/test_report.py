"""Run reports without a browser: run.json, the HTML's content and validity, the command.

The browser tests (headless Chromium) are in test_report_browser.py.
"""

from __future__ import annotations

import base64
import hashlib
import json
import shutil
import struct
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app
from sbhm.report import load_run, render_run, run_record
from sbhm.report.record import run_title
from sbhm.report.render import fmt_margin, fmt_number

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]


def _simulate(*args: str) -> Any:
    result = runner.invoke(app, ["simulate", *args])
    assert result.exit_code == 0, result.output
    return result


@pytest.fixture(scope="module")
def failing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("fail") / "run"
    _simulate("--model", "sbhm", "--peak-velocity", "10", "--headroom", "0.05", "--assess", "--out", str(out), "--report")
    return out


@pytest.fixture(scope="module")
def passing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pass") / "run"
    _simulate("--model", "sbhm", "--excitation", "halfsine", "--peak-acceleration", "20", "--pulse-duration", "0.05",
              "--duration", "0.3", "--assess", "--out", str(out), "--report")
    return out


@pytest.fixture(scope="module")
def unassessed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plain") / "run"
    _simulate("--model", "boileau-rakheja-1998", "--seat", "--belt", "--duration", "0.2", "--solver", "rk4", "--out", str(out),
              "--format", "parquet", "--report")
    return out


def _tree(html: str) -> Any:
    import html5lib

    return html5lib.parse(html, treebuilder="etree", namespaceHTMLElements=False)


def _text(el: Any) -> str:
    return " ".join("".join(el.itertext()).split())


# --------------------------------------------------------------------------- run.json


def test_simulate_report_writes_run_json_and_the_page(failing: Path) -> None:
    assert sorted(p.name for p in failing.iterdir()) == [
        "assessment.png", "criteria.json", "forces.png", "peaks.json", "report.html", "run.json", "timeseries.csv"
    ]
    assert sorted(p.name for p in failing.parent.iterdir()) == ["run"]  # no temporary folder left


def test_run_json_names_what_was_run(failing: Path) -> None:
    rec = json.loads((failing / "run.json").read_text())
    peaks = json.loads((failing / "peaks.json").read_text())
    assert rec["kind"] == "run" and rec["schema"] == 1 and rec["sbhm_version"] == sbhm.__version__
    assert rec["model"]["name"] == "sbhm" and rec["model"]["source"] == "sbhm" and "project's own" in rec["model"]["citation"]
    assert rec["seat"] == {"mass_kg": 12.0, "stiffness_N_m": 1e6, "damping_Ns_m": 2000.0, "source": rec["seat"]["source"]}
    assert "project default" in rec["seat"]["source"]
    assert rec["roof"]["headroom_m"] == 0.05 and rec["roof"]["stiffness_N_m"] == 2e6 and rec["belt"] is None
    params = rec["excitation"]["parameters"]
    assert rec["excitation"]["kind"] == "upthrow" and rec["excitation"]["label"] == "upthrow 10 m/s"
    # given and default parameters alike (the defaults of sbhm.upthrow)
    assert params["peak_velocity"] == {"value": 10.0, "unit": "m/s"}
    assert params["rise_time"] == {"value": 0.02, "unit": "s"} and params["restitution"] == {"value": 0.3, "unit": "-"}
    assert rec["solver"] == {"method": "adaptive", "dt_s": None, "steps": peaks["solver"]["steps"],
                             "rhs_evaluations": peaks["solver"]["rhs_evaluations"]}
    assert rec["settle"] == "static" and rec["duration_s"] == 0.5 and rec["output_dt_s"] == 1e-4
    assert rec["assessment"]["filtered"] is True and rec["inputs"] == []
    assert any("seat's parameters are the project's defaults" in w for w in rec["warnings"])
    assert any(w.startswith("Assessment: iso2631_vdv") for w in rec["warnings"])
    assert run_title(rec).startswith("sbhm · occupant as published") and "roof 50 mm headroom" in run_title(rec)


def test_run_record_hashes_input_files(tmp_path: Path) -> None:
    model_file = tmp_path / "mine.json"
    sbhm.load_model("wan-schimmels-1995").save(model_file)
    floor = tmp_path / "floor.csv"
    floor.write_text("t,a\n0,0\n0.01,5\n0.02,0\n")
    model = sbhm.load_model(str(model_file), seat=sbhm.Seat(mass=20.0))
    exc = sbhm.from_csv(floor)
    res = sbhm.simulate(model, exc, duration=0.05, solver="rk4")
    rec = run_record(model, exc, res, model_source=model_file, excitation_kind="csv",
                     excitation_parameters={"input": floor, "column": None, "quantity": "acceleration"},
                     seat=sbhm.Seat(mass=20.0), duration=0.05, input_files={"excitation": floor}, created="2026-01-01T00:00:00+00:00")
    assert rec["inputs"] == [
        {"role": "model", "path": str(model_file), "bytes": model_file.stat().st_size,
         "sha256": hashlib.sha256(model_file.read_bytes()).hexdigest()},
        {"role": "excitation", "path": str(floor), "bytes": floor.stat().st_size, "sha256": hashlib.sha256(floor.read_bytes()).hexdigest()},
    ]
    assert rec["seat"]["mass_kg"] == 20.0 and rec["seat"]["source"].startswith("given")
    assert rec["excitation"]["parameters"]["input"] == {"value": str(floor), "unit": "file"}
    assert rec["created"] == "2026-01-01T00:00:00+00:00"
    json.dumps(rec, allow_nan=False)  # plain JSON


def test_run_record_refuses_bad_input(tmp_path: Path) -> None:
    model = sbhm.load_model("wan-schimmels-1995")
    res = sbhm.simulate(model, None, duration=0.01, solver="rk4")
    with pytest.raises(sbhm.InputError, match="result must be a sbhm Result"):
        run_record(model, sbhm.no_motion(), "nope", model_source="wan-schimmels-1995", excitation_kind="none", duration=0.01)  # type: ignore[arg-type]
    with pytest.raises(sbhm.InputError, match=r"input_files\['excitation'\]: .* is not a readable file"):
        run_record(model, sbhm.no_motion(), res, model_source="wan-schimmels-1995", excitation_kind="none", duration=0.01,
                   input_files={"excitation": tmp_path / "missing.csv"})
    with pytest.raises(sbhm.InputError, match="excitation parameter peak must be finite"):
        run_record(model, sbhm.no_motion(), res, model_source="wan-schimmels-1995", excitation_kind="halfsine", duration=0.01,
                   excitation_parameters={"peak": float("nan")})


def test_a_folder_reads_back_as_the_run(tmp_path: Path) -> None:
    model = sbhm.load_model("sbhm")
    res = sbhm.simulate(model, sbhm.upthrow(peak_velocity=5.0), duration=0.1)
    folder = tmp_path / "run"
    folder.mkdir()
    res.save(folder / "timeseries.csv")
    res.save_peaks(folder / "peaks.json")
    back = load_run(folder).result()
    assert back.section_names == res.section_names and back.element_names == res.element_names and back.node_names == res.node_names
    for name in res.section_names:
        assert back.peaks()[name] == res.peaks()[name]  # peaks exactly as recorded
        assert max(abs(back.section(name) - res.section(name))) <= 1e-8 * max(1.0, max(abs(res.section(name))))
    assert back.node("base", "a") == pytest.approx(res.node("base", "a"), rel=1e-8, abs=1e-9)
    (folder / "peaks.json").write_text("{}")
    with pytest.raises(sbhm.InputError, match="peaks.json: .* must hold model, solver, sections and elements"):
        load_run(folder)


# --------------------------------------------------------------------------- the page


def test_page_is_valid_html_and_self_contained(failing: Path) -> None:
    import html5lib

    html = (failing / "report.html").read_text()
    parser = html5lib.HTMLParser(strict=True, namespaceHTMLElements=False)
    tree = parser.parse(html)  # raises on the first parse error (unclosed or misnested tags, bad doctype...)
    assert parser.errors == []
    assert tree.findall(".//script") == []
    for el in tree.iter():
        for attr in ("src", "href", "srcset", "poster", "data"):
            value = el.get(attr)
            assert value is None or value.startswith(("data:", "#")), f"<{el.tag} {attr}={value[:60]!r}>"
    style = "".join(_text(s) for s in tree.findall(".//style"))
    assert "url(" not in style and "@import" not in style and "@font-face" not in style
    csp = tree.find(".//meta[@http-equiv='Content-Security-Policy']").get("content")
    assert "default-src 'none'" in csp and "img-src data:" in csp
    assert tree.find(".//meta[@name='viewport']") is not None
    assert "@page { size: A4" in html


def test_criteria_table_and_verdicts(failing: Path) -> None:
    tree = _tree((failing / "report.html").read_text())
    recorded = json.loads((failing / "criteria.json").read_text())["criteria"]
    rows = tree.findall(".//table[@id='criteria']/tbody/tr")
    assert [r.get("data-criterion") for r in rows] == list(recorded)
    for row, (name, c) in zip(rows, recorded.items()):
        cells = row.findall("td")
        assert len(cells) == 7
        verdict = cells[5]
        assert _text(verdict) == ("PASS" if c["passed"] else "FAIL")
        assert ("pass" if c["passed"] else "fail") in verdict.get("class").split()  # the colour
        assert _text(cells[4]) == fmt_margin(c["margin"]) and _text(cells[6]) == c["source"]
        assert _text(cells[2]) == fmt_number(c["limit"]).replace("\u202f", " ")


def test_failed_run_says_fail_first(failing: Path) -> None:
    tree = _tree((failing / "report.html").read_text())
    assert _text(tree.find(".//title")).startswith("FAIL")
    banner = tree.find(".//header/p[@id='verdict']")
    recorded = json.loads((failing / "criteria.json").read_text())["criteria"]
    failed = sum(not c["passed"] for c in recorded.values())
    assert _text(banner).startswith(f"FAIL {failed} of {len(recorded)} criteria exceed their limits")
    body = _text(tree.find(".//body"))
    assert body.index("FAIL") < body.index("What was run")


def test_passing_run_says_pass_and_nowhere_fail(passing: Path) -> None:
    tree = _tree((passing / "report.html").read_text())
    banner = tree.find(".//header/p[@id='verdict']")
    assert _text(banner) == "PASS All 6 criteria are within their limits."
    assert "FAIL" not in _text(tree.find(".//body"))
    assert [_text(r.findall("td")[5]) for r in tree.findall(".//table[@id='criteria']/tbody/tr")] == ["PASS"] * 6


def test_what_was_run_peaks_warnings_and_figures(failing: Path) -> None:
    html = (failing / "report.html").read_text()
    tree = _tree(html)
    facts = dict(zip((_text(d) for d in tree.findall(".//dl[@class='facts']/dt")), (_text(d) for d in tree.findall(".//dl[@class='facts']/dd"))))
    assert facts["Seat"].startswith("12 kg on 1e+06 N/m, 2000 N s/m")
    assert facts["Roof"].startswith("50 mm headroom, 2e+06 N/m, 500 N s/m")
    assert facts["Belt"] == "none"
    assert facts["Excitation"].startswith("upthrow 10 m/s (upthrow) peak_velocity = 10 m/s; rise_time = 0.02 s")
    steps = f"{json.loads((failing / 'peaks.json').read_text())['solver']['steps']:,}".replace(",", " ")
    assert facts["Solver"].startswith(f"adaptive (error-controlled steps), {steps} steps")
    assert facts["sbhm"].startswith(f"version {sbhm.__version__}")
    peaks = json.loads((failing / "peaks.json").read_text())["sections"]
    rows = tree.findall(".//table[@id='peaks']/tbody/tr")
    assert [r.get("data-name") for r in rows] == list(peaks)
    lumbar = next(r for r in rows if r.get("data-name") == "lumbar").findall("td")
    assert _text(lumbar[2]) == fmt_number(peaks["lumbar"]["max_compression_N"] / 1e3).replace("\u202f", " ")
    assert _text(lumbar[3]) == f"{peaks['lumbar']['t_max_compression_s'] * 1e3:.2f}"
    warnings = [_text(li) for li in tree.findall(".//ul[@id='warnings']/li")]
    assert any("seat's parameters" in w for w in warnings) and any("iso2631_vdv" in w for w in warnings)
    # the criteria recomputed from the folder (for the assessment figure) agree with criteria.json
    assert not [w for w in warnings if "criteria.json" in w]
    figures = {f.get("id"): f for f in tree.findall(".//figure")}
    assert set(figures) == {"fig-event", "fig-full", "fig-assessment"}
    assert tree.find(".//details[@class='more']/figure").get("id") == "fig-full"  # one click away
    for f in figures.values():
        img = f.find("img")
        w, h = _png_size(img.get("src"))
        assert (w, h) == (int(img.get("width")), int(img.get("height")))
        assert img.get("alt")


def _png_size(uri: str) -> tuple[int, int]:
    assert uri.startswith("data:image/png;base64,")
    data = base64.b64decode(uri.split(",", 1)[1])
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_unassessed_run_with_a_belt(unassessed: Path) -> None:
    html = (unassessed / "report.html").read_text()
    tree = _tree(html)
    assert _text(tree.find(".//header/p[@id='verdict']")).startswith("NOT ASSESSED")
    assert tree.find(".//table[@id='criteria']") is None
    assert {f.get("id") for f in tree.findall(".//figure")} <= {"fig-event", "fig-full"}
    facts = dict(zip((_text(d) for d in tree.findall(".//dl[@class='facts']/dt")), (_text(d) for d in tree.findall(".//dl[@class='facts']/dd"))))
    assert facts["Belt"].startswith("1e+05 N/m, 500 N s/m, slack 0 mm") and facts["Roof"] == "none"
    assert "timeseries.parquet" in _text(tree.find(".//section[@id='files']"))


def test_report_of_an_old_or_inconsistent_folder_warns(failing: Path, tmp_path: Path) -> None:
    old = tmp_path / "old"
    shutil.copytree(failing, old)
    (old / "run.json").unlink()
    (old / "report.html").unlink()
    crit = json.loads((old / "criteria.json").read_text())
    crit["criteria"]["lumbar_compression"]["value"] *= 1.01
    (old / "criteria.json").write_text(json.dumps(crit))
    text = _text(_tree(render_run(old).read_text()).find(".//section[@id='warnings-section']"))
    assert "The folder has no run.json" in text
    assert "criteria.json gives lumbar_compression" in text and "may not belong to the same run" in text


def test_templates_can_be_overridden(failing: Path, tmp_path: Path) -> None:
    mine = tmp_path / "templates"
    mine.mkdir()
    (mine / "run.html.j2").write_text('{% extends "base.html.j2" %}{% block content %}<p id="mine">Lumbar peak '
                                      '{{ sections[2][1].max_compression_N|kN }} kN</p>{% endblock %}')
    out = render_run(failing, tmp_path / "mine.html", templates=mine)
    mine_p = _tree(out.read_text()).find(".//p[@id='mine']")
    peaks = json.loads((failing / "peaks.json").read_text())["sections"]
    assert _text(mine_p) == f"Lumbar peak {fmt_number(peaks['lumbar']['max_compression_N'] / 1e3)} kN".replace("\u202f", " ")


def test_a_failed_render_leaves_nothing(failing: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sbhm.report.render as render

    before = (failing / "report.html").read_bytes()

    def boom(*args: Any, **kwargs: Any) -> str:
        raise sbhm.InputError("template broke")

    monkeypatch.setattr(render, "render_template", boom)
    with pytest.raises(sbhm.InputError):
        render.render_run(failing)
    assert (failing / "report.html").read_bytes() == before
    assert not [p for p in failing.iterdir() if p.name.startswith(".")]


def test_number_formats() -> None:
    assert fmt_number(42719.0) == "42\u202f719"
    assert fmt_number(6672.0) == "6\u202f672" and fmt_number(17.7) == "17.7" and fmt_number(37.920331) == "37.92"
    assert fmt_number(1e-5) == "1e-05" and fmt_number(0) == "0" and fmt_number(None) == "–" and fmt_number(50000) == "50\u202f000"
    assert fmt_margin(-1.142392) == "-114.2 %" and fmt_margin(0.284) == "+28.4 %"


# --------------------------------------------------------------------------- the command


def test_report_command(failing: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.html"
    result = runner.invoke(app, ["report", str(failing), "--out", str(out), "--dpi", "80"])
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == f"wrote {out}"
    img = _tree(out.read_text()).find(".//figure[@id='fig-event']/img")
    assert _png_size(img.get("src"))[0] == 600  # 7.5 in at 80 dpi


@pytest.mark.parametrize(
    "args, message",
    [
        (["report", "{tmp}/nothing"], "DIR must be a folder written by sbhm simulate --out"),
        (["report", "{tmp}"], "is neither a run folder"),
        (["report", "{run}", "--dpi", "5"], "--dpi must be a whole number from 30 to 1200"),
        (["report", "{run}", "--out", "{tmp}"], "is a folder; give the report's file name"),
        (["report", "{run}", "--out", "{tmp}/no/such/r.html"], "does not exist"),
        (["simulate", "--model", "sbhm", "--report"], "--report needs --out DIR"),
    ],
)
def test_bad_input_is_one_sentence_and_writes_nothing(failing: Path, tmp_path: Path, args: list[str], message: str) -> None:
    argv = [a.format(tmp=tmp_path, run=failing) for a in args]
    result = runner.invoke(app, argv)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert list(tmp_path.iterdir()) == []


def test_templates_ship_with_the_package() -> None:
    """Every template matches the package-data globs that `pip install .` copies
    (a wheel built from this tree was checked by hand to hold them; the test environment's
    setuptools is too old to build this pyproject.toml offline)."""
    import fnmatch
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["sbhm.report"]
    folder = ROOT / "src" / "sbhm" / "report"
    templates = sorted(str(p.relative_to(folder)) for p in (folder / "templates").iterdir() if p.is_file())
    assert {"templates/run.html.j2", "templates/base.html.j2"} <= set(templates)
    assert [t for t in templates if not any(fnmatch.fnmatch(t, g) for g in globs)] == []
    assert "Jinja2>=3.1" in config["project"]["dependencies"] and "html5lib>=1.1" in config["project"]["optional-dependencies"]["test"]
