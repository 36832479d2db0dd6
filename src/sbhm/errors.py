"""Exceptions that the command line turns into one sentence and an exit code, the exit
codes themselves, and the one form of that sentence (:func:`error_line`)."""

from __future__ import annotations

import sys

#: exit codes of every command: 2 bad input (also what click uses for usage errors),
#: 1 a run that diverged or a problem that cannot be met, 130 interrupted
EXIT_INPUT = 2
EXIT_FAILED = 1
EXIT_ABORTED = 130


def error_line(message: object) -> str:
    """``message`` as the one line every command prints on stderr: ``error: <sentence>.``
    (whitespace folded, a leading ``error:`` not doubled, a full stop at the end)."""
    text = " ".join(str(message).split())
    if text.lower().startswith("error: "):
        text = text[7:]
    if text and not text.endswith((".", "!", "?")):
        text += "."
    return f"error: {text}\n"


def say_error(message: object) -> None:
    """Write :func:`error_line` of ``message`` to stderr."""
    sys.stderr.write(error_line(message))
    sys.stderr.flush()


class InputError(ValueError):
    """Bad user input: the message is one sentence naming the field and the allowed range."""


class DivergenceError(RuntimeError):
    """The integration produced a non-finite state.

    Attributes
    ----------
    time : float
        Window time [s] (negative while settling) of the first non-finite state.
    where : str
        Name of the first element (or node) whose value was non-finite.
    """

    def __init__(self, time: float, where: str) -> None:
        self.time = time
        self.where = where
        super().__init__(
            f"the run diverged at t = {time:.6g} s in {where}: the state became non-finite; "
            "reduce dt or use solver='adaptive'"
        )
