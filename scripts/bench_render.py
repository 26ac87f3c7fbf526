"""Render cost per frame: huauv's frames (pose, camera, tint, caption) against a bare loop.

Usage: .venv/bin/python scripts/bench_render.py [--width W] [--height H] [--frames N]
Both loops use one ``mujoco.Renderer`` of the same size in the same run; the bare loop only
calls ``update_scene`` and ``render``. Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "osmesa")

import mujoco  # noqa: E402

from huauv_mj import experiments, render  # noqa: E402
from huauv_mj.model import load_model  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=270)
    parser.add_argument("--frames", type=int, default=60)
    args = parser.parse_args()
    settings = render.RenderSettings(args.width, args.height, fps=30)
    log = experiments.run("air-to-water", "robust", duration=args.frames / 30 + 0.1).log
    model = load_model()
    data = mujoco.MjData(model)
    data.qpos[2] = 2.0
    mujoco.mj_forward(model, data)
    cam, _ = render._Camera(mujoco).aim(data.qpos[:3])  # the same view as our first frame
    with render._renderer(model, settings) as r:
        r.update_scene(data, camera=cam)
        r.render()  # warm up
        t = time.perf_counter()
        for _ in range(args.frames):
            r.update_scene(data, camera=cam)
            r.render()
        bare = (time.perf_counter() - t) / args.frames * 1e3
        stream = render.frames(log, model, settings, "bench", r)
        t = time.perf_counter()
        for _ in range(args.frames):
            next(stream)
        ours = (time.perf_counter() - t) / args.frames * 1e3
    print(f"{args.width}x{args.height}, MUJOCO_GL={os.environ['MUJOCO_GL']}")
    print(f"bare mujoco.Renderer  {bare:7.1f} ms/frame")
    print(f"huauv frames          {ours:7.1f} ms/frame  ({ours / bare:.2f}x bare)")


if __name__ == "__main__":
    main()
