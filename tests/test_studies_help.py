"""``sbhm study ... --help`` names values by readable metavars (FILE, DIR, N,
tcp://HOST:PORT), never by typer's angle-bracket types (``<path>``, ``<bool>``)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from sbhm.cli import app

runner = CliRunner()
# as tests/test_cli_help.py: typer reads TERMINAL_WIDTH once, when it first renders help
WIDE = {"COLUMNS": "1000", "TERMINAL_WIDTH": "1000"}
METAVARS = {
    "check": ["FILE"],
    "run": ["FILE", "--out", "DIR", "local|dask", "tcp://HOST:PORT", "--workers", "--chunk", " N "],
    "status": ["DIR"],
    "summary": ["DIR", "COLUMN"],
}


@pytest.mark.parametrize("command", sorted(METAVARS))
def test_study_subcommand_help_has_readable_metavars(command: str) -> None:
    result = runner.invoke(app, ["study", command, "--help"], env=WIDE)
    assert result.exit_code == 0, result.output
    text = result.stdout
    assert "<" not in text and ">" not in text, text
    for word in METAVARS[command]:
        assert word in text, (command, word)


def test_study_group_help_has_no_angle_brackets() -> None:
    result = runner.invoke(app, ["study", "--help"], env=WIDE)
    assert result.exit_code == 0 and "<" not in result.stdout
