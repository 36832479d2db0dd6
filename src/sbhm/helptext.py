"""Readable ``--help`` for every command (``sbhm ...`` and ``sbhm study ...``).

typer >= 0.2x prints a type in angle brackets where a parameter has no metavar
(``<bool>`` beside every flag, ``<path>`` beside an argument that names itself already
by its metavar, e.g. ``FILE``). :func:`readable` removes both, so a value is shown by its
metavar (FILE, DIR, N, tcp://HOST:PORT) or its choices (``euler|rk4|adaptive``), and a
flag by nothing. The command classes of :mod:`sbhm.cli.application` and
:mod:`sbhm.studies.commands` call it from ``get_params``, which also returns the
``--help`` option itself.
"""

from __future__ import annotations

from typing import Any


def readable(params: list[Any]) -> list[Any]:
    """``params`` (click parameters) with no type shown where it says nothing: a flag takes
    no value, and an argument's metavar is its name."""
    for p in params:
        if getattr(p, "is_flag", False) and p.metavar is None:
            p.metavar = ""  # a flag takes no value: nothing to show
        if p.param_type_name == "argument" and p.metavar and hasattr(p, "display_type_rich"):
            p.display_type_rich = lambda ctx: None  # the metavar is its name already
    return params


__all__ = ["readable"]
