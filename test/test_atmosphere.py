"""Wind profiles and density (docs/model.md §4) at heights with hand-computed values."""
import math

import numpy as np
import pytest

from kite_sim_ros.model.atmosphere import (PROFILES, Z_FLOOR, Environment, air_density,
                                           wind_factor, wind_factor_slope)


def factor(profile, z, **kw):
    return wind_factor(z, *Environment(profile=profile, **kw).profile_parameters())


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_every_profile_gives_the_reference_speed_at_the_reference_height(profile):
    assert factor(profile, 6.0) == pytest.approx(1.0, abs=1e-12)


def test_power_law_one_seventh():
    assert factor("power", 12.0) == pytest.approx(2 ** (1 / 7), rel=1e-12)
    # (100/6)^(1/7) = exp(2.813411 / 7)
    assert factor("power", 100.0) == pytest.approx(1.494686, rel=1e-5)


def test_log_law_with_z0_7cm():
    # ln(100/0.07)/ln(6/0.07) = 7.2644/4.4510
    assert factor("log", 100.0) == pytest.approx(1.632083, rel=1e-5)


def test_fitted_profile_of_kitesim():
    # log part z0 = 0.0002: 13.122363/10.308953 = 1.272913; power part (100/6)^0.08163 = 1.258179
    assert factor("fitted", 100.0) == pytest.approx(1.272913 + (1.272913 - 1.258179), rel=1e-5)


def test_uniform_profile_is_constant():
    assert factor("uniform", 300.0) == 1.0 and factor("uniform", -5.0) == 1.0


@pytest.mark.parametrize("profile", ["power", "log", "fitted"])
def test_profiles_are_finite_continuous_and_calm_at_and_below_the_ground(profile):
    for z in (-100.0, -1.0, 0.0, 1e-12):
        f = factor(profile, z)
        assert math.isfinite(f) and 0.0 <= f < 1e-9
    below, above = factor(profile, Z_FLOOR - 1e-9), factor(profile, Z_FLOOR + 1e-9)
    assert below == pytest.approx(above, abs=1e-6) and above > 0
    heights = np.linspace(0.0, 500.0, 2001)
    speeds = np.array([factor(profile, z) for z in heights])
    assert np.all(np.diff(speeds) > 0), "wind must grow with height"


def test_density_law():
    assert air_density(0.0) == pytest.approx(1.225)
    assert air_density(8550.0) == pytest.approx(1.225 / math.e)
    assert math.isfinite(air_density(-50.0))


def test_explicit_alpha_and_z0_override_the_profile_defaults():
    assert factor("power", 12.0, alpha=0.2) == pytest.approx(2 ** 0.2)
    assert factor("log", 60.0, z0=0.6) == pytest.approx(math.log(100) / math.log(10))


@pytest.mark.parametrize("profile", sorted(PROFILES))
@pytest.mark.parametrize("z", [0.4, 3.0, 60.0, 400.0])
def test_the_shear_is_the_profiles_derivative(profile, z):
    # the analytic Jacobian's dv_w/dz against a central difference with h = 1e-4 z: its
    # truncation, h^2/6 times the third derivative, is h^2 / (3 z^2) = 3e-9 of the slope for
    # the log law (the third derivative 2 / (z^3 ln(z_ref / z0))), less for the power law; its
    # roundoff, 1e-16 f / h, is smaller still; below Z_FLOOR the taper is linear
    parameters = Environment(profile=profile).profile_parameters()
    h = 1e-4 * z
    difference = (wind_factor(z + h, *parameters) - wind_factor(z - h, *parameters)) / (2 * h)
    slope = wind_factor_slope(z, *parameters)
    assert slope == pytest.approx(difference, rel=1e-7, abs=1e-15)
    assert (slope > 0.0) == (profile != "uniform")       # the wind grows with height
