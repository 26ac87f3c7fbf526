"""The Python and shell blocks of README.md and docs/*.md, as the test suite runs them
(tests/test_doc_blocks.py).

Each ```python block runs as a script (``python block.py``, as a user's file would, so a
process pool's spawned workers import it) and each ```bash block with ``bash -e``, on its
own, in a fresh folder where the checkout's
top-level folders are linked (so ``models/...`` and ``baselines/...`` resolve and what a
block writes stays out of the checkout), with the checkout on ``PYTHONPATH`` and its
``.venv/bin`` first on ``PATH``; it must exit 0 with no traceback, no "Exception ignored" and
no warning on its stderr. HTML comments on the lines just above a block's fence change how it runs
(shown on the page only in its source; several in one comment are separated by " ;; "):

* ``<!-- doc: skip REASON -->``: not run (the main job, the test suite itself, a crash
  demonstrated on purpose, a window);
* ``<!-- doc: replace OLD => NEW -->``: run with OLD replaced by NEW, for a small duration
  or a model that the page names as the user's own (several allowed);
* ``<!-- doc: output TEXT -->``: its stdout must contain TEXT (several allowed).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGES = ("README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")))
FENCE = re.compile(r"^```(python|bash)\n(.*?)^```", re.S | re.M)
MARK = re.compile(r"<!-- doc: (.*?) -->")
DIRECTIVE = re.compile(r"(skip|replace|output) ?(.*)")


@dataclass
class Block:
    page: str
    line: int
    lang: str
    code: str
    skip: str | None = None
    replace: list[tuple[str, str]] = field(default_factory=list)
    output: list[str] = field(default_factory=list)

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"

    def runnable(self) -> str:
        code = self.code
        for old, new in self.replace:
            if old not in code:
                raise ValueError(f"{self.id}: replace {old!r}: not in the block")
            code = code.replace(old, new)
        return code


def blocks() -> list[Block]:
    out = []
    for page in PAGES:
        text = (ROOT / page).read_text()
        for m in FENCE.finditer(text):
            line = text[: m.start()].count("\n") + 1
            block = Block(page, line, m.group(1), m.group(2))
            above = text[: m.start()].splitlines()
            marks = []
            while above and MARK.fullmatch(above[-1].strip()):
                marks[:0] = MARK.fullmatch(above.pop().strip()).group(1).split(" ;; ")
            for mark in marks:
                found = DIRECTIVE.fullmatch(mark)
                if found is None:
                    raise ValueError(f"{block.id}: unknown doc marker {mark!r}")
                kind, arg = found.groups()
                if kind == "skip":
                    block.skip = arg or "marked"
                elif kind == "replace":
                    old, new = arg.split(" => ")
                    block.replace.append((old, new))
                else:
                    block.output.append(arg)
            out.append(block)
    return out
