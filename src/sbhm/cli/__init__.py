"""The ``sbhm`` command line (README.md, "Command line").

    sbhm models [--json]
    sbhm simulate --model sbhm --peak-velocity 10 --out run1

One module per command group: :mod:`~sbhm.cli.models`, :mod:`~sbhm.cli.simulate`,
:mod:`~sbhm.cli.assess`, :mod:`~sbhm.cli.calibrate` (calibrate, compare),
:mod:`~sbhm.cli.vibration` (modes, response) and :mod:`~sbhm.cli.ride`; their options as
typed objects in :mod:`~sbhm.cli.options`; printing and file writing in
:mod:`~sbhm.cli.output`; the typer application and the mapping of failures to exit codes
in :mod:`~sbhm.cli.app`. The commands call the library and own no rule: every value is
checked, converted and laid out as JSON by the library object it goes to.

Every bad input ends with exit code 2 and one sentence on stderr that starts with
``error:``, and nothing is written; a run that diverges ends with exit code 1. Heavy
modules (pandas, matplotlib) are imported only by the commands that need them.
"""

from sbhm.cli.app import app, main

__all__ = ["app", "main"]
