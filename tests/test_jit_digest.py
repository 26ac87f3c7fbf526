"""The compiled kernels' disk cache is keyed on the code they inline (core.jit.digest): a law
edited in its own module, a helper it calls or a constant it reads never runs stale."""

import importlib
import os
import subprocess
import sys
import textwrap
import time

import pytest

from huauv_mj.core.jit import digest, enabled

LAW = """
import numpy as np
from controllers.law import LawController, jitable
from law_helper import assist
GAIN = {gain}
P = np.dtype([("k", "f8")])

@jitable
def law(p, mem, nm, s, ref, t, out):
    out.thrust = GAIN * assist(p.k)

class Mine(LawController):
    name = "mine"
    law = staticmethod(law)
    PARAMS, MEMORY = P, P
    def fill(self, p):
        p.k = 1.0
"""
HELPER = """
from huauv_mj.core.jit import jitable

@jitable
def assist(k):
    return {body}
"""
RUN = """
from controllers import Reference
from huauv_mj.sim.simulation import Simulation
from law_mine import Mine
sim = Simulation(controller=Mine(), reference=lambda t: Reference((0.0, 0.0, 2.0)), fast=True)
print(sim.run(0.02)["wrench"][-1, 0])
"""


def _write(folder, gain: float = 2.0, body: str = "k + 1.0") -> None:
    """Write the two modules as an edit would: each write's mtime two seconds past the last.
    Python takes a ``.pyc`` as current while its source keeps its size and its mtime in whole
    seconds, and every edit here keeps the size; written within one second, the next import
    would run the old bytecode, whether or not this shell writes bytecode."""
    for name, text in (("law_helper.py", HELPER.format(body=body)),
                       ("law_mine.py", LAW.format(gain=gain))):  # fmt: skip
        path = folder / name
        before = path.stat().st_mtime_ns if path.exists() else time.time_ns()
        path.write_text(textwrap.dedent(text))
        after = before + 2_000_000_000
        os.utime(path, ns=(after, after))


def _digest(folder, monkeypatch) -> str:
    monkeypatch.syspath_prepend(str(folder))
    for name in ("law_mine", "law_helper"):
        sys.modules.pop(name, None)
    importlib.invalidate_caches()
    try:
        return digest(importlib.import_module("law_mine").law)
    finally:
        for name in ("law_mine", "law_helper"):
            sys.modules.pop(name, None)


@pytest.mark.parametrize("change", [{"gain": 3.0}, {"body": "k - 1.0"}])
def test_the_digest_follows_the_law_its_helpers_and_its_constants(tmp_path, monkeypatch, change):
    _write(tmp_path)
    base = _digest(tmp_path, monkeypatch)
    _write(tmp_path)
    assert _digest(tmp_path, monkeypatch) == base  # the same code: the same key
    _write(tmp_path, **change)
    assert _digest(tmp_path, monkeypatch) != base


@pytest.mark.skipif(not enabled(), reason="the fast path is off")
def test_an_edited_helper_runs_as_edited_from_a_warm_disk_cache(tmp_path):
    """Two processes share a numba disk cache; between them the law's helper is edited. The
    second runs the edit (numba's own key, the kernel's bytecode, would run the first's)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), os.getcwd()]))  # fmt: skip

    def thrust() -> float:
        out = subprocess.run([sys.executable, "-c", RUN], env=env, cwd=tmp_path,
                             capture_output=True, text=True, timeout=300)  # fmt: skip
        assert out.returncode == 0, out.stderr
        return float(out.stdout.split()[-1])

    _write(tmp_path, body="k + 1.0")
    assert thrust() == 4.0  # 2 (1 + 1)
    _write(tmp_path, body="k + 2.0")
    assert thrust() == 6.0  # 2 (1 + 2), not the cached 4
