"""A user's own Python controller that returns something wrong stops the run at that update,
with an error naming the controller, the time and what it returned."""

import math

import pytest

from controllers import ControllerError, Reference, Wrench, checked_wrench
from huauv_mj.sim.simulation import Simulation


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
@pytest.mark.filterwarnings("ignore::UserWarning")  # a Python controller is not compiled
def test_a_bad_wrench_stops_the_run_at_that_update_and_names_it(value, words):
    sim = Simulation(controller=_Returns(0.05, value), reference=_reference)
    with pytest.raises(Exception) as err:
        sim.run(1.0)
    message = str(err.value)
    for w in words:
        assert w in message, message
    assert sim.data.time == pytest.approx(0.05, abs=1e-9)  # it stopped at that update


def test_a_good_wrench_passes_as_floats():
    assert checked_wrench(object(), Wrench(3, (1, 2, 3)), 0.0) == (3.0, (1.0, 2.0, 3.0))
    with pytest.raises(ControllerError):
        checked_wrench(object(), None, 0.0)
