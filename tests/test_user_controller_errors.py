"""A user's own Python controller: its update runs in Python inside the compiled loop, with
the same log as the loop in Python; one that returns something wrong stops the run at that
update, with an error naming the controller, the time and what it returned, in Simulation
and in the batch; what it raises itself comes out as it is."""

import math

import numpy as np
import pytest

from controllers import PID, ControllerError, Reference, Wrench, checked_wrench
from huauv_mj.sim.batch import BatchSimulation, Vehicle
from huauv_mj.sim.simulation import Simulation, Start


def _reference(t: float) -> Reference:
    return Reference((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)


class _Returns:
    name = "user_pd"

    def __init__(self, after: float, value: object) -> None:
        self.after, self.value = after, value

    def update(self, state, ref, t):
        return self.value if t >= self.after else Wrench(15.0, (0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    "value, words",
    [
        (
            (1.0, (0.0, 0.0, 0.0)),
            ["'user_pd' (_Returns)", "t = 0.05 s", "(1.0, (0.0, 0.0, 0.0))", "not a Wrench"],
        ),
        (Wrench(math.nan, (0.0, 0.0, 0.0)), ["'user_pd'", "t = 0.05 s", "non-finite thrust"]),
        (Wrench(1.0, (0.0, math.inf, 0.0)), ["non-finite moments[1]"]),
        (Wrench(1.0, (0.0, 0.0)), ["2 moments, not 3"]),
    ],
)
@pytest.mark.parametrize("fast", [None, False], ids=["compiled-loop", "python-loop"])
def test_a_bad_wrench_stops_the_run_at_that_update_and_names_it(value, words, fast):
    sim = Simulation(controller=_Returns(0.05, value), reference=_reference, fast=fast)
    with pytest.raises(Exception) as err:  # MuJoCo's callback: the ControllerError, in context
        sim.run(1.0)
    assert isinstance(err.value, ControllerError) or isinstance(
        err.value.__cause__, ControllerError
    ), repr(err.value)
    message = str(err.value)
    for w in words:
        assert w in message, message
    assert sim.data.time == pytest.approx(0.05, abs=1e-9)  # it stopped at that update
    assert sim.loop.calls == 5  # the updates at 0, ..., 0.04 s; the sixth was refused


@pytest.mark.parametrize(
    "value, words",
    [
        ((1.0, (0.0, 0.0, 0.0)), ["'user_pd' (_Returns)", "t = 0.05 s", "not a Wrench"]),
        (Wrench(math.nan, (0.0, 0.0, 0.0)), ["'user_pd'", "t = 0.05 s", "non-finite thrust"]),
    ],
)
def test_a_bad_wrench_in_the_batch_stops_the_run_and_names_it(value, words):
    vs = [Vehicle("pid", _reference, 1.0), Vehicle(_Returns(0.05, value), _reference, 1.0)]
    with pytest.raises(ControllerError) as err:
        BatchSimulation(vs, nthread=2).run()
    for w in words:
        assert w in str(err.value), str(err.value)


class _Raises(_Returns):  # not a wrench gone wrong: a bug of its own
    def update(self, state, ref, t):
        if t >= self.after:
            raise ZeroDivisionError(f"the user's own bug at {t}")
        return Wrench(15.0, (0.0, 0.0, 0.0))


def test_what_a_controller_raises_itself_comes_out_with_its_type_and_message():
    sim = Simulation(controller=_Raises(0.1, None), reference=_reference)
    with pytest.raises(Exception, match="ZeroDivisionError: the user's own bug at 0.1") as err:
        sim.run(1.0)
    assert isinstance(err.value.__cause__, ZeroDivisionError)
    with pytest.raises(ZeroDivisionError, match="the user's own bug at 0.1"):
        BatchSimulation([Vehicle(_Raises(0.1, None), _reference, 1.0)]).run()


class _PD:
    """A user's four-line PD of the README's Controller shape."""

    name = "pd"

    def reset(self):
        pass

    def update(self, state, ref, t):
        ez, ex, ey = (ref.pos[i] - state.pos[i] for i in (2, 0, 1))
        return Wrench(14.7 + 8.0 * ez - 4.0 * state.vel[2],
                      (-2.0 * state.euler[0] - 0.4 * state.omega[0] - 0.3 * ey,
                       -2.0 * state.euler[1] - 0.4 * state.omega[1] + 0.3 * ex, 0.0))  # fmt: skip


@pytest.mark.parametrize("controller", [_PD, PID], ids=["user-pd", "pid-as-an-object"])
def test_a_python_controllers_log_is_the_python_loops_bit_for_bit(controller):
    class Wrapped:  # not a law function: the Python-controller path
        name = "wrapped"

        def __init__(self):
            self.inner = controller()

        def reset(self):
            self.inner.reset()

        def update(self, state, ref, t):
            return self.inner.update(state, ref, t)

    logs = []
    for fast in (None, False):
        sim = Simulation(controller=Wrapped(), reference=_reference, start=Start(pos=(0.2, 0, 0.5)),
                         fast=fast)  # fmt: skip
        assert sim.loop.fast == (fast is None)
        logs.append(sim.run(3.0))
    for key in logs[0].arrays:
        np.testing.assert_array_equal(logs[0][key], logs[1][key], err_msg=key)
    assert np.isfinite(logs[0]["pos"]).all()


def test_a_good_wrench_passes_as_floats():
    assert checked_wrench(object(), Wrench(3, (1, 2, 3)), 0.0) == (3.0, (1.0, 2.0, 3.0))
    with pytest.raises(ControllerError):
        checked_wrench(object(), None, 0.0)


def test_a_failing_vehicle_stops_the_other_parts_of_the_batch_too():
    """The other thread's part stops at its next stretch (REF_MAX periods) once the failing
    part has raised, long before its own end."""
    vs = [Vehicle("pid", _reference, 150.0), Vehicle(_Raises(0.1, None), _reference, 150.0)]
    sim = BatchSimulation(vs, nthread=2)
    assert sim.threads == 2 and len(sim.parts) == 2  # one vehicle a part
    with pytest.raises(ZeroDivisionError):
        sim.run()
    assert sim.loops[0].calls < 15000 / 2  # stopped long before its 150 s (15000 updates)


class _RaisesKeyError:
    name = "user_raises"

    def update(self, state, ref, t):
        raise KeyError("gains")


@pytest.mark.parametrize("fast", [None, False], ids=["compiled-loop", "python-loop"])
def test_except_controllererror_and_the_controllers_own_type_catch_what_the_docs_say(fast):
    """docs/api.md: a bad return stops the run "with a ControllerError", and what update
    raises "comes out with its type": both are caught by those types (and by CallbackError,
    which carries the callback's context)."""
    from huauv_mj.physics.dispatch import CallbackError

    bad = (1.0, (0.0, 0.0, 0.0))
    with pytest.raises(ControllerError):
        Simulation(controller=_Returns(0.05, bad), reference=_reference, fast=fast).run(1.0)
    with pytest.raises(KeyError) as err:
        Simulation(controller=_RaisesKeyError(), reference=_reference, fast=fast).run(1.0)
    assert isinstance(err.value, CallbackError) or isinstance(err.value, KeyError)
