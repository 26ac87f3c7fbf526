"""Rendering a Gymnasium task as a script does: a frame on OSMesa and a clean exit with the
environment left open, and without a GL library a message that says which to choose."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = """
import gymnasium, huauv_mj.gym
env = gymnasium.make("huauv/Dive-v0", render_mode="rgb_array")
env.reset(seed=0)
try:
    print(env.render().shape)
except RuntimeError as exc:
    print("refused:", exc)
"""


def _run(**env) -> subprocess.CompletedProcess:
    base = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY")}
    return subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env=base | {"PYTHONPATH": str(ROOT)} | env, timeout=300)  # fmt: skip


def test_an_open_environment_renders_and_exits_cleanly():
    run = _run(MUJOCO_GL="osmesa")
    assert run.returncode == 0 and "(270, 480, 3)" in run.stdout, run.stderr
    assert "Exception ignored" not in run.stderr and "Traceback" not in run.stderr, run.stderr


def test_without_a_gl_library_it_says_which_to_choose():
    run = _run()
    assert run.returncode == 0, run.stderr
    assert "refused: cannot render with MUJOCO_GL=None" in run.stdout
    assert "set MUJOCO_GL=osmesa" in run.stdout
