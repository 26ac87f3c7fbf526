"""The metric functions against closed forms on synthetic signals."""

import math

import numpy as np
import pytest

from huauv_mj.experiments import metrics as mx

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
        "manoeuvre,controller,overshoot_m,overshoot_pct,excursion_m,settling_s,rise_s,rmse_m"
    )
    md = mx.to_markdown([m])
    assert "| figure8 | pid | - |" in md and "0.500" in md


def test_overshoot_is_the_first_peak_and_a_late_excursion_is_its_own_column():
    """A 3 m step of a second-order response (zeta 0.7: first peak 4.6 %) and, long after, a
    0.3 m bump beyond the set point: the overshoot stays the first peak; the excursion (worst
    |y - y1| after first entering the band) is the bump; settling waits for the bump."""
    zeta, wn = 0.7, 2.0
    first = 3.0 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    y = 3.0 * _second_order(T, zeta, wn) + 0.3 * np.exp(-(((T - 30.0) / 0.5) ** 2))
    m = mx.step_metrics(T, y, 0.0, 0.0, 3.0)
    assert m.overshoot_m == pytest.approx(first, rel=1e-5)
    assert m.excursion_m == pytest.approx(0.3, rel=1e-6)
    # the bump leaves the 6 cm band until 0.3 exp(-s^2) = 0.06 on its way down
    assert m.settling_s == pytest.approx(30.0 + 0.5 * math.sqrt(math.log(5.0)), abs=1e-3)


def test_a_dip_beyond_a_dive_set_point_counts_in_the_dive_direction():
    """A dive (2 -> -2 m), first-order, never passing -2 m, then a late 0.12 m dip below it:
    the dip is the first excursion beyond the set point before settling, so it is the
    overshoot; a rise back above the set point is not overshoot (wrong direction)."""
    tau = 1.0
    y = -2.0 + 4.0 * np.exp(-T / tau) - 0.12 * np.exp(-(((T - 25.0) / 0.5) ** 2))
    m = mx.step_metrics(T, y, 0.0, 2.0, -2.0)
    assert m.overshoot_m == pytest.approx(0.12, rel=1e-6)
    assert m.excursion_m == pytest.approx(0.12, rel=1e-6)
    up = -2.0 + 4.0 * np.exp(-T / tau) + 0.12 * np.exp(-(((T - 25.0) / 0.5) ** 2))
    m = mx.step_metrics(T, up, 0.0, 2.0, -2.0)
    assert m.overshoot_m == 0.0 and m.excursion_m == pytest.approx(0.12, rel=1e-6)


def test_an_overdamped_response_has_no_overshoot_and_an_excursion_of_the_band():
    """No crossing of the set point: overshoot 0; the excursion is the band's edge where the
    response enters it (2 % of the step), interpolation aside (one sample's progress)."""
    y = 1.0 - np.exp(-T)
    m = mx.step_metrics(T, y, 0.0, 0.0, 1.0)
    assert m.overshoot_m == 0.0
    assert m.excursion_m == pytest.approx(0.02, abs=1e-4)
    late = y + np.where(T > 35.0, 0.01, 0.0)  # a 1 cm rise past y1 after settling
    assert mx.step_metrics(T, late, 0.0, 0.0, 1.0).overshoot_m == 0.0


def test_3d_settling_and_overshoot_along_a_diagonal_step():
    """A step from (0, 0, 2) to (1, 1, -3): a second-order response along the step gives the
    first peak |D| exp(-pi zeta / sqrt(1 - zeta^2)) on the progress; a lateral x lag that
    decays with tau_x after z has settled gives the 3-D settling tau_x ln(dx / (0.02 |D|))."""
    p0, p1 = np.array([0.0, 0.0, 2.0]), np.array([1.0, 1.0, -3.0])
    d = p1 - p0
    size = float(np.linalg.norm(d))
    zeta, wn = 0.5, 2.0
    pos = p0 + np.outer(_second_order(T, zeta, wn), d)
    out = mx.step_3d(T, pos, 0.0, p0, p1)
    assert out["overshoot_3d_m"] == pytest.approx(
        size * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-5
    )
    tau_x, tau_z = 3.0, 0.1
    pos = p1 - np.outer(np.exp(-T / tau_z), d)
    pos[:, 0] = p1[0] - d[0] * np.exp(-T / tau_x)
    out = mx.step_3d(T, pos, 0.0, p0, p1)
    assert out["settling_3d_s"] == pytest.approx(tau_x * math.log(d[0] / (0.02 * size)), rel=1e-4)
    assert out["overshoot_3d_m"] == 0.0
    with pytest.raises(ValueError, match="p1 != p0"):
        mx.step_3d(T[:3], pos[:3], 0.0, p0, p0)
