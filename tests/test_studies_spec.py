"""The study file: every bad-file class is refused with one sentence naming the key path
(exit code 2 from ``sbhm study check``), before anything runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sbhm.errors import InputError
from sbhm.studies import paths as P
from sbhm.studies.commands import app
from sbhm.studies.spec import line_of, read_study_file

GOOD = """\
[study]
name = "t"
solver = "euler"
duration = 0.05

[model]
name = "sbhm"

[occupants]
presets = ["5F", "95M"]

[excitation]
kind = "upthrow"
peak_velocity = [5.0, 10.0]

[parameters]
"elements.seat_base.law.damping" = [1000.0, 3000.0]
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "study.toml"
    p.write_text(text)
    return p


def _check(tmp_path: Path, text: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, ["check", str(_write(tmp_path, text)), "--no-estimate"])
    return result.exit_code, result.stdout, result.stderr


def test_a_good_study_file_checks_and_prints_its_plan(tmp_path: Path) -> None:
    code, out, err = _check(tmp_path, GOOD)
    assert code == 0, err
    assert "sampling grid · 8 runs" in out
    assert "elements.seat_base.law.damping" in out and "5F, 95M (2)" in out


BAD = {
    # class: (edit of GOOD, key path in the message, words of the message, line)
    "unknown path": (('"elements.seat_base.law.damping"', '"elements.seat_bse.law.damping"'),
                     'parameters."elements.seat_bse.law.damping"', "no element 'seat_bse'", 17),
    "unknown field": (('"elements.seat_base.law.damping"', '"elements.seat_base.law.dampin"'),
                      'parameters."elements.seat_base.law.dampin"', "has no field 'dampin'", 17),
    "wrong type": (("duration = 0.05", 'duration = "long"'), "study.duration", "valid number", 4),
    "empty axis": (("peak_velocity = [5.0, 10.0]", "peak_velocity = []"), "excitation.peak_velocity", "empty", 14),
    "invalid law value": (("[1000.0, 3000.0]", "[1000.0, -5.0]"), 'parameters."elements.seat_base.law.damping"', "must be >= 0", 17),
    "unknown preset": (('["5F", "95M"]', '["5F", "7X"]'), "occupants.presets[1]", "unknown occupant preset '7X'", 10),
    "bad sampling method": (('name = "t"', 'name = "t"\n[sampling]\nmethod = "random"'), "sampling.method", "'grid', 'lhs' or 'sobol'", 4),
    "unknown key": (('solver = "euler"', 'solverr = "euler"'), "study.solverr", "unknown key", 3),
    "unknown model": (('name = "sbhm"', 'name = "sbhmm"'), "model.name", "unknown model 'sbhmm'", 7),
    "excitation value": (("[5.0, 10.0]", "[5.0, -1.0]"), "excitation.peak_velocity", "peak_velocity [m/s] must be > 0", 14),
    "excitation field": (("kind = \"upthrow\"", "kind = \"upthrow\"\npeak = 3.0"), "excitation.peak", "upthrow has no field 'peak'", 14),
    "history criterion": (("[parameters]", "[outputs]\ncriteria = [\"dri\"]\n[parameters]"), "outputs.criteria[0]", "time history", 17),
    "unknown channel": (("[parameters]", "[outputs]\nchannels = [\"neck\"]\n[parameters]"), "outputs.channels[0]",
                        "no section or element 'neck'", 17),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_every_bad_file_class_is_one_sentence_with_its_key_path(tmp_path: Path, case: str) -> None:
    (old, new), key, words, line = BAD[case]
    assert old in GOOD
    code, out, err = _check(tmp_path, GOOD.replace(old, new, 1))
    assert code == 2, (out, err)
    assert out == ""
    assert err.startswith("error: study file study.toml") and err.count("\n") == 1, err
    assert f"line {line}: {key}: " in err, err
    assert words in err, err
    assert "Traceback" not in err


SAMPLING = {
    "sobol without a power of 2": ('[sampling]\nmethod = "sobol"\nsamples = 100\n', "sampling.samples", "power of 2"),
    "lhs without ranges": ('[sampling]\nmethod = "lhs"\nsamples = 16\n', "sampling.method", "has none"),
    "samples for a grid": ("[sampling]\nsamples = 16\n", "sampling.samples", "lhs and sobol"),
    "lhs without samples": ('[sampling]\nmethod = "lhs"\n', "sampling.samples", "samples >= 2"),
}


@pytest.mark.parametrize("case", sorted(SAMPLING))
def test_bad_sampling_is_refused(tmp_path: Path, case: str) -> None:
    extra, key, words = SAMPLING[case]
    text = GOOD
    if "lhs" in case or "sobol" in case:
        if "without ranges" not in case:
            text = text.replace("[1000.0, 3000.0]", "{ low = 1000.0, high = 3000.0 }")
    code, _, err = _check(tmp_path, text + extra)
    assert code == 2 and f"{key}: " in err and words in err, err


def test_a_range_in_a_grid_needs_num_and_num_makes_grid_points(tmp_path: Path) -> None:
    code, _, err = _check(tmp_path, GOOD.replace("[1000.0, 3000.0]", "{ low = 1000.0, high = 3000.0 }"))
    assert code == 2 and 'parameters."elements.seat_base.law.damping": grid sampling needs' in err
    study = read_study_file(_write(tmp_path, GOOD.replace("[1000.0, 3000.0]", "{ low = 1000.0, high = 3000.0, num = 5 }")))
    axis = study.axes[-1]
    assert axis.values == (1000.0, 1500.0, 2000.0, 2500.0, 3000.0)


def test_not_toml_and_missing_files_are_refused(tmp_path: Path) -> None:
    code, _, err = _check(tmp_path, "[study\nname = 1")
    assert code == 2 and "not valid TOML" in err and "line 1" in err
    result = CliRunner().invoke(app, ["check", str(tmp_path / "nope.toml")])
    assert result.exit_code == 2 and "does not exist" in result.stderr


def test_hardware_paths_need_their_hardware(tmp_path: Path) -> None:
    code, _, err = _check(tmp_path, GOOD + '"roof.stiffness" = [1e6]\n')
    assert code == 2 and 'parameters."roof.stiffness": the model has no roof; set model.headroom' in err
    code, _, err = _check(tmp_path, GOOD.replace('name = "sbhm"', 'name = "sbhm"\nheadroom = 0.05') + '"roof.stiffness" = [-1.0]\n')
    assert code == 2 and "roof stiffness [N/m] must be > 0" in err


def test_table_points_and_attachment_elements_are_paths(tmp_path: Path) -> None:
    text = GOOD.replace('name = "sbhm"', 'name = "sbhm"\nheadroom = 0.05')
    text += '"elements.lumbar.law.spring.stiffness[2]" = [1.0e5, 2.0e5]\n"elements.head_roof.law.damping" = 300.0\n'
    study = read_study_file(_write(tmp_path, text))
    assert [a.name for a in study.axes][-1] == "elements.lumbar.law.spring.stiffness[2]"
    assert study.parameters_fixed == {"elements.head_roof.law.damping": 300.0}
    code, _, err = _check(tmp_path, GOOD + '"elements.lumbar.law.spring.stiffness[9]" = [1.0]\n')
    assert code == 2 and "has points 0 to" in err
    code, _, err = _check(tmp_path, GOOD + '"elements.lumbar.law.spring.deflection[3]" = [1.0]\n')
    assert code == 2 and "strictly increasing" in err


def test_line_of_finds_keys_inside_their_tables() -> None:
    text = '[a]\nx = 1\n[b]\n"p.q" = [1]\ny = { z = 2 }\n'
    assert line_of(text, ("a", "x")) == 2
    assert line_of(text, ("b", "p.q")) == 4
    assert line_of(text, ("b", "y", "z")) == 5
    assert line_of(text, ("b",)) == 3
    assert line_of(text, ("c", "x")) is None


def test_paths_parse_check_apply_and_map_to_variants() -> None:
    import sbhm

    model = sbhm.load_model("sbhm", headroom=0.05)
    assert P.check(P.parse("nodes.head.mass"), model) == 5.31
    assert P.check(P.parse("elements.seat_base.law.damping"), model) == 2000.0
    changed = P.apply(model, P.parse("elements.lumbar.law.spring.stiffness[2]"), 1.0e6)
    assert changed.element("lumbar").law.spring.stiffness[2] == 1.0e6  # type: ignore[union-attr]
    assert P.variant_name(P.parse("elements.seat_base.law.damping"), model) == "seat_base.damping"
    assert P.variant_name(P.parse("elements.head_roof.law.gap"), model) == "head_roof.gap"
    assert P.variant_name(P.parse("elements.head_roof.law.spring.k"), model) == "head_roof.k"
    assert P.variant_name(P.parse("nodes.head.mass"), model) == "head.mass"
    assert P.variant_name(P.parse("elements.lumbar.law.spring.stiffness[2]"), model) is None
    numbers = P.numbers(model)
    assert numbers["elements.head_roof.law.damping"] == 500.0 and numbers["nodes.seat.mass"] == 12.0
    for bad, words in (("nodes.head.weight", "nodes.<name>.mass"), ("elements.lumbar", "elements.<name>.law"),
                       ("joints.x", "starts with"), ("seat.colour", "seat has the fields")):
        with pytest.raises(InputError, match=re.escape(words)):
            P.parse(bad)
    for bad, words in (("elements.lumbar.law.spring", "name one of its fields"),
                       ("elements.lumbar.law.spring.stiffness", "name one, e.g."),
                       ("elements.lumbar.law.damping[1]", "single number")):
        with pytest.raises(InputError, match=re.escape(words)):
            P.check(P.parse(bad), model)
    with pytest.raises(InputError, match=r"elements.seat_base.law.damping = -1: spring_damper.damping \(damping c\) \[N s/m\] must be >= 0"):
        P.apply(model, P.parse("elements.seat_base.law.damping"), -1.0)
