"""Files: atomic writes, and where the data shipped with the package lies."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_write", "data_dir", "umask"]

_PACKAGE = Path(__file__).resolve().parent.parent  # huauv_mj/


def data_dir(name: str) -> Path:
    """The folder of shipped data ``name`` ("models", "baselines"): inside the installed
    package (a wheel maps the checkout's top-level folders there), else the checkout's own."""
    for root in (_PACKAGE / name, _PACKAGE.parent / name):
        if root.is_dir():
            return root
    raise FileNotFoundError(f"no {name!r} folder in {_PACKAGE} or {_PACKAGE.parent}")


def umask() -> int:
    """The process's file-creation mask (os.umask can only be read by setting it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write: Callable[[BinaryIO], object]) -> Path:
    """Call ``write(fileobj)`` on a temporary file beside ``path``, then rename it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o666 & ~umask())  # mkstemp makes 0600; a result file is a normal file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
