"""Print the cost of one physics step: bare mj_step, MuJoCo's share, the fluid, closed loop.

Usage: .venv/bin/python scripts/bench_step.py [--steps N]
A benchmark script, not a test: it prints figures and asserts nothing.
"""

from __future__ import annotations

import argparse

from huauv_mj.bench.fluid import fluid_costs
from huauv_mj.bench.measure import step_costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50000)
    steps = parser.parse_args().steps
    m = step_costs(steps)
    bare = m["bare_us_per_step"]
    print(f"bare mj_step             {bare:7.2f} us/step")
    f = fluid_costs(max(steps // 5, 200))
    for name, label in (("plugin_blend", "huauv.fluid, blend"),
                        ("plugin_geometric_waves", "geometric + waves"),
                        ("python_blend", "Python fluid")):  # fmt: skip
        cost, ratio = f[f"{name}_surface_us_per_step"], f[f"{name}_surface_ratio"]
        print(f"{label:<24} {cost:7.2f} us/step  ({ratio:.2f}x bare, at the surface)")
    floor = m["floor_us_per_step"]
    print(f"MuJoCo's share           {floor:7.2f} us/step  (no profiler clock, sensors, contacts)")
    python = m["closed_loop_python_us_per_step_by_controller"]
    kind = "compiled" if m["closed_loop_compiled"] else "Python"
    for name, closed in m["closed_loop_us_per_step_by_controller"].items():
        print(
            f"closed loop {name:<12} {closed:7.2f} us/step  ({closed / bare:.1f}x bare, "
            f"{closed / floor:.1f}x MuJoCo's share; {kind}); Python loop {python[name]:.2f}"
        )
    print("(a Simulation run takes out the bindings' profiler clock and the MJCF sensors, and")
    print(" skips the collision pass far from the seabed: bare mj_step pays all three)")


if __name__ == "__main__":
    main()
