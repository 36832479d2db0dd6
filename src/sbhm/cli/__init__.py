"""The ``sbhm`` command line (README.md, "Command line").

    sbhm models [--json]
    sbhm simulate --model sbhm --peak-velocity 10 --out run1

One module per command group: :mod:`~sbhm.cli.models`, :mod:`~sbhm.cli.simulate`,
:mod:`~sbhm.cli.assess`, :mod:`~sbhm.cli.calibrate` (calibrate, compare),
:mod:`~sbhm.cli.vibration` (modes, response) and :mod:`~sbhm.cli.ride`. Beside them:
:mod:`~sbhm.cli.options` (the typed option objects), :mod:`~sbhm.cli.output` (printing
and writing files whole), :mod:`~sbhm.cli.records` (records read from files and the
units they assumed), :mod:`~sbhm.cli.compile_notice` (the first-compile notice) and
:mod:`~sbhm.cli.application`, the typer application and the one mapping of failures to
exit codes (not ``app.py``: the package's ``app`` is the application itself, which the
script entry ``sbhm = "sbhm.cli:app"`` names). The commands call the library and own no
rule: every value is checked, converted and laid out as JSON by the library object it
goes to.

Every bad input ends with exit code 2 and one sentence on stderr that starts with
``error:``, and nothing is written; a run that diverges ends with exit code 1. Heavy
modules (pandas, matplotlib) are imported only by the commands that need them.
"""

from sbhm.cli.application import app, main

__all__ = ["app", "main"]
