"""The compiled fast path: build, load and drive ``huauv_native.c`` and ``huauv_controller.c``.

The C files hold a per-model copy of the fluid forces, a control-rate divider (see
``huauv_native.c``'s header comment) and the control laws with their log rows
(``huauv_controller.h``). They are compiled on first use with the system C compiler against
the headers that ship in the MuJoCo wheel, and cached under ``$HUAUV_NATIVE_CACHE`` (default
``~/.cache/huauv-mj``), keyed by the sources and the MuJoCo version. Set ``HUAUV_NATIVE=0``
to use the pure-Python callbacks; when no compiler is found the Python callbacks are used
and a warning says so. Results agree either way (``tests/test_native.py``,
``tests/test_compiled_control.py``).

The layer sits *on top of* :mod:`huauv_mj.callbacks`' Python dispatchers in the process-global
slots: whatever it does not handle natively it passes down to them, unchanged.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Iterator
from pathlib import Path

import mujoco

from huauv_mj.log import umask
from huauv_mj.native.structs import DELAY_MAX, LOG_WIDTH, REF_MAX, ControllerStruct, FluidStruct

__all__ = [
    "DELAY_MAX",
    "LOG_WIDTH",
    "REF_MAX",
    "ControllerStruct",
    "FluidStruct",
    "available",
    "layer",
    "profiler_suspended",
]

_HERE = Path(__file__).parent
_SOURCES = tuple(_HERE / f for f in ("huauv_native.c", "huauv_controller.c", "huauv_allocation.c"))
_HEADERS = (_HERE / "huauv_controller.h",)
_SLOT_NAMES = {"passive": "mjcb_passive", "control": "mjcb_control"}


def _cache_dir() -> Path:
    root = os.environ.get("HUAUV_NATIVE_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "huauv-mj"


def _build() -> Path:
    """Compile the library if the cache lacks it; return its path. Raises OSError."""
    include = Path(mujoco.__file__).parent / "include"
    text = b"".join(f.read_bytes() for f in (*_SOURCES, *_HEADERS))
    key = hashlib.sha256(text + mujoco.__version__.encode()).hexdigest()[:16]
    target = _cache_dir() / f"huauv_native_{key}.so"
    if target.exists():
        return target
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise OSError("no C compiler found (looked for $CC, cc, gcc)")
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=target.parent)
    os.close(fd)
    # -ffp-contract=off: no fused multiply-adds, so C rounds as Python does
    cmd = [compiler, "-O2", "-shared", "-fPIC", "-ffp-contract=off", f"-I{include}"]
    try:
        out = subprocess.run(
            [*cmd, *map(str, _SOURCES), "-o", tmp, "-lm"],
            capture_output=True,
            text=True,
            check=False,
        )
        if out.returncode != 0:
            raise OSError(f"compiling the native callbacks failed:\n{out.stderr.strip()}")
        os.chmod(tmp, 0o755 & ~umask())
        os.replace(tmp, target)  # atomic: a half-written library is never loaded
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target


class _Layer:
    """The loaded library and its place on top of the Python dispatchers."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib
        if lib.huauv_abi() != ctypes.sizeof(FluidStruct):
            raise OSError("huauv_native.c and FluidStruct disagree on the struct layout")
        if lib.huauv_controller_abi() != ctypes.sizeof(ControllerStruct):
            raise OSError("huauv_controller.h and ControllerStruct disagree on the layout")
        mj = glob.glob(str(Path(mujoco.__file__).parent / "libmujoco.so*"))
        if not mj:
            raise OSError("libmujoco shared library not found beside the bindings")
        self._mujoco = ctypes.CDLL(mj[0])  # the same, already loaded library
        self._slots = {p: ctypes.c_void_p.in_dll(self._mujoco, s) for p, s in _SLOT_NAMES.items()}
        self._own = {
            "passive": ctypes.cast(lib.huauv_passive, ctypes.c_void_p).value,
            "control": ctypes.cast(lib.huauv_control, ctypes.c_void_p).value,
        }
        self._below: dict[str, int | None] = {"passive": None, "control": None}
        self._foreign = {"passive": False, "control": False}
        lib.huauv_set.argtypes = [
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_long,
            ctypes.c_void_p,
            ctypes.c_int,
        ]
        lib.huauv_set.restype = ctypes.c_int
        lib.huauv_forget.argtypes = [ctypes.c_void_p]
        lib.huauv_divider_phase.argtypes = [
            ctypes.c_void_p,
            ctypes.POINTER(ctypes.c_long),
            ctypes.POINTER(ctypes.c_long),
            ctypes.c_int,
        ]
        lib.huauv_divider_phase.restype = ctypes.c_int
        lib.huauv_set_below.argtypes = [
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
        ]

    def _push(self) -> None:
        b, f = self._below, self._foreign
        self.lib.huauv_set_below(b["passive"], b["control"], int(f["passive"]), int(f["control"]))

    def wrap(self, phase: str, foreign: bool) -> None:
        """Put the native callback on top of whatever holds ``phase``'s slot now.

        ``foreign``: a callback that is not ours sits below the Python dispatcher, so models
        we do not know must still be passed down to it.
        """
        slot = self._slots[phase]
        self._foreign[phase] = foreign
        if slot.value != self._own[phase]:
            self._below[phase] = slot.value
            slot.value = self._own[phase]
        self._push()

    def unwrap(self, phase: str) -> None:
        """Give ``phase``'s slot back to what was below the native callback."""
        slot = self._slots[phase]
        if slot.value == self._own[phase]:
            slot.value = self._below[phase]
        self._below[phase] = None
        self._foreign[phase] = False
        self._push()

    def configure(
        self,
        model: mujoco.MjModel,
        fluid: FluidStruct | None,
        python_passive: bool,
        period: int,
        controller: ControllerStruct | None = None,
        python_control: bool = True,
    ) -> None:
        """Set what the native callbacks do for ``model``."""
        ptr = ctypes.addressof(fluid) if fluid is not None else None
        cptr = ctypes.addressof(controller) if controller is not None else None
        status = self.lib.huauv_set(
            model._address, ptr, int(python_passive), period, cptr, int(python_control)
        )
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
    """The native layer, built and loaded on first call; None where it is unavailable."""
    global _LAYER, _TRIED
    if not _TRIED:
        _TRIED = True
        if os.environ.get("HUAUV_NATIVE", "1") != "0":
            try:
                _LAYER = _Layer(ctypes.CDLL(str(_build())))
            except OSError as exc:
                warnings.warn(
                    f"huauv-mj: compiled callbacks unavailable, using Python ones ({exc})",
                    RuntimeWarning,
                    stacklevel=2,
                )
    return _LAYER


def available() -> bool:
    """Whether the compiled callbacks are in use."""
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
