"""Print the cost of one physics step: bare mj_step, with the fluid, and closed loop.

Usage: .venv/bin/python scripts/bench_step.py [--steps N]
A benchmark script, not a test: it prints figures and asserts nothing.
"""

from __future__ import annotations

import argparse
import time

import mujoco

from controllers import Reference
from huauv_mj import fluid
from huauv_mj.model import load_model
from huauv_mj.params import VehicleParams
from huauv_mj.simulation import Simulation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50000)
    n = parser.parse_args().steps
    model = load_model(params=VehicleParams())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
    t = time.perf_counter()
    mujoco.mj_step(model, data, nstep=n)
    bare = (time.perf_counter() - t) / n * 1e6
    print(f"bare mj_step             {bare:7.2f} us/step")
    for compiled in (False, True):
        mujoco.mj_resetDataKeyframe(model, data, model.key("hover").id)
        with fluid.install(model, compiled=compiled):
            t = time.perf_counter()
            mujoco.mj_step(model, data, nstep=n)
            cost = (time.perf_counter() - t) / n * 1e6
        label = "with C fluid" if compiled else "with Python fluid"
        print(f"{label:<24} {cost:7.2f} us/step  ({cost / bare:.1f}x bare)")
    for name in ("pid", "backstepping", "robust"):
        sim = Simulation(controller=name, reference=lambda t: Reference((0.0, 0.0, 2.0)))
        t = time.perf_counter()
        sim.run(n * sim.params.timestep)
        closed = (time.perf_counter() - t) / n * 1e6
        print(f"closed loop {name:<12} {closed:7.2f} us/step  ({closed / bare:.1f}x bare)")
    print("(closed loop runs with the C fluid, the C rate divider and the contact gate;")
    print(" bare mj_step keeps the collision pass, which the gate skips far from the seabed)")


if __name__ == "__main__":
    main()
