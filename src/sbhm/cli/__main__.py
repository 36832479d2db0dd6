"""``python -m sbhm.cli``: the command line."""

from sbhm.cli.application import main

main()
