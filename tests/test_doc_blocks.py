"""Every Python and shell block of README.md and docs/*.md runs (tests/doc_blocks.py says
how, and how a page marks a block to skip, shorten or check its output)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from doc_blocks import ROOT, blocks

BLOCKS = blocks()
LINKED = ("baselines", "controllers", "docs", "huauv_mj", "models", "scripts", "studies", "tests")


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_the_block_runs(block, tmp_path):
    if block.skip:
        pytest.skip(block.skip)
    for name in LINKED:
        (tmp_path / name).symlink_to(ROOT / name)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    env.update(MUJOCO_GL="osmesa", PYTHONPATH=str(ROOT), HOME=str(tmp_path))
    env["PATH"] = f"{ROOT / '.venv' / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    code = block.runnable()
    if block.lang == "python":
        (tmp_path / "block.py").write_text(code)
        argv = [sys.executable, "block.py"]
    else:
        argv = ["bash", "-e", "-c", code]
    run = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)  # fmt: skip
    report = f"{block.id}\n--- stdout\n{run.stdout[-3000:]}\n--- stderr\n{run.stderr[-3000:]}"
    assert run.returncode == 0, report
    for bad in ("Traceback", "Exception ignored", "Warning"):
        assert bad not in run.stderr, report
    for text in block.output:
        assert text in run.stdout, report


def test_markers_are_read_and_a_stale_replacement_fails():
    """The runner itself: a page's markers reach the block, and a replacement whose text
    left the block is an error rather than a silent no-op."""
    from doc_blocks import Block

    marked = [b for b in BLOCKS if b.skip or b.replace or b.output]
    assert marked, "no block carries a marker"
    stale = Block("x.md", 1, "python", "run(duration=30)\n", replace=[("duration=60", "d=1")])
    with pytest.raises(ValueError, match="x.md:1: replace 'duration=60': not in the block"):
        stale.runnable()


def test_a_block_with_a_renamed_parameter_fails(tmp_path):
    """The check can fail: docs/api.md's Simulation block with ``params=`` renamed, as a
    stale snippet would have it, exits non-zero."""
    block = next(b for b in BLOCKS if b.page == "docs/api.md" and "Simulation(" in b.code)
    stale = block.runnable().replace("params=", "parameters=")
    assert stale != block.runnable()
    (tmp_path / "block.py").write_text(stale)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL="osmesa")
    run = subprocess.run([sys.executable, "block.py"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert run.returncode != 0 and "parameters" in run.stderr
