"""A virtual X display for viewer tests: Xvfb with its screen in a file (``-fbdir``), so a
test can take a screenshot of what the viewer shows."""

from __future__ import annotations

import contextlib
import os
import shutil
import struct
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

SIZE = (1280, 720)


def read_screen(fbdir: str | Path) -> np.ndarray:
    """The screen as RGB (height, width, 3): Xvfb's XWD file, ZPixmap, 32 bits per pixel."""
    raw = (Path(fbdir) / "Xvfb_screen0").read_bytes()
    head = struct.unpack(">25I", raw[:100])
    header_size, width, height = head[0], head[4], head[5]
    byte_order, bits, stride, ncolors = head[7], head[11], head[12], head[19]
    if bits != 32:
        raise AssertionError(f"expected 32 bits per pixel, got {bits}")
    start = header_size + 12 * ncolors
    pixels = np.frombuffer(raw, np.uint8, height * stride, start).reshape(height, stride)
    pixels = pixels[:, : 4 * width].reshape(height, width, 4)
    return pixels[..., [2, 1, 0]] if byte_order == 0 else pixels[..., [1, 2, 3]]


@contextlib.contextmanager
def display(tmp: Path) -> Iterator[tuple[str, Path]]:
    """Start Xvfb on a free display number; yields (DISPLAY, fbdir)."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise FileNotFoundError("Xvfb")
    fbdir = tmp / "fb"
    fbdir.mkdir()
    for number in range(100 + os.getpid() % 50, 400, 7):
        if Path(f"/tmp/.X11-unix/X{number}").exists() or Path(f"/tmp/.X{number}-lock").exists():
            continue
        name = f":{number}"
        screen = f"{SIZE[0]}x{SIZE[1]}x24"
        cmd = [xvfb, name, "-screen", "0", screen, "-fbdir", str(fbdir), "-nolisten", "tcp"]
        server = subprocess.Popen(cmd, stderr=subprocess.DEVNULL)
        for _ in range(50):
            if (fbdir / "Xvfb_screen0").exists() and Path(f"/tmp/.X11-unix/X{number}").exists():
                break
            if server.poll() is not None:
                break
            time.sleep(0.1)
        if server.poll() is None:
            try:
                yield name, fbdir
            finally:
                server.terminate()
                server.wait()
            return
    raise RuntimeError("no free X display number for Xvfb")
