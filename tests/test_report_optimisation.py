"""The report of an optimisation folder: what sbhm optimise wrote, laid out as one
self-contained page (the best design, its constraints, the per-occupant verdicts against the
baseline, the history, the folder's figures), and the same page in a headless Chromium."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import html5lib
import pytest
from typer.testing import CliRunner

from sbhm.cli import app
from sbhm.errors import InputError
from sbhm.optimise.commands import write_outputs
from sbhm.optimise.driver import run_optimisation
from sbhm.optimise.spec import read_problem
from sbhm.report.optimisation import load_optimisation
from sbhm.report.render import render_optimisation
from test_optimise import LOAD, write_problem

NS = {"h": "http://www.w3.org/1999/xhtml"}


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("opt")
    outcome = run_optimisation(read_problem(write_problem(root, LOAD.replace("generations = 40", "generations = 4"))), root / "out")
    write_outputs(outcome)
    return root / "out"


def _text(node) -> str:  # type: ignore[no-untyped-def]
    return " ".join("".join(node.itertext()).split())


def test_page_shows_the_folder_numbers(folder: Path, tmp_path: Path) -> None:
    optimum = json.loads((folder / "optimum.json").read_text())
    path = render_optimisation(folder, tmp_path / "report.html", generated="2026-01-01T00:00:00+00:00")
    html = path.read_text()
    doc = html5lib.parse(html, namespaceHTMLElements=True)
    # one variable row with the optimum's value (4 significant digits, narrow-space thousands)
    rows = doc.findall(".//h:table[@id='variables']/h:tbody/h:tr", NS)
    assert [r.get("data-variable") for r in rows] == ["elements.absorber.law.crush_force"]
    value = optimum["best"]["variables"]["elements.absorber.law.crush_force"]
    assert "".join(_text(rows[0]).split()).endswith(f"{value:.0f}")  # 4 significant digits, thousands spaced
    cons = doc.findall(".//h:table[@id='constraints']/h:tbody/h:tr", NS)
    assert [c.get("data-constraint") for c in cons] == ["absorber.max_compression_m <= 0.1"]
    assert "met" in _text(cons[0]) and "NOT MET" not in _text(cons[0])
    # baseline and best rows of the verdicts (the model has no occupants: "all")
    verdicts = doc.findall(".//h:table[@id='verdicts']/h:tbody/h:tr", NS)
    assert [(r.get("data-occupant"), r.get("data-design")) for r in verdicts] == [("all", "baseline"), ("all", "best")]
    history = doc.findall(".//h:table[@id='history']/h:tbody/h:tr", NS)
    assert len(history) == len(optimum["history"])
    # the folder's own figures, inline, and nothing outside the page
    figs = doc.findall(".//h:figure", NS)
    assert [f.get("id") for f in figs] == ["fig-convergence", "fig-forces"]
    assert all(f.find("h:img", NS).get("src").startswith("data:image/png;base64,") for f in figs)
    assert "http://" not in html and "https://" not in html
    assert doc.find(".//h:title", NS).text.startswith("PASS")  # its constraint is met and the mass model has no criteria


def test_report_command_dispatches_on_the_folder(folder: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.html"
    result = CliRunner().invoke(app, ["report", str(folder), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "Optimisation report" in out.read_text()


def test_unfinished_folder_is_refused(folder: Path, tmp_path: Path) -> None:
    part = tmp_path / "part"
    shutil.copytree(folder, part)
    (part / "optimum.json").unlink()
    with pytest.raises(InputError, match="has not finished"):
        load_optimisation(part)


def test_page_loads_in_chromium_without_errors(folder: Path, tmp_path: Path) -> None:
    from test_report_browser import CHROMIUM, Browser, Page

    if CHROMIUM is None:
        pytest.skip("Chromium is not installed (apt-get install -y chromium)")
    path = render_optimisation(folder, tmp_path / "report.html")
    browser = Browser(CHROMIUM, tmp_path / "profile")
    try:
        page = Page(browser, path.as_uri())
        assert page.problems() == []
        assert [u for u in page.requests()[1:] if not u.startswith("data:")] == []
        rows = page.evaluate("[...document.querySelectorAll('#verdicts tbody tr')].map(r => r.dataset.design)")
        assert rows == ["baseline", "best"]
        sizes = page.evaluate("[...document.querySelectorAll('figure img')].map(i => [i.naturalWidth, i.getBoundingClientRect().height])")
        assert len(sizes) == 2 and all(w > 0 and h > 0 for w, h in sizes)
        page.close()
    finally:
        browser.close()
