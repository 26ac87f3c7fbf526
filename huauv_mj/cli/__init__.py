"""The command line, ``huauv``: every argument parser in :mod:`~huauv_mj.cli.parser`.

- :mod:`~huauv_mj.cli.parser`: the parsers and :func:`main`;
- :mod:`~huauv_mj.cli.args`: argument types and their checks;
- :mod:`~huauv_mj.cli.commands`: what each subcommand does.
"""

from huauv_mj.cli.parser import main

__all__ = ["main"]
