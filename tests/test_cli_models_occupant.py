"""``sbhm models --occupant``: each built-in model's numbers scaled to an occupant
(docs/studies.md, Occupants), checked against the scaling laws written out here, and
bad values refused with one sentence (exit 2)."""

from __future__ import annotations

import json
import re

import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.cli import app
from sbhm.studies.population import describe

runner = CliRunner()
#: the factor each kind of number takes, as a power of lambda_L (masses: lambda_m = lambda_L^3)
POWER = {"mass": 3, "damping": 2, "k": 1, "stiffness": 1, "deflection": 1, "gap": 1, "slack": 1}


def _json(*args: str) -> list[dict]:  # type: ignore[type-arg]
    result = runner.invoke(app, ["models", *args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)  # type: ignore[no-any-return]


def test_5f_json_follows_the_scaling_laws_for_every_model() -> None:
    items = _json("--occupant", "5F")
    assert [d["model"] for d in items] == list(sbhm.MODEL_NAMES)
    for d in items:
        assert d["total_mass_kg"] == 49.0 and d["reference_mass_kg"] == 75.4
        lam_l = (49.0 / 75.4) ** (1.0 / 3.0)
        assert d["lambda_m"] == pytest.approx(49.0 / 75.4, rel=1e-15)
        assert d["lambda_L"] == pytest.approx(lam_l, rel=1e-15)
        model = sbhm.load_model(d["model"])
        assert [(r["path"], r["value"], r["scaled"]) for r in d["parameters"]] == describe(model, sbhm.OCCUPANT_PRESETS["5F"])
        kinds = set()
        for r in d["parameters"]:
            kind = re.sub(r"\[\d+\]$", "", r["path"].rsplit(".", 1)[1])
            kinds.add(kind)
            # one or two multiplications in floating point: a few ulp
            assert r["scaled"] == pytest.approx(r["value"] * lam_l ** POWER[kind], rel=1e-12), r["path"]
            assert r["unit"] == {"mass": "kg", "damping": "N s/m"}.get(kind, "m" if kind == "deflection" else "N/m")
        assert {"mass", "damping"} <= kinds
        nodes = {n["name"]: n["mass"] for n in d["scaled_model"]["nodes"]}
        for r in d["parameters"]:
            if r["path"].startswith("nodes."):
                assert nodes[r["path"].split(".")[1]] == r["scaled"]
        # published 5th-female neck limits (FMVSS 208); the lumbar limit scaled by (m/78.2)^(2/3)
        assert d["limits"]["neck_tension"] == {"value_N": 2620.0, "scaled": False, "source": d["limits"]["neck_tension"]["source"]}
        assert d["limits"]["neck_compression"]["value_N"] == 2520.0
        assert d["limits"]["lumbar_compression"]["scaled"] is True
        assert d["limits"]["lumbar_compression"]["value_N"] == pytest.approx(6672.0 * (49.0 / 78.2) ** (2.0 / 3.0), rel=1e-12)
    sbhm_model = next(d for d in items if d["model"] == "sbhm")
    assert sbhm_model["not_scaled"] == ["seat", "seat_base"]
    assert not any(r["path"].startswith(("nodes.seat.", "elements.seat_base.")) for r in sbhm_model["parameters"])


@pytest.mark.parametrize("value, mass", [("95M", 101.2), ("62", 62.0), ("62 kg", 62.0), ("62.5kg", 62.5)])
def test_presets_and_masses(value: str, mass: float) -> None:
    (first, *_) = _json("--occupant", value)
    assert first["total_mass_kg"] == mass
    assert first["lambda_m"] == pytest.approx(mass / 75.4, rel=1e-15)


def test_the_tables_name_paths_units_and_limits() -> None:
    result = runner.invoke(app, ["models", "--occupant", "62"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    text = result.stdout
    assert "sbhm scaled to 62 kg (62 kg total body mass)" in text
    assert "elements.lumbar.law.spring.stiffness[2]" in text and "N s/m" in text
    assert "not scaled (hardware): seat, seat_base" in text
    assert "lumbar_compression" in text and "project's own extrapolation" in text


@pytest.mark.parametrize("value", ["7X", "-3", "0", "nan", "inf", "", "5f"])
def test_bad_occupants_are_one_sentence_and_exit_2(value: str) -> None:
    result = runner.invoke(app, ["models", "--occupant", value])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --occupant") and "Traceback" not in result.output
    assert result.stdout == ""
