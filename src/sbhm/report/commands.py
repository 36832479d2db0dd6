"""``sbhm report DIR [--out FILE] [--dpi N]``: the HTML report of a run or study folder.

:func:`report_command` is the command's body (the main command line registers it as
``report``); ``app`` runs it alone (``python -m sbhm.report.commands DIR``). Bad input ends
with exit code 2 and one ``error:`` sentence on stderr (an unexpected failure: exit code 1),
and no file is written.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

#: exit code of bad input, as the rest of the command line
DEFAULT_DPI = 150


def report_command(dir: Path, out: Path | None, dpi: int) -> Path:
    """Write the report of ``dir`` to ``out`` (default ``dir/report.html``) with figures at
    ``dpi`` dots per inch; print ``wrote PATH``; return the path. Raises :class:`typer.Exit`
    with code 2 after one ``error:`` line for bad input."""
    from sbhm.errors import EXIT_FAILED, EXIT_INPUT, InputError, error_line
    from sbhm.report.render import render_report

    try:
        if isinstance(dpi, bool) or not isinstance(dpi, int) or not 30 <= dpi <= 1200:
            raise InputError(f"--dpi must be a whole number from 30 to 1200 dots per inch, got {dpi!r}")
        if out is not None and out.is_dir():
            raise InputError(f"--out {out} is a folder; give the report's file name, e.g. {out / 'report.html'}")
        path = render_report(dir, out, dpi=float(dpi))
    except (ValueError, OSError) as exc:  # InputError and the library's other value checks; files
        text = f"cannot write the report: {exc.strerror or exc}" if isinstance(exc, OSError) else " ".join(str(exc).split())
        sys.stderr.write(error_line(text))
        raise typer.Exit(EXIT_INPUT) from None
    except Exception as exc:  # noqa: BLE001 - one sentence, as the rest of the command line
        sys.stderr.write(f"error: unexpected failure ({type(exc).__name__}: {exc}); this is a bug in sbhm.\n")
        raise typer.Exit(EXIT_FAILED) from None
    typer.echo(f"wrote {path}")
    return path


def report_cli(
    dir: Path = typer.Argument(
        ..., metavar="DIR", help="A folder written by `sbhm simulate --out` (with --assess for the criteria) or a study folder (results.parquet)."
    ),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="FILE", help="The HTML file to write (default DIR/report.html)."),
    dpi: int = typer.Option(DEFAULT_DPI, "--dpi", metavar="N", help="Resolution of the figures in dots per inch (30 to 1200; 300 for print)."),
) -> None:
    """Write one self-contained HTML report of a run folder (what was run, peak table, criteria
    with value, limit, unit, margin, source and PASS/FAIL, warnings, figures) or of a study
    folder (pass rates, worst runs, main effects, heat map); it needs no network, prints on A4."""
    report_command(dir, out, dpi)


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, context_settings={"help_option_names": ["-h", "--help"]})
app.command("report")(report_cli)

if __name__ == "__main__":  # pragma: no cover
    app()
