"""Parameter validation and the closed forms of eq. 5 and the rotor blend."""

import math

import numpy as np
import pytest

from huauv_mj.core.errors import ParameterError
from huauv_mj.core.params import ForceTerms, VehicleParams, density, medium_blend


@pytest.mark.parametrize(
    "field, value",
    [
        ("mass", 0.0),
        ("mass", -1.5),
        ("volume", 0.0),
        ("r_c", -0.1),
        ("inertia", (0.01, 0.0, 0.01)),
        ("inertia", (0.01, -0.01, 0.01)),
        ("mass", math.nan),
        ("drag_linear", (0.01, math.nan, 0.02)),
        ("rho_water", math.inf),
        ("cob_offset", math.nan),
    ],
)
def test_bad_values_fail_at_construction_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        VehicleParams(**{field: value})


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)


def test_unknown_force_term_is_named():
    with pytest.raises(ParameterError, match="bouyancy"):
        ForceTerms().without("bouyancy")


def test_table1_derived_numbers():
    p = VehicleParams()
    assert p.thrust_max_air == pytest.approx(7.825)
    assert p.thrust_max_water == pytest.approx(6.375)
    assert p.half_arm == pytest.approx(0.27 / math.sqrt(2))
    # docs/paper-reading.md: the vehicle is negatively buoyant; hover needs 14.7 N in air, 1.54 N
    # in water
    assert p.rho_water * p.volume < p.mass
    assert p.hover_thrust(5.0) == pytest.approx(14.6987, abs=1e-3)
    assert p.hover_thrust(-5.0) == pytest.approx(1.5431, abs=1e-3)


def test_density_limits_and_band():
    p = VehicleParams()
    assert p.density(p.r_c) == pytest.approx(p.rho_air)
    assert p.density(-p.r_c) == pytest.approx(p.rho_water)
    assert p.density(0.0) == pytest.approx((p.rho_air + p.rho_water) / 2)
    assert p.density(3.0) == p.rho_air
    assert p.density(-3.0) == p.rho_water


def test_density_is_continuous_and_monotone_across_the_band():
    z = np.linspace(-0.3, 0.3, 60001)
    rho = np.array([density(v, 1.24, 1000.0, 0.1) for v in z])
    assert np.all(np.diff(rho) <= 0.0)  # decreasing with altitude
    slope = (1000.0 - 1.24) / 0.2
    assert np.max(np.abs(np.diff(rho))) <= slope * (z[1] - z[0]) * (1 + 1e-9)


def test_medium_blend_is_smooth_and_bounded():
    h = np.linspace(-0.2, 0.2, 40001)
    b = np.array([medium_blend(v, 0.05) for v in h])
    assert b[0] == 0.0 and b[-1] == 1.0
    assert np.all(np.diff(b) >= 0.0)
    # C1: the slope is continuous and at most 1.5 / (2 w) (the smoothstep's peak)
    slope = np.diff(b) / np.diff(h)
    assert slope.max() <= 1.5 / 0.1 * (1 + 1e-6)
    assert np.max(np.abs(np.diff(slope))) < 1e-2
