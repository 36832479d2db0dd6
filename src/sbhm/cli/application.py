"""The typer application: the commands, and the one place where a failure becomes an exit code.

Exit codes (README.md, "Command line"): 0 success; 2 bad input, one ``error:`` sentence
on stderr and nothing written (:class:`sbhm.errors.InputError`, any other ``ValueError``
of the library, an unusable file, a usage error such as an unknown option); 1 a run that
diverged (:class:`sbhm.errors.DivergenceError`), a fit that missed its tolerance, or a bug
in sbhm (then said so, and ``SBHM_DEBUG=1`` shows the traceback).

Help texts are printed by rich; they are escaped here, once for every command, so that a
unit in brackets (``[s]``, ``[m/s^2]``) or a TOML table name (``[[case]]``) prints as
written instead of being read as rich markup.
"""

from __future__ import annotations

import functools
import inspect
import os
import sys
import warnings
from typing import Any, Callable, Optional

import typer
from rich.markup import escape
from typer.core import TyperCommand, TyperGroup

from sbhm import errors
from sbhm.cli.assess import assess_command
from sbhm.cli.calibrate import calibrate_command, compare_command
from sbhm.cli.models import models_command
from sbhm.cli.ride import ride_command
from sbhm.cli.simulate import simulate_command
from sbhm.cli.vibration import modes_command, response_command
from sbhm.errors import EXIT_ABORTED, EXIT_FAILED, EXIT_INPUT
from sbhm.helptext import readable
from sbhm.optimise.commands import optimise_command
from sbhm.report.commands import report_cli
from sbhm.studies.commands import app as study_app

try:  # typer >= 0.2x vendors click as typer._click; older releases use click itself
    from typer._click.exceptions import ClickException
except ImportError:  # pragma: no cover - depends on the installed typer
    from click.exceptions import ClickException  # type: ignore[no-redef,assignment]

#: a diverged run (sbhm.errors.EXIT_FAILED)
EXIT_DIVERGED = EXIT_FAILED


def say_error(message: str) -> None:
    """One line on stderr: ``error: <sentence>.`` (:func:`sbhm.errors.error_line`)."""
    errors.say_error(" ".join(str(message).split()).replace(": Value error, ", ": "))  # typer's wording for a bad choice


def exit_code(exc: BaseException) -> int:
    """Print one ``error:`` line for ``exc`` and return its exit code."""
    from sbhm.errors import DivergenceError

    if os.environ.get("SBHM_DEBUG"):
        import traceback

        traceback.print_exception(exc)
    if isinstance(exc, DivergenceError):
        say_error(str(exc))
        return EXIT_DIVERGED
    if isinstance(exc, UnicodeDecodeError):  # a binary file given where text is read
        say_error(f"a file given is not UTF-8 text ({exc.reason})")
        return EXIT_INPUT
    if isinstance(exc, ValueError):  # InputError and the other value checks of the library
        say_error(str(exc))
        return EXIT_INPUT
    if isinstance(exc, OSError):
        what = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        say_error(f"cannot use{what}: {exc.strerror or exc}")
        return EXIT_INPUT
    say_error(
        f"unexpected failure ({type(exc).__name__}: {exc}); this is a bug in sbhm, "
        "rerun with SBHM_DEBUG=1 to see the traceback"
    )
    return 1


def guarded(command: Callable[..., None]) -> Callable[..., None]:
    """``command`` with every failure turned into one ``error:`` line and its exit code."""

    @functools.wraps(command)
    def run(*args: Any, **kwargs: Any) -> None:
        try:
            with warnings.catch_warnings():
                # numeric overflow in extreme input is reported by the library as one sentence
                warnings.simplefilter("ignore", RuntimeWarning)
                command(*args, **kwargs)
        except (typer.Exit, typer.Abort, KeyboardInterrupt):
            raise
        except Exception as exc:  # noqa: BLE001 - every failure becomes one sentence
            raise typer.Exit(exit_code(exc)) from None

    return run


def _escaped(text: Optional[str]) -> Optional[str]:
    return escape(text) if text else text


class _Command(TyperCommand):
    """A command whose help texts (its own and its options') print literally under rich."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.help and not self.short_help:  # the commands list: the first paragraph, one line
            self.short_help = " ".join(inspect.cleandoc(self.help).split("\n\n")[0].split())
        self.help = _escaped(self.help)
        self.short_help = _escaped(self.short_help)
        for param in self.params:
            if getattr(param, "help", None):
                param.help = _escaped(param.help)  # type: ignore[attr-defined]

    def get_params(self, ctx: Any) -> list[Any]:
        """The parameters, ``--help`` included, with no ``<bool>``/``<path>`` types shown."""
        return readable(super().get_params(ctx))


class _Group(TyperGroup):
    """The app's group: usage errors (unknown option, bad choice, missing value) are
    reported like every other input error, as one ``error:`` line on stderr (exit 2),
    instead of a usage box."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.help = _escaped(self.help)

    def get_params(self, ctx: Any) -> list[Any]:
        """The parameters, ``--help`` included, with no ``<bool>`` type shown."""
        return readable(super().get_params(ctx))

    def main(  # type: ignore[override]
        self,
        args: Any = None,
        prog_name: Optional[str] = None,
        complete_var: Optional[str] = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `sbhm`: show the help
                exc.show()
            else:
                say_error(exc.format_message())
            sys.exit(exc.exit_code)
        except (typer.Abort, KeyboardInterrupt):
            sys.stderr.write("error: aborted\n")
            sys.exit(EXIT_ABORTED)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=_Group,
    name="sbhm",
    help=(
        "Seated-operator vertical shock and vibration with lumped-mass human models. "
        "SI units throughout: m, s, kg, N; forces are compression positive."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

#: every command: name -> function (one module per command group)
COMMANDS: dict[str, Callable[..., None]] = {
    "models": models_command,
    "simulate": simulate_command,
    "assess": assess_command,
    "calibrate": calibrate_command,
    "compare": compare_command,
    "modes": modes_command,
    "response": response_command,
    "ride": ride_command,
    "report": report_cli,
    "optimise": optimise_command,  # design optimisation over a study's scenarios (sbhm.optimise)
}
for _name, _function in COMMANDS.items():
    app.command(_name, cls=_Command)(guarded(_function))
# sbhm study check|run|status|summary: the command group lives with the studies
app.add_typer(study_app, name="study", help="Design studies: check, run (local or Dask, resumable), status and summary of a study file.")


def main() -> None:  # pragma: no cover - thin wrapper for `python -m sbhm` and `python -m sbhm.cli`
    app()


__all__ = ["COMMANDS", "EXIT_DIVERGED", "EXIT_INPUT", "app", "exit_code", "guarded", "main", "say_error"]
