"""``python -m sbhm.cli``: the command line."""

from sbhm.cli.app import main

main()
