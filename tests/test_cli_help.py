"""Every command's ``--help``, walked from the click command tree: units print as written
(rich markup would eat ``[s]``, ``[kg]``, ``[m/s^2]``, ``[[case]]``), every number has a
unit, choices are listed, and option names agree across commands."""

from __future__ import annotations

import re
import typing
from enum import Enum
from pathlib import Path

import pytest
from typer.main import get_command
from typer.testing import CliRunner

from sbhm.cli import app

runner = CliRunner()
GROUP = get_command(app)
COMMANDS = sorted(GROUP.commands)  # type: ignore[attr-defined]
#: a unit in brackets: [s], [m/s^2], [N s/m], [-], [1/s], [Hz], [kg] ...
UNIT = re.compile(r"\[[^\[\]]+\]")


def options(name: str) -> list:  # type: ignore[type-arg]
    cmd = GROUP.commands[name]  # type: ignore[attr-defined]
    return [p for p in cmd.params if p.param_type_name == "option" and p.name != "help"]


def value_type(opt) -> type:  # type: ignore[no-untyped-def]
    """The Python type an option's value has (``Optional`` and lists unwrapped)."""
    descriptor = getattr(opt, "type_descriptor", None)  # typer >= 0.2x
    if descriptor is not None:
        t = descriptor.annotation
    else:  # older typer: a click type
        t = {"float": float, "integer": int, "path": Path, "boolean": bool, "choice": Enum}.get(opt.type.name, str)
    while typing.get_origin(t) in (typing.Union, list):
        t = next(a for a in typing.get_args(t) if a is not type(None))
    return t  # type: ignore[no-any-return]


def choices(opt) -> list[str]:  # type: ignore[no-untyped-def]
    t = value_type(opt)
    if isinstance(t, type) and issubclass(t, Enum):
        return [m.value for m in t]
    return list(getattr(getattr(opt, "type", None), "choices", []))


def unescaped(text: str) -> str:
    """A help text as written in the source (the app escapes '[' for rich)."""
    return text.replace("\\[", "[")


def rendered(name: str) -> str:
    """``sbhm NAME --help`` on a terminal wide enough that no help text is wrapped."""
    result = runner.invoke(app, [name, "--help"], env={"COLUMNS": "1000", "TERMINAL_WIDTH": "1000"})
    assert result.exit_code == 0, result.output
    return result.stdout


def test_the_tree_has_every_command() -> None:
    assert COMMANDS == sorted(["models", "simulate", "assess", "calibrate", "compare", "modes", "response", "ride", "report", "study",
                               "optimise"])


@pytest.mark.parametrize("name", COMMANDS)
def test_every_help_text_prints_as_written(name: str) -> None:
    """Each option's help, brackets included, appears whole in the rendered help."""
    text = rendered(name)
    for opt in options(name):
        help_text = unescaped(opt.help or "")
        assert help_text, f"{name} {opt.opts[0]} has no help"
        for token in UNIT.findall(help_text):
            assert token in text, (name, opt.opts[0], token)
        assert " ".join(help_text.split()) in " ".join(text.split()), (name, opt.opts[0])


@pytest.mark.parametrize("name", COMMANDS)
def test_every_number_states_its_unit(name: str) -> None:
    """A FLOAT option's help names its unit in brackets, and the rendered help shows it."""
    text = rendered(name)
    floats = [opt for opt in options(name) if value_type(opt) is float]
    for opt in floats:
        units = UNIT.findall(unescaped(opt.help or ""))
        assert units, f"{name} {opt.opts[0]}: no unit in brackets in {opt.help!r}"
        assert all(u in text for u in units)


def test_units_that_rich_used_to_eat() -> None:
    """The new user's examples: "Fixed step ." instead of "Fixed step [s]"."""
    for name, token in (("compare", "Fixed step [s]"), ("simulate", "Seat mass [kg]"), ("simulate", "[m/s^2]"),
                        ("calibrate", "[[case]]"), ("compare", "[[case]]"), ("ride", "MTVV [m/s^2]")):
        assert token in rendered(name), (name, token)


@pytest.mark.parametrize("name", COMMANDS)
def test_choices_are_listed_never_str(name: str) -> None:
    text = rendered(name)
    for placeholder in ("<str>", "<float>", "<int>", "<path>", "TEXT"):
        assert placeholder not in text, (name, placeholder)
    for opt in options(name):
        if choices(opt):
            assert "|".join(choices(opt)) in text, (name, opt.opts[0])


def _flags(name: str) -> set[str]:
    return {flag for opt in options(name) for flag in opt.opts}


def test_option_names_agree_across_commands() -> None:
    # a CSV column is picked by --column everywhere; model channels by --channels
    for name in COMMANDS:
        assert "--channel" not in _flags(name), name
    for name in ("simulate", "assess", "ride"):
        assert "--column" in _flags(name), name
    assert {n for n in COMMANDS if "--channels" in _flags(n)} == {"calibrate", "compare"}
    # compare takes its cases like calibrate
    for name in ("calibrate", "compare"):
        assert {"--case", "--cases", "--channels", "--units", "--tension-positive", "--solver", "--dt"} <= _flags(name)
    assert "--reference" not in _flags("compare")
    # a unit for a record without one is --unit everywhere a record is read
    for name in ("simulate", "assess", "ride"):
        assert "--unit" in _flags(name), name
    # every command that writes files takes --out
    for name in ("simulate", "assess", "calibrate", "compare", "response"):
        assert "--out" in _flags(name), name


@pytest.mark.parametrize("name", COMMANDS)
def test_only_out_and_plot_write(name: str) -> None:
    """A path option is read (--model, --input, --cases) or written (--out, --plot)."""
    for opt in options(name):
        if value_type(opt) is Path:
            assert opt.opts[0] in ("--out", "--plot", "--input", "--cases"), (name, opt.opts[0])
            if opt.opts[0] == "--plot":
                assert "--out" in _flags(name)


def test_the_command_line_owns_no_rules() -> None:
    """No unit table, no CSV parsing and no locals() plumbing in the command-line package."""
    import sbhm.cli

    folder = Path(sbhm.cli.__file__).parent
    for path in folder.glob("*.py"):
        source = path.read_text()
        for forbidden in ("9.80665", "import csv", "dict(locals", "np.loadtxt", "read_signal_csv", "open("):
            assert forbidden not in source, (path.name, forbidden)


@pytest.mark.parametrize("name", [c for c in COMMANDS if c != "study"])
def test_help_shows_values_by_metavar_or_choices_never_by_a_bare_type(name: str) -> None:
    """typer >= 0.2x prints ``<bool>`` beside every flag and ``<path>``/``<str>`` where an
    option has no metavar: a value is shown by its metavar (FILE, DIR, N) or its choices
    (``<euler|rk4|adaptive>``), a flag by nothing (sbhm.helptext.readable)."""
    text = rendered(name)
    bare = [m for m in re.findall(r"<[^<>|]*>", text)]
    assert bare == [], (name, bare)


def test_top_level_help_has_no_bare_types() -> None:
    result = runner.invoke(app, ["--help"], env={"COLUMNS": "1000", "TERMINAL_WIDTH": "1000"})
    assert result.exit_code == 0 and re.findall(r"<[^<>|]*>", result.stdout) == []
