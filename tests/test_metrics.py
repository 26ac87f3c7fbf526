"""The metric functions against closed forms on synthetic signals."""

import math

import numpy as np
import pytest

from huauv_mj import metrics as mx

T = np.linspace(0.0, 40.0, 400001)  # 0.1 ms samples: interpolation error far below the tolerances


def _second_order(t, zeta, wn):
    wd = wn * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    return 1 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1 - zeta**2)


def test_first_order_step_has_closed_form_settling_and_rise():
    tau, y0, y1 = 1.7, 2.0, -2.0  # a dive: the metrics must follow the step's direction
    y = y1 + (y0 - y1) * np.exp(-T / tau)
    m = mx.step_metrics(T, y, 0.0, y0, y1)
    assert m.overshoot_m == pytest.approx(0.0, abs=1e-12)
    assert m.settling_s == pytest.approx(tau * math.log(50), rel=1e-4)  # |e| = 2 % of the step
    assert m.rise_s == pytest.approx(tau * math.log(9), rel=1e-4)  # 10 % -> 90 %
    assert m.steady_state_m == pytest.approx(np.mean(np.abs(y - y1)[T >= 36.0]), rel=1e-12)
    assert m.step_m == -4.0


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_second_order_overshoot_is_exp_of_minus_pi_zeta(zeta):
    wn = 2.0
    y = 3.0 * _second_order(T, zeta, wn)  # a 3 m step
    m = mx.step_metrics(T, y, 0.0, 0.0, 3.0)
    expected = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert m.overshoot_pct == pytest.approx(100 * expected, rel=1e-5)
    assert m.overshoot_m == pytest.approx(3.0 * expected, rel=1e-5)
    # settling: the last time |y - 1| = 2 %, found by bisection on the analytic response
    e = lambda t: abs(_second_order(np.array([t]), zeta, wn)[0] - 1) - 0.02  # noqa: E731
    grid = np.linspace(0, 40, 40001)
    k = np.flatnonzero(np.abs(_second_order(grid, zeta, wn) - 1) > 0.02)[-1]
    lo, hi = grid[k], grid[k + 1]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if e(mid) > 0 else (lo, mid)
    assert m.settling_s == pytest.approx(lo, abs=1e-3)


def test_rmse_effort_and_tilt():
    t = np.linspace(0.0, 10.0, 1001)
    y = np.full_like(t, 1.0)
    ref = np.zeros_like(t)
    euler = np.zeros((len(t), 3))
    euler[500] = (math.radians(30), math.radians(40), 1.0)
    ctrl = np.full((len(t), 8), 0.5)  # 4 N in all
    m = mx.step_metrics(t, y, 0.0, -1.0, 1.0, y_ref=ref, euler=euler, ctrl=ctrl)
    assert m.rmse_m == pytest.approx(1.0)
    assert m.overshoot_m == 0.0 and m.settling_s == 0.0
    tilt = math.degrees(math.acos(math.cos(math.radians(30)) * math.cos(math.radians(40))))
    assert m.max_tilt_deg == pytest.approx(tilt)
    assert m.effort_Ns == pytest.approx(4.0 * 10.01)  # the last sample holds one more period


def test_a_response_that_never_settles_reports_nan():
    t = np.linspace(0.0, 10.0, 101)
    y = 0.5 * np.sin(t)  # never reaches 90 % of the step, never inside the 2 % band
    m = mx.step_metrics(t, y, 0.0, 0.0, 1.0)
    assert math.isnan(m.settling_s) and math.isnan(m.rise_s)


def test_a_zero_step_is_an_error():
    with pytest.raises(ValueError, match="y1 != y0"):
        mx.step_metrics(T[:10], T[:10], 0.0, 1.0, 1.0)


def test_tracking_metrics_and_tables():
    t = np.linspace(0, 1, 11)
    pos = np.zeros((11, 3))
    ref = np.zeros((11, 3))
    ref[:, 0] = 0.3
    ref[:, 1] = 0.4
    m = mx.tracking_metrics(t, pos, ref, manoeuvre="figure8", controller="pid")
    assert m.rmse_m == pytest.approx(0.5) and m.max_error_m == pytest.approx(0.5)
    csv = mx.to_csv([m])
    assert csv.splitlines()[0].startswith(
        "manoeuvre,controller,overshoot_m,overshoot_pct,settling_s,rise_s,rmse_m"
    )
    md = mx.to_markdown([m])
    assert "| figure8 | pid | - |" in md and "0.500" in md
