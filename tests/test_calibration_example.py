"""The README's calibration example runs as written: the ``sbhm calibrate`` command of the
README's "Calibration" section, read from README.md itself, on the stand-in dummy runs in
examples/calibration (written by examples/calibration/make_dummy.py), through the command
line. It fits two cases and validates on a third it does not fit, and must report both.

One fit of two tables to two cases (about 40 s on the 2-core development machine)."""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "calibration"


def readme_command() -> list[str]:
    """The README's example ``sbhm calibrate`` command (continuation lines joined)."""
    text = (ROOT / "README.md").read_text()
    match = re.search(r"^ *(sbhm calibrate --model sbhm --case examples/calibration/(?:[^\n]*\\\n)*[^\n]*)$", text, re.M)
    assert match, "README.md has no example 'sbhm calibrate --model sbhm --case examples/calibration/...' command"
    return shlex.split(match.group(1).replace("\\\n", " "))


def test_the_example_files_are_the_generators_output(tmp_path: Path) -> None:
    """The committed reference CSVs are what make_dummy.py writes (so the example can be
    regenerated, and documents what the dummy is)."""
    run = subprocess.run(
        [sys.executable, str(EXAMPLE / "make_dummy.py"), "--out", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=dict(os.environ),
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    for v in ("5", "7.5", "10"):
        name = f"dummy_{v}.csv"
        new, kept = (tmp_path / name).read_text().splitlines(), (EXAMPLE / name).read_text().splitlines()
        assert new[0] == kept[0] == "time [s],lumbar [kN],cervical [kN]", name
        a, b = (np.loadtxt(lines[1:], delimiter=",") for lines in (new, kept))
        # the same runs to the 6 digits written (another platform may round a last digit otherwise)
        assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max()), name
        assert (EXAMPLE / name).stat().st_size < 300_000


def test_the_readme_calibration_command_reports_fitted_and_validation_errors(tmp_path: Path) -> None:
    argv = readme_command()
    assert argv[:2] == ["sbhm", "calibrate"] and "--validate" in argv and "--out" in argv
    out = tmp_path / "fitted.json"
    argv[argv.index("--out") + 1] = str(out)
    env = dict(os.environ)
    run = subprocess.run([sys.executable, "-m", "sbhm", *argv[1:]], cwd=ROOT, capture_output=True, text=True, env=env, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    text = run.stdout
    assert "fit succeeded" in text
    # the fitted cases' table, then the validation table of the case not fitted, and its verdict
    fitted_at, valid_at = text.index("peaks: reference / model"), text.index("NOT FITTED: validation")
    assert fitted_at < valid_at
    cells = [[c.strip() for c in line.split("│")] for line in text[valid_at:].splitlines() if "│" in line]
    rows = {(c[0], c[1].split()[0]) for c in cells if c[0].startswith("dummy")}
    assert rows == {("dummy_7.5", "lumbar"), ("dummy_7.5", "cervical")}, text
    assert "validation: on 1 case(s) not fitted the predicted peaks are off by up to" in text
    for case in ("dummy_5", "dummy_10"):
        assert any(line.strip().startswith(case) for line in text[fitted_at:valid_at].splitlines()), case
    # the saved model records the validation scores in its provenance
    prov = json.loads(out.read_text())["provenance"]
    assert [c["name"] for c in prov["validation_cases"]] == ["dummy_7.5"]
    assert {s["channel"] for s in prov["validation"]["scores"]} == {"lumbar", "cervical"}
    assert prov["success"] is True and all(abs(s["peak_error_relative"]) < 0.01 for s in prov["scores"])
