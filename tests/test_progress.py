"""The long commands' progress bar: on a terminal only, and off with --quiet."""

from __future__ import annotations

import io
import sys

from huauv_mj.core.progress import bar


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_bar_shows_on_a_terminal_and_not_otherwise_or_when_quiet(monkeypatch):
    for stream, enabled, shown in ((_Terminal(), True, True), (_Terminal(), False, False),
                                   (io.StringIO(), True, False)):  # fmt: skip
        monkeypatch.setattr(sys, "stderr", stream)
        with bar(3, "seas", enabled) as b:
            b.delay = 0  # (it waits 2 s before it appears)
            b.update(3)
            b.refresh()
        assert ("seas" in stream.getvalue()) == shown, (enabled, stream.getvalue())


def test_every_long_command_has_quiet():
    from huauv_mj.cli.parser import _parsers, build_parser

    names = {
        p.prog: {o for a in p._actions for o in a.option_strings} for p in _parsers(build_parser())
    }
    for prog in ("huauv seas", "huauv bench", "huauv suite bench", "huauv claims",
                 "huauv sweep", "huauv mission"):  # fmt: skip
        assert "--quiet" in names[prog], prog
