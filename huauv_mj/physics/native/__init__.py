"""The project's shared library: the huauv.fluid engine plugin and the control-rate divider.

The C files are compiled on first use with the system C compiler against the headers that
ship in the MuJoCo wheel, linked to the wheel's ``libmujoco``, and cached under
``$HUAUV_NATIVE_CACHE`` (default ``~/.cache/huauv-mj``), keyed by the sources and the MuJoCo
version. One library holds both:

* ``hydro_*.c``: the ``huauv.fluid`` engine plugin, registered with MuJoCo when the library
  is loaded (:func:`huauv_mj.physics.hydro.load_plugin`); models that declare it need it to compile;
* ``huauv_native.c``: the control-rate divider in ``mjcb_control``, which calls a model's
  Python control handler only on the steps where its fixed-rate loop runs (the laws are
  Python, compiled by numba: :mod:`huauv_mj.core.jit`). ``HUAUV_NATIVE=0`` leaves the divider
  out (the handler is then entered at every step, and returns at once on most).

The control layer sits *on top of* :mod:`huauv_mj.physics.dispatch`' Python dispatcher in the
process-global ``mjcb_control`` slot: whatever it does not handle natively it passes down to
it, unchanged.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
import threading
import warnings
from collections.abc import Iterator
from pathlib import Path

import mujoco

from huauv_mj.core.files import umask

__all__ = [
    "TAG",
    "BatchVehicle",
    "BuildError",
    "available",
    "layer",
    "library",
    "library_path",
    "profiler_suspended",
]

_HERE = Path(__file__).parent
_SOURCES = (*sorted(_HERE.glob("hydro_*.c")), _HERE / "huauv_native.c")
_HEADERS = tuple(sorted(_HERE.glob("*.h")))
_HOW = (
    "huauv-mj builds its library (the huauv.fluid plugin and the control-rate divider) with "
    "a C compiler on first use: install one (Debian: sudo apt-get install gcc) or point $CC "
    "at one, then call huauv_mj.physics.hydro.load_plugin() again"
)


# what marks a mujoco.batch vehicle's data (huauv_native.c's HUAUV_TAG, read from there)
TAG = float(re.search(r"#define HUAUV_TAG (\S+)", (_HERE / "huauv_native.c").read_text())[1])


class BatchVehicle(ctypes.Structure):
    """A vehicle of a ``mujoco.batch`` for the rate divider (``huauv_native.c``'s
    ``huauv_vehicle``): its compiled update and context, its schedule, the first step whose
    update could not run (``failed``, 1 + step; 0: none), and with ``timed`` the seconds its
    updates took. Its data's last two userdata hold its address and :data:`TAG`."""

    _fields_ = [
        ("update", ctypes.c_void_p),
        ("context", ctypes.c_void_p),
        ("period", ctypes.c_long),
        ("next_step", ctypes.c_long),
        ("last_step", ctypes.c_long),
        ("failed", ctypes.c_long),
        ("timed", ctypes.c_long),
        ("seconds", ctypes.c_double),
    ]


class BuildError(OSError):
    """The shared library could not be built; the message says how to build it."""


def _libmujoco() -> Path:
    found = sorted(glob.glob(str(Path(mujoco.__file__).parent / "libmujoco.so*")))
    if not found:
        raise BuildError("libmujoco shared library not found beside the mujoco bindings")
    return Path(found[0])


def _cache_dir() -> Path:
    root = os.environ.get("HUAUV_NATIVE_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "huauv-mj"


def library_path() -> Path:
    """The library's path, compiled into the cache first if it is not there yet.

    Raises :class:`BuildError` (an OSError) whose message says how to build it.
    """
    include = Path(mujoco.__file__).parent / "include"
    text = b"".join(f.read_bytes() for f in (*_SOURCES, *_HEADERS))
    key = hashlib.sha256(text + mujoco.__version__.encode()).hexdigest()[:16]
    target = _cache_dir() / f"huauv_{key}.so"
    if target.exists():
        return target
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise BuildError(f"no C compiler found (looked for $CC, cc, gcc). {_HOW}")
    libmujoco = _libmujoco()
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(suffix=".so", dir=target.parent)
    except OSError as exc:
        raise BuildError(
            f"cannot write the library cache {target.parent} ({exc}); set "
            "$HUAUV_NATIVE_CACHE to a writable folder"
        ) from exc
    os.close(fd)
    # -ffp-contract=off: no fused multiply-adds, so the paper's mode rounds as Python does;
    # -O3 runs more loops several elements at once, each element's operations unchanged (no
    # fast-math: nothing is reassociated), so the same bits as -O2
    cmd = [compiler, "-O3", "-shared", "-fPIC", "-ffp-contract=off", f"-I{include}"]
    link = [f"-L{libmujoco.parent}", f"-l:{libmujoco.name}", f"-Wl,-rpath,{libmujoco.parent}"]
    try:
        out = subprocess.run(
            [*cmd, *map(str, _SOURCES), "-o", tmp, *link, "-lm"],
            capture_output=True,
            text=True,
            check=False,
        )
        if out.returncode != 0:
            raise BuildError(f"compiling the library failed:\n{out.stderr.strip()}\n{_HOW}")
        os.chmod(tmp, 0o755 & ~umask())
        os.replace(tmp, target)  # atomic: a half-written library is never loaded
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target


_LIBRARY: ctypes.CDLL | None = None


def library() -> ctypes.CDLL:
    """The loaded library (built first if needed); loading it registers huauv.fluid."""
    global _LIBRARY
    if _LIBRARY is None:
        _LIBRARY = ctypes.CDLL(str(library_path()))
    return _LIBRARY


class _Layer:
    """The control dispatch in the loaded library, on top of the Python dispatcher."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib
        self._mujoco = ctypes.CDLL(str(_libmujoco()))  # the same, already loaded library
        self._slot = ctypes.c_void_p.in_dll(self._mujoco, "mjcb_control")
        self._own = ctypes.cast(lib.huauv_control, ctypes.c_void_p).value
        self._below: int | None = None
        self._foreign = False
        lib.huauv_set.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
        lib.huauv_set.restype = ctypes.c_int
        lib.huauv_forget.argtypes = [ctypes.c_void_p]
        lib.huauv_divider_phase.argtypes = [
            ctypes.c_void_p,
            ctypes.POINTER(ctypes.c_long),
            ctypes.POINTER(ctypes.c_long),
            ctypes.c_int,
        ]
        lib.huauv_divider_phase.restype = ctypes.c_int
        lib.huauv_set_below.argtypes = [ctypes.c_void_p, ctypes.c_int]
        lib.huauv_vehicle_size.restype = ctypes.c_long
        if lib.huauv_vehicle_size() != ctypes.sizeof(BatchVehicle):
            raise BuildError("huauv_vehicle's layout differs from BatchVehicle's")
        self._batches = 0  # batch_control blocks open, over all threads
        self._lock = threading.Lock()

    def wrap(self, foreign: bool) -> None:
        """Put the native control callback on top of whatever holds the slot now.

        ``foreign``: a callback that is not ours sits below the Python dispatcher, so models
        we do not know must still be passed down to it.
        """
        self._foreign = foreign
        if self._slot.value != self._own:
            self._below = self._slot.value
            self._slot.value = self._own
        self.lib.huauv_set_below(self._below, int(self._foreign))

    def unwrap(self) -> None:
        """Give the slot back to what was below the native callback."""
        if self._slot.value == self._own:
            self._slot.value = self._below
        self._below, self._foreign = None, False
        self.lib.huauv_set_below(None, 0)

    @contextlib.contextmanager
    def batch_control(self) -> Iterator[None]:
        """The native callback in the ``mjcb_control`` slot for the ``with`` block, so that a
        ``mujoco.batch``'s tagged vehicles (:class:`BatchVehicle`) run their updates in its
        steps; what held the slot comes back after the last block."""
        with self._lock:
            if self._batches == 0 and self._slot.value != self._own:
                self.wrap(foreign=self._slot.value is not None)
                self._unwrap = True
            elif self._batches == 0:
                self._unwrap = False
            self._batches += 1
        try:
            yield
        finally:
            with self._lock:
                self._batches -= 1
                if self._batches == 0 and self._unwrap:
                    self.unwrap()

    def configure(
        self, model: mujoco.MjModel, period: int, update: tuple[int, int] | None = None
    ) -> None:
        """Forward ``model``'s control callback every ``period`` steps (0: every step);
        with ``update`` (a compiled update's address and its context's), call that first."""
        fn, ctx = update if update is not None else (None, None)
        status = self.lib.huauv_set(model._address, period, fn, ctx)
        if status != 0:
            raise RuntimeError("too many models registered with the native callbacks")

    def divider_phase(
        self, model: mujoco.MjModel, phase: tuple[int, int] | None = None
    ) -> tuple[int, int] | None:
        """Read (or, with ``phase``, write) the rate divider's (next_step, last_step) for
        ``model``; None where the model has no entry."""
        nxt, last = ctypes.c_long(phase[0] if phase else 0), ctypes.c_long(phase[1] if phase else 0)
        ok = self.lib.huauv_divider_phase(
            model._address, ctypes.byref(nxt), ctypes.byref(last), int(phase is not None)
        )
        return None if ok != 0 else (nxt.value, last.value)

    def forget(self, model: mujoco.MjModel) -> None:
        self.lib.huauv_forget(model._address)


_LAYER: _Layer | None = None
_TRIED = False


def layer() -> _Layer | None:
    """The compiled rate divider, loaded on first call; None where it is unavailable or
    ``HUAUV_NATIVE=0``."""
    global _LAYER, _TRIED
    if not _TRIED:
        _TRIED = True
        if os.environ.get("HUAUV_NATIVE", "1") != "0":
            try:
                _LAYER = _Layer(library())
            except OSError as exc:
                warnings.warn(
                    f"huauv-mj: the compiled rate divider is unavailable ({exc})",
                    RuntimeWarning,
                    stacklevel=2,
                )
    return _LAYER


def available() -> bool:
    """Whether the compiled rate divider is in use."""
    return layer() is not None


_PROFILER = {"depth": 0, "saved": None}


@contextlib.contextmanager
def profiler_suspended() -> Iterator[None]:
    """Take MuJoCo's profiler clock (``mjcb_time``) out for the ``with`` block.

    The Python bindings install ``mjcb_time``, and with it MuJoCo times every stage of every
    step into ``mjData.timer``: about a fifth of a bare ``mj_step`` of the vehicle model. The
    slot is process-global (it takes no model), so while a block is active no model's
    ``timer`` statistics advance; physics is unchanged. Blocks nest; the clock comes back
    with the last. A no-op without the compiled layer.
    """
    lay = layer()
    if lay is None:
        yield
        return
    slot = ctypes.c_void_p.in_dll(lay._mujoco, "mjcb_time")
    if _PROFILER["depth"] == 0:
        _PROFILER["saved"] = slot.value
        slot.value = None
    _PROFILER["depth"] += 1
    try:
        yield
    finally:
        _PROFILER["depth"] -= 1
        if _PROFILER["depth"] == 0:
            slot.value = _PROFILER["saved"]
