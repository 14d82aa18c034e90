"""``python -m tasp_cli.cli``: the same entry as the ``tasp`` command."""

from tasp_cli.cli.run import main

main()
