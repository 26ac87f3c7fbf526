"""Conditional adaptation (``robust-aw``, an extension): lambda_x and lambda_y are held while
the cascade fades their loop out or held the tilt at its limit; otherwise eq. 23 exactly."""

from dataclasses import replace

import numpy as np
import pytest

import controllers
from controllers import Reference, RobustAntiWindup, RobustBackstepping, State
from controllers.base import ControllerError
from controllers.cascade import A_MIN
from huauv_mj.core.params import VehicleParams
from huauv_mj.experiments import scenarios
from huauv_mj.sim.simulation import Simulation

DT = 0.01
LEVEL = (0.0, 0.0, 0.0)


def _drive(law, state, ref, steps=50):
    """lambda after each of ``steps`` control periods at a fixed state."""
    out = []
    for k in range(steps):
        law.update(state, ref, k * DT)
        out.append(law.lam.copy())
    return np.array(out)


def test_lambda_xy_is_held_while_the_loop_is_faded_out():
    """2 m above the set point with 0.3 m of x error: the altitude loop asks for less than
    a_min (a fall), so the cascade fades the tilt out. Off, lambda_x integrates at -k3 sat;
    on, lambda_x and lambda_y stay at 0 while lambda_z (not faded) adapts as eq. 23."""
    state = State((0.3, -0.2, 2.0), (0.0, 0.0, 0.0), LEVEL, LEVEL)
    ref = Reference((0.0, 0.0, 0.0))
    off = _drive(RobustBackstepping(), state, ref)
    on = RobustAntiWindup()
    lam = _drive(on, state, ref)
    assert on.params[0].anti_windup == 1 and RobustBackstepping().params[0].anti_windup == 0
    k3 = on.gains.k3_pos
    # off: e2 = k1 e1 = 0.6 > phi, so lambda falls at k3 until the projection bound
    assert off[10, 0] == pytest.approx(-k3 * 10 * DT, rel=1e-9)
    assert off[10, 1] == pytest.approx(+k3 * 10 * DT, rel=1e-9)
    np.testing.assert_array_equal(lam[:, :2], 0.0)
    np.testing.assert_array_equal(lam[:, 2:], off[:, 2:])  # z and attitude: unchanged


def test_lambda_xy_adapts_when_the_loop_acts_and_is_held_at_the_tilt_limit():
    """1 m below the set point (a climb: a_z well above a_min): a small x error is within the
    tilt limit, so lambda_x adapts as eq. 23; a 5 m x error saturates the tilt reference, and
    from the next period lambda_x is held."""
    ref = Reference((0.0, 0.0, 0.0))
    small = State((0.05, 0.0, -1.0), LEVEL, LEVEL, LEVEL)
    np.testing.assert_array_equal(
        _drive(RobustAntiWindup(), small, ref), _drive(RobustBackstepping(), small, ref)
    )
    big = State((5.0, 0.0, -1.0), LEVEL, LEVEL, LEVEL)
    on, off = _drive(RobustAntiWindup(), big, ref), _drive(RobustBackstepping(), big, ref)
    np.testing.assert_array_equal(on[0], off[0])  # the first period adapts (no history yet)
    np.testing.assert_array_equal(on[1:, 0], on[0, 0])  # then held: the tilt is at its limit
    assert off[-1, 0] < on[0, 0]


def test_a_fall_demand_is_below_a_min():
    """The premise of the first test, checked: the altitude loop's demand there is < a_min."""
    law = RobustBackstepping()
    w = law.update(State((0.3, -0.2, 2.0), LEVEL, LEVEL, LEVEL), Reference(LEVEL), 0.0)
    assert w.thrust / law.model.params.mass < A_MIN


def test_off_by_default_and_a_bad_flag_is_refused():
    assert "robust-aw" in controllers.CONTROLLERS
    assert "robust-aw" not in controllers.PAPER_CONTROLLERS
    assert RobustBackstepping().anti_windup is False
    with pytest.raises(ControllerError, match="anti_windup"):
        RobustBackstepping(anti_windup=1)


def test_without_fading_or_tilt_limits_the_option_changes_nothing():
    """Hover in air under the paper's uncertainty, 0.1 m off: the cascade never fades nor
    limits the tilt, so robust-aw's log is robust's, bit for bit (the option acts only in
    its condition; eq. 23 is otherwise untouched)."""
    sc = scenarios.get("hover-air")
    p = VehicleParams().replace(uncertainty_scale=1.0)
    start = replace(sc.start, pos=(0.1, -0.1, 1.9))
    logs = []
    for name in ("robust", "robust-aw"):
        sim = Simulation(params=p, controller=name, reference=sc.reference(), start=start)
        logs.append(sim.run(5.0))
    for key in logs[0].arrays:
        np.testing.assert_array_equal(logs[0][key], logs[1][key], err_msg=key)
