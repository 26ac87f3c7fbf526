"""The command-line reference (``docs/cli.md``), written from the parsers themselves."""

from __future__ import annotations

import argparse
import os

from huauv_mj.cli.parser import build_parser

__all__ = ["markdown"]

WIDTH = 100  # columns of the help text, whatever the terminal


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse offers no public walk of its subcommands
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _sections(parser: argparse.ArgumentParser, path: str) -> list[str]:
    out = [f"## `{path}`", "", "```text", parser.format_help().rstrip(), "```", ""]
    for name, sub in _subcommands(parser).items():
        out += _sections(sub, f"{path} {name}")
    return out


def markdown() -> str:
    """Every command's ``--help``, in the order the parser declares them."""
    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(WIDTH)  # argparse reads the width from here
    try:
        return "\n".join(_sections(build_parser(), "huauv"))
    finally:
        if columns is None:
            os.environ.pop("COLUMNS")
        else:
            os.environ["COLUMNS"] = columns
