"""Print what the huauv.fluid plugin costs against bare mj_step, and how a mujoco.batch of 64
vehicles scales from 1 to 2 threads (ratios measured in one run).

Usage: .venv/bin/python scripts/bench_fluid.py [--steps N]
A benchmark script, not a test: it prints figures and asserts nothing.
"""

from __future__ import annotations

import argparse

from huauv_mj.bench.fluid import batch_rates, fluid_costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000)
    f = fluid_costs(parser.parse_args().steps)
    for where in ("air", "surface"):
        bare = f[f"bare_{where}_us_per_step"]
        print(f"{where}: bare mj_step {bare:.2f} us/step")
        for name in ("plugin_blend", "plugin_geometric_waves", "python_blend"):
            us, ratio = f[f"{name}_{where}_us_per_step"], f[f"{name}_{where}_ratio"]
            print(f"  {name:<24} {us:6.2f} us/step  {ratio:.2f}x bare")
    b = batch_rates()
    print(
        f"mujoco.batch of {b['batch_nsim']} vehicles: {b['batch_1_thread_steps_per_s']:.0f} "
        f"steps/s on 1 thread, {b['batch_2_thread_steps_per_s']:.0f} on 2 "
        f"({b['batch_thread_speedup']:.2f}x)"
    )


if __name__ == "__main__":
    main()
