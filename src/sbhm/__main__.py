"""``python -m sbhm``: the command line (the same as the ``sbhm`` script)."""

from sbhm.cli import app

app()
