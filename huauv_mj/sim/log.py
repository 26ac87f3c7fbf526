"""The simulation log: its schema, its rows as named arrays, saved atomically as ``.npz``."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.files import atomic_write

__all__ = [
    "LOG_KEYS",
    "ROTOR_KEYS",
    "ROW",
    "Log",
    "log_every",
    "row_layout",
    "row_width",
    "table_log",
]

# The log's schema, the one source: key -> (columns or None for a vector, meaning), in the
# order of a row's columns (the control loop's rows, huauv_mj.sim.control_update, derive their
# offsets from it); the README documents the same table (a test checks it).
LOG_KEYS: dict[str, tuple[int | None, str]] = {
    "t": (None, "time, s"),
    "pos": (3, "world position of the CoM: z up, z = 0 the surface"),
    "quat": (4, "orientation, w x y z"),
    "euler": (3, "roll, pitch, yaw (alpha, beta, gamma)"),
    "vel": (3, "world linear velocity of the CoM"),
    "omega": (3, "body angular velocity eta"),
    "ctrl": (8, "commanded thrust of each rotor in N"),
    "rotor_thrust": (8, "effective thrust of each rotor in N, after medium effectiveness"),
    "density": (None, "rho at the centre of mass"),
    "disturbance": (6, "injected Lambda: m/s^2 on x, y, z and rad/s^2 on roll, pitch, yaw"),
    "ref_pos": (3, "reference position, NaN where there is none"),
    "ref_euler": (3, "reference attitude, NaN where there is none"),
    "wrench": (4, "controller's desired thrust and moments, NaN in open loop"),
}


ROTOR_KEYS = ("ctrl", "rotor_thrust")  # one column per rotor (8 for the octorotor)
ROW = tuple((k, 1 if cols is None else cols) for k, (cols, _) in LOG_KEYS.items())


def row_layout(rotors: int) -> tuple[tuple[str, int], ...]:
    """:data:`ROW` with ``rotors`` command and thrust columns."""
    return tuple((k, rotors if k in ROTOR_KEYS else w) for k, w in ROW)


def row_width(rotors: int) -> int:
    """Columns of a log row for ``rotors`` rotors."""
    return sum(w for _, w in row_layout(rotors))


@dataclass
class Log:
    """Arrays sampled at the control rate (see :data:`LOG_KEYS`), plus metadata."""

    arrays: dict[str, np.ndarray]
    meta: dict[str, str] = field(default_factory=dict)

    @staticmethod
    def check_size(n: int, rotors: int = 8) -> None:
        """Raise ParameterError for a log of ``n`` rows larger than the machine's memory (a
        duration typed wrong), before a run makes it."""
        need = 8 * n * row_width(rotors)
        try:
            have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
        except (AttributeError, ValueError, OSError):  # not a POSIX system
            have = None
        if have and need > have:
            raise ParameterError(
                f"the run's log would be {n} rows, {need / 2**30:.3g} GiB, more than this "
                f"machine's {have / 2**30:.3g} GiB of memory: a shorter duration"
            )

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]

    def __len__(self) -> int:
        return len(self.arrays["t"])

    def truncate(self, n: int) -> None:
        self.arrays = {k: v[:n] for k, v in self.arrays.items()}

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` atomically (temp file, then rename)."""
        meta = {f"meta_{k}": np.array(v) for k, v in self.meta.items()}
        # uncompressed: compression saves a third of the size and costs 50x the time
        return atomic_write(path, lambda f: np.savez(f, **self.arrays, **meta))

    @classmethod
    def load(cls, path: str | Path) -> Log:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files if not k.startswith("meta_")}
            meta = {k[5:]: str(data[k]) for k in data.files if k.startswith("meta_")}
        return cls(arrays, meta)


def table_log(table: np.ndarray, rotors: int) -> Log:
    """A log whose arrays are views of ``table``'s columns (:data:`ROW`'s, for ``rotors``
    rotors; no copy)."""
    arrays, col = {}, 0
    for key, width in row_layout(rotors):
        arrays[key] = table[:, col] if width == 1 else table[:, col : col + width]
        col += width
    return Log(arrays)


def log_every(rate: float, log_rate: float | None) -> int:
    """Control periods per log row for ``log_rate`` [Hz] (None: every period); raises unless
    it divides the control ``rate``."""
    if log_rate is None:
        return 1
    ratio = rate / log_rate if log_rate and math.isfinite(log_rate) else 0.0
    every = round(ratio)
    if every < 1 or abs(ratio - every) > 1e-9 * ratio:
        raise ParameterError(f"log_rate must divide the control rate {rate:g} Hz, got {log_rate!r}")
    return every
