"""Render cost per frame: huauv's frames (pose, camera, tint, caption) against a bare loop.

Usage: .venv/bin/python scripts/bench_render.py [--width W] [--height H] [--frames N]
Both loops use one ``mujoco.Renderer`` of the same size and camera in the same run; the bare
loop only calls ``update_scene`` and ``render``. Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import os

from huauv_mj.bench.measure import render_costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=270)
    parser.add_argument("--frames", type=int, default=60)
    args = parser.parse_args()
    m = render_costs(args.frames, args.width, args.height)
    print(f"{m['render_size']}, MUJOCO_GL={os.environ['MUJOCO_GL']}")
    print(f"bare mujoco.Renderer  {m['bare_render_ms_per_frame']:7.1f} ms/frame")
    ours, ratio = m["render_ms_per_frame"], m["render_ratio"]
    print(f"huauv frames          {ours:7.1f} ms/frame  ({ratio:.2f}x bare)")
    print(f"huauv frames in waves           ({m['render_waves_ratio']:.2f}x bare)")
    print(f"huauv frames 1280x720 {m['render_1280x720_ms_per_frame']:7.1f} ms/frame")


if __name__ == "__main__":
    main()
