"""Bad input across every command: exit code 2, one sentence on stderr, no traceback, no
file written. The table in docs/bad-input.md is this test's output: the test regenerates
it and fails when the committed page differs (rerun with SBHM_WRITE_BAD_INPUT=1 to
rewrite it after a deliberate change of wording)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sbhm.cli import app

ROOT = Path(__file__).resolve().parents[1]
NOTICE = "compiling the solver"
PAGE = ROOT / "docs" / "bad-input.md"

#: files the cases read, written into a scratch folder (names as the cases use them)
#: a study file of one run, the start of the optimisation problems below
_PROBLEM = '[study]\nname = "x"\nduration = 0.1\n[model]\nname = "sbhm"\n[excitation]\nkind = "upthrow"\npeak_velocity = 5.0\n'
FILES = {
    "head_g.csv": "time [s],head [g]\n0,0\n0.001,10\n0.002,0\n",
    "unknown_unit.csv": "time [s],a [furlong/s2]\n0,0\n0.001,1\n0.002,0\n",
    "contradicting.csv": "time [s],lumbar [kN]\n0,0\n0.001,1\n0.002,0\n",
    "fz.csv": "time [s],Fz [kN]\n0,0\n0.001,1\n0.002,0\n",
    "one_row.csv": "time [s],a [m/s2]\n0,0\n",
    "text.csv": "time [s],a [m/s2]\n0,zero\n0.001,1\n",
    "decreasing.csv": "time [s],a [m/s2]\n0,0\n0.002,1\n0.001,0\n",
    "list.json": "[1, 2, 3]\n",
    "broken.json": "{\"name\": \"x\",\n",
    "no_damping.json": (
        '{"name": "m", "nodes": [{"name": "mass", "mass": 10}], "elements": [{"name": "s", "lower": "base", '
        '"upper": "mass", "type": "spring_damper", "spring": {"law": "linear", "k": 1000}}]}\n'
    ),
    "negative_knot.json": (
        '{"name": "m", "nodes": [{"name": "mass", "mass": 10}], "elements": [{"name": "s", "lower": "base", '
        '"upper": "mass", "type": "spring_damper", "damping": 10, "spring": {"law": "stiffness_table", '
        '"deflection": [0, 0.01, 0.03], "stiffness": [1000, 1000, -5]}}]}\n'
    ),
    "bad_study.toml": '[study]\nname = "x"\n[model]\nname = "sbhm"\n[parameters]\n"elements.nothing.law.damping" = [1.0]\n',
    "empty_axis.toml": '[study]\nname = "x"\n[model]\nname = "sbhm"\n[excitation]\nkind = "upthrow"\npeak_velocity = []\n',
    "bad_preset.toml": '[study]\nname = "x"\n[model]\nname = "sbhm"\n[occupants]\npresets = ["7X"]\n',
    "bad_sampling.toml": '[study]\nname = "x"\n[model]\nname = "sbhm"\n[sampling]\nmethod = "random"\n',
    "no_optimise.toml": _PROBLEM,
    "bad_bounds.toml": _PROBLEM + '[optimise]\nminimise = "lumbar.max_compression_N"\n'
    '[optimise.variables]\n"elements.seat_base.law.damping" = { low = 3000.0, high = 1000.0 }\n',
    "bad_objective.toml": _PROBLEM + '[optimise]\nminimise = "lumbar.nothing"\n'
    '[optimise.variables]\n"elements.seat_base.law.damping" = { low = 1000.0, high = 3000.0 }\n',
    "bad_variable.toml": _PROBLEM + '[optimise]\nminimise = "lumbar.max_compression_N"\n'
    '[optimise.variables]\n"elements.nothing.law.damping" = { low = 1000.0, high = 3000.0 }\n',
}

#: (command line, what it shows); every one must end with exit code 2 and one sentence
CASES: list[tuple[str, str]] = [
    ("models --colour", "an option the command does not have"),
    ("models --occupant 3F", "an unknown occupant preset"),
    ("simulate --model nosuch", "unknown model"),
    ("simulate --model sbhm --peak-velocity -5", "negative velocity"),
    ("simulate --model sbhm --peak-velocity nan", "non-finite number"),
    ("simulate --model sbhm --duration 0", "zero duration"),
    ("simulate --model sbhm --solver implicit", "unknown solver"),
    ("simulate --model sbhm --solver euler --dt 5e-4", "step above the whole-run stability bound"),
    ("simulate --model sbhm --dt 1e-5", "a fixed step for the adaptive solver"),
    ("simulate --model sbhm --settle soon", "malformed settle"),
    ("simulate --model sbhm --output-dt 1", "output_dt without --out"),
    ("simulate --model sbhm --report", "--report without --out"),
    ("simulate --model sbhm --no-seat", "the sbhm model without its seat"),
    ("simulate --model sbhm --roof-stiffness 1e6", "roof stiffness without a headroom"),
    ("simulate --model sbhm --headroom -0.01", "negative headroom"),
    ("simulate --model sbhm --excitation halfsine --peak-velocity 5", "an upthrow flag with a half-sine"),
    ("simulate --model sbhm --excitation csv", "csv without --input"),
    ("simulate --model sbhm --excitation csv --input missing.csv", "a missing file"),
    ("simulate --model sbhm --excitation csv --input unknown_unit.csv", "an unknown unit in the header"),
    ("simulate --model sbhm --excitation csv --input one_row.csv", "a record of one sample"),
    ("simulate --model sbhm --excitation csv --input text.csv", "text where a number belongs"),
    ("simulate --model sbhm --excitation csv --input decreasing.csv", "time not increasing"),
    ("simulate --model sbhm --excitation upthrow:peak_velocity=x", "a malformed excitation spec"),
    ("simulate --model sbhm --excitation wobble", "an unknown excitation kind"),
    ("simulate --model list.json", "a model file holding a list"),
    ("simulate --model broken.json", "a model file that is not JSON"),
    ("simulate --model no_damping.json", "a model file without damping"),
    ("simulate --model negative_knot.json", "a negative stiffness knot"),
    ("assess --input missing.csv --kind force", "a missing file"),
    ("assess --input contradicting.csv --kind force --unit N", "a header unit contradicting --unit"),
    ("assess --input head_g.csv --kind torque", "an unknown kind"),
    ("assess --input fz.csv --kind force", "a channel whose name gives no role"),
    ("assess --input fz.csv --kind force --criterion hic15", "a criterion of another kind"),
    ("assess --input unknown_unit.csv --kind acceleration", "an unknown unit in the header"),
    ("calibrate --model sbhm --case nofile.csv:upthrow:peak_velocity=5 --out fit.json", "a missing reference"),
    ("calibrate --model sbhm --case ref.csv --out fit.json", "a case without its excitation"),
    ("compare --model sbhm --case nofile.csv:upthrow:5", "a missing reference"),
    ("modes --model nosuch", "unknown model"),
    ("response --model sbhm --fmin 10 --fmax 1", "an empty frequency range"),
    ("response --model sbhm --points 1", "too few points"),
    ("response --model sbhm --quantity colour", "an unknown quantity"),
    ("ride --model sbhm --input missing.csv", "a missing file"),
    ("report nofolder", "a folder that does not exist"),
    ("report . --dpi 5", "a resolution out of range"),
    ("study check missing.toml", "a missing study file"),
    ("study check bad_study.toml", "a path that does not exist in the model"),
    ("study check empty_axis.toml", "an empty axis"),
    ("study check bad_preset.toml", "an unknown occupant preset"),
    ("study check bad_sampling.toml", "an unknown sampling method"),
    ("optimise missing.toml --out opt", "a missing problem file"),
    ("optimise no_optimise.toml --out opt", "a study file without [optimise]"),
    ("optimise bad_bounds.toml --out opt", "a variable whose low bound is above its high one"),
    ("optimise bad_objective.toml --out opt", "an objective that is no result column"),
    ("optimise bad_variable.toml --out opt", "a variable path that does not exist in the model"),
]


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[str, str, int, str, list[str]]]:
    folder = tmp_path_factory.mktemp("bad")
    for name, text in FILES.items():
        (folder / name).write_text(text)
    try:  # click < 8.2 mixes stderr into stdout unless told otherwise
        runner = CliRunner(mix_stderr=False)  # type: ignore[call-arg]
    except TypeError:
        runner = CliRunner()
    before = set(os.listdir(folder))
    rows = []
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        for line, what in CASES:
            r = runner.invoke(app, line.split())
            # the first run after an install says "compiling the solver (once)..." before
            # the work starts (sbhm.cli.compile_notice): a notice, not part of the error
            err = "".join(x for x in r.stderr.splitlines(keepends=True) if not x.startswith(NOTICE))
            rows.append((line, what, r.exit_code, err, sorted(set(os.listdir(folder)) - before)))
    finally:
        os.chdir(cwd)
    return rows


def _page(rows: list[tuple[str, str, int, str, list[str]]]) -> str:
    lines = [
        "# Bad input: what each command says",
        "",
        "Generated by `tests/test_bad_input_table.py` (it fails when this page and the commands",
        "disagree). Every case ends with exit code 2, one `error:` sentence on stderr, no",
        "traceback and no file written.",
        "",
        "| command | the input | exit | first line of stderr |",
        "|---|---|---|---|",
    ]
    for line, what, code, err, _ in rows:
        first = (err.strip().splitlines() or [""])[0].replace("|", "\\|")
        lines.append(f"| `sbhm {line}` | {what} | {code} | {first} |")
    return "\n".join(lines) + "\n"


def test_every_bad_input_is_one_sentence_and_exit_2(results: list[tuple[str, str, int, str, list[str]]]) -> None:
    assert len(results) >= 40
    for line, _, code, err, new_files in results:
        assert code == 2, (line, code, err)
        assert err.startswith("error: "), (line, err)
        assert len(err.strip().splitlines()) == 1, (line, err)
        assert "Traceback" not in err, line
        assert new_files == [], (line, new_files)


#: messages worded by click (an unknown option, a value outside the choices), not by sbhm:
#: their wording may change with the installed click, so the page is compared without them
CLICK_WORDING = ("error: No such option", "error: Invalid value for")


def _ours(page: str) -> list[str]:
    return [row for row in page.splitlines() if not any(f"| {w}" in row for w in CLICK_WORDING)]


def test_the_documented_table_is_what_the_commands_say(results: list[tuple[str, str, int, str, list[str]]]) -> None:
    page = _page(results)
    if os.environ.get("SBHM_WRITE_BAD_INPUT"):
        PAGE.write_text(page)
    assert len(PAGE.read_text().splitlines()) == len(page.splitlines())
    assert _ours(PAGE.read_text()) == _ours(page)
