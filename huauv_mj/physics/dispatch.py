"""Per-model dispatch for MuJoCo's process-global callbacks.

The fluid is an engine plugin (:mod:`huauv_mj.physics.hydro`) and needs none of this; the callbacks
serve the Python fluid (:mod:`huauv_mj.physics.python_fluid`), a user's own forces, and
the control loop. MuJoCo has one ``mjcb_passive`` and one ``mjcb_control`` for the whole
process. This module installs a dispatcher in each slot that looks the calling model up by
identity and runs only the handlers registered for it. Any other model (a second
simulation, a dm_control cartpole) gets nothing from us; if a foreign callback was
installed before ours, those models are passed on to it unchanged.

Registration is a context manager and nests: the dispatcher goes in with the first handler
and the previous callback comes back with the last one. An exception inside a handler comes
out of ``mj_step`` as :class:`CallbackError`, naming the handler, the model and the time.

Compiling a model while *any* Python callback is installed fails in the MuJoCo bindings
("engine error: Python exception raised", google-deepmind/mujoco#1376: the compiler steps
an internal mjData that has no Python object). :func:`suspended` lifts our dispatchers for
the duration of a compile; :func:`huauv_mj.physics.model.load_model` uses it. Models of other
libraries (a dm_control environment) should be built outside our ``with`` blocks, or inside
``callbacks.suspended()``.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Callable, Iterator
from typing import Any, NamedTuple

import mujoco

from huauv_mj.physics import native

__all__ = ["CallbackError", "Phase", "handlers_for", "in_context", "is_installed", "registered",
           "suspended"]  # fmt: skip

Handler = Callable[[Any, Any], None]


class CallbackError(RuntimeError):
    """A registered handler raised inside a MuJoCo callback. The error raised is also of
    the handler's own exception type where Python allows it (:func:`in_context`), so that
    ``except ControllerError`` or ``except KeyError`` catch what a controller raised."""


_KINDS: dict[type, type] = {}  # a handler's exception type -> its CallbackError subclass


def in_context(exc: BaseException, message: str) -> CallbackError:
    """``message`` as a CallbackError that is also an instance of ``type(exc)`` (a class made
    once per type); a plain CallbackError where the two cannot be combined."""
    kind = type(exc)
    if kind not in _KINDS:
        try:
            _KINDS[kind] = type(f"CallbackError[{kind.__name__}]", (CallbackError, kind), {})
        except TypeError:  # instance lay-outs that cannot be combined (OSError's, say)
            _KINDS[kind] = CallbackError
    try:
        return _KINDS[kind](message)
    except Exception:  # a type whose constructor takes other arguments
        return CallbackError(message)


class Phase:
    """The two callback slots we dispatch."""

    PASSIVE = "passive"
    CONTROL = "control"


_SLOTS = {
    Phase.PASSIVE: (mujoco.get_mjcb_passive, mujoco.set_mjcb_passive),
    Phase.CONTROL: (mujoco.get_mjcb_control, mujoco.set_mjcb_control),
}


class _Entry(NamedTuple):
    order: int
    token: int
    label: str
    handler: Handler
    period: int | None  # the handler acts only every ``period`` steps
    update: tuple[int, int] | None  # a compiled update the divider calls before ``handler``


class _Dispatcher:
    """Owns one callback slot while at least one handler is registered."""

    def __init__(self, phase: str) -> None:
        self.phase = phase
        self._get, self._set = _SLOTS[phase]
        self._table: dict[int, list[_Entry]] = {}  # model address -> entries, in run order
        self._fast: dict[int, tuple[tuple[str, Handler], ...]] = {}
        self._models: dict[int, Any] = {}  # keeps registered models alive (stable address)
        self._previous: Handler | None = None
        self._installed = False

    def __call__(self, m: Any, d: Any) -> None:
        entries = self._fast.get(m._address)
        if entries is None:
            if self._previous is not None:
                self._previous(m, d)
            return
        for label, handler in entries:
            try:
                handler(m, d)
            except CallbackError:
                raise
            except Exception as exc:  # re-raised with context, never swallowed
                why = f"{type(exc).__name__}: {exc}"
                raise in_context(exc, f"{self.phase} callback {label!r} failed for model at "
                                 f"time {d.time:.6f} s: {why}") from exc  # fmt: skip

    def add(self, model: Any, entry: _Entry) -> None:
        if not self._installed:
            current = self._get()
            self._previous = None if current is self else current
            self._set(self)
            self._installed = True
            if self.phase == Phase.CONTROL and (lay := native.layer()) is not None:
                lay.wrap(foreign=self._previous is not None)
        key = model._address
        self._models[key] = model
        entries = self._table.setdefault(key, [])
        entries.append(entry)
        entries.sort(key=lambda e: (e.order, e.token))
        self._refresh(key)

    def remove(self, model: Any, token: int) -> None:
        key = model._address
        entries = [e for e in self._table.get(key, []) if e.token != token]
        if entries:
            self._table[key] = entries
        else:
            self._table.pop(key, None)
            self._models.pop(key, None)
        self._refresh(key)
        if not self._table and self._installed:
            if self.phase == Phase.CONTROL and (lay := native.layer()) is not None:
                lay.unwrap()
            if self._get() is self:
                self._set(self._previous)
            self._previous = None
            self._installed = False

    def _refresh(self, key: int) -> None:
        if key in self._table:
            self._fast[key] = tuple((e.label, e.handler) for e in self._table[key])
        else:
            self._fast.pop(key, None)

    def labels(self, model: Any) -> list[str]:
        return [e.label for e in self._table.get(model._address, [])]

    def entries(self, model: Any) -> list[_Entry]:
        return list(self._table.get(model._address, []))


_DISPATCHERS = {phase: _Dispatcher(phase) for phase in _SLOTS}
_TOKENS = itertools.count(1)


def _sync_native(model: Any) -> None:
    """Tell the compiled rate divider the control period of ``model``'s handlers."""
    lay = native.layer()
    if lay is None:
        return
    control = _DISPATCHERS[Phase.CONTROL].entries(model)
    if not control:
        lay.forget(model)
        return
    periods = [e.period for e in control]
    period = math.gcd(*periods) if periods and None not in periods else 0  # type: ignore[arg-type]
    update = control[0].update if len(control) == 1 else None
    lay.configure(model, period, update)


@contextlib.contextmanager
def registered(
    model: Any,
    phase: str,
    handler: Handler,
    *,
    label: str,
    order: int = 0,
    period: int | None = None,
    update: tuple[int, int] | None = None,
) -> Iterator[None]:
    """Register ``handler(m, d)`` for ``model`` in ``phase`` for the ``with`` block.

    Handlers of one model and phase run in ascending ``order``. ``period`` (control phase)
    promises that the handler acts only every ``period`` physics steps, counted from its
    first call and restarted when time goes backwards (as
    :class:`~huauv_mj.sim.control_loop.ControlLoop` does); the compiled rate divider then
    skips the Python call on the other steps. ``update`` (control phase; the addresses of a
    compiled update and its context, :meth:`ControlLoop.native_entry`) is what the divider
    calls instead of ``handler`` while it is the model's only control handler; ``handler``
    runs where the update reports it could not, or without the divider.
    """
    if phase not in _DISPATCHERS:
        raise ValueError(f"unknown callback phase {phase!r}; known: {sorted(_DISPATCHERS)}")
    if not isinstance(model, mujoco.MjModel):
        raise TypeError(f"model must be a mujoco.MjModel, got {type(model).__name__}")
    if period is not None and (isinstance(period, bool) or not isinstance(period, int)):
        raise TypeError(f"period must be an int number of steps, got {period!r}")
    if period is not None and period < 1:
        raise ValueError(f"period must be >= 1 step, got {period}")
    dispatcher = _DISPATCHERS[phase]
    token = next(_TOKENS)
    dispatcher.add(model, _Entry(order, token, label, handler, period, update))
    _sync_native(model)
    try:
        yield
    finally:
        dispatcher.remove(model, token)
        _sync_native(model)


def handlers_for(model: Any, phase: str) -> list[str]:
    """Labels of the handlers registered for ``model`` in ``phase``, in run order."""
    return _DISPATCHERS[phase].labels(model)


def is_installed(phase: str) -> bool:
    """Whether our dispatcher currently owns the ``phase`` slot."""
    return _DISPATCHERS[phase]._installed


@contextlib.contextmanager
def suspended() -> Iterator[None]:
    """Hand the callback slots back to their previous owners for the ``with`` block."""
    lay = native.layer()
    lifted = []
    for dispatcher in _DISPATCHERS.values():
        if dispatcher._installed and dispatcher._get() is dispatcher:
            if lay is not None and dispatcher.phase == Phase.CONTROL:
                lay.unwrap()
            dispatcher._set(dispatcher._previous)
            lifted.append(dispatcher)
    try:
        yield
    finally:
        for dispatcher in lifted:
            dispatcher._set(dispatcher)
            if lay is not None and dispatcher.phase == Phase.CONTROL:
                lay.wrap(foreign=dispatcher._previous is not None)
