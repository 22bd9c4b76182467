"""Wind profiles and air density (docs/model.md §4). Scalar, numba-compiled, finite at z <= 0."""
from __future__ import annotations

import math
from dataclasses import dataclass

from .fields import Checked, setting
from .kernel import kernel

RHO_0 = 1.225              # kg/m³ at sea level
DENSITY_SCALE_HEIGHT = 8550.0
Z_FLOOR = 1.0              # m: below this every profile tapers linearly to zero at the ground

PROFILE_UNIFORM, PROFILE_POWER, PROFILE_LOG, PROFILE_FITTED = 0, 1, 2, 3
PROFILES = {"uniform": PROFILE_UNIFORM, "power": PROFILE_POWER, "log": PROFILE_LOG,
            "fitted": PROFILE_FITTED}


@kernel
def air_density(z, rho_0=RHO_0):
    """Air density at height z, rho = rho_0 exp(-z / 8550 m), rho_0 = 1.225 kg/m³ (§5.4)."""
    return rho_0 * math.exp(-z / DENSITY_SCALE_HEIGHT)


@kernel
def power_law_factor(z, z_ref, alpha):
    """Power-law wind factor (z / z_ref)^alpha (§5.4)."""
    return (z / z_ref) ** alpha


@kernel
def log_law_factor(z, z_ref, z0):
    """Logarithmic wind factor ln(z / z0) / ln(z_ref / z0) (§5.4)."""
    return math.log(z / z0) / math.log(z_ref / z0)


@kernel
def fitted_law_factor(z, z_ref, z0, alpha, k):
    """Fitted profile v_log + K (v_log - v_exp), as a factor of v_ref (§5.4)."""
    log1 = log_law_factor(z, z_ref, z0)
    return log1 + k * (log1 - power_law_factor(z, z_ref, alpha))


@kernel
def wind_factor(z, profile, z_ref, z0, alpha, k):
    """v_w(z) / v_ref for a profile id; linear taper to 0 below Z_FLOOR keeps it finite."""
    if profile == PROFILE_UNIFORM:
        return 1.0
    h = max(z, Z_FLOOR)
    if profile == PROFILE_POWER:
        f = power_law_factor(h, z_ref, alpha)
    elif profile == PROFILE_LOG:
        f = log_law_factor(h, z_ref, z0)
    else:
        f = fitted_law_factor(h, z_ref, z0, alpha, k)
    if z < Z_FLOOR:
        f *= max(z, 0.0) / Z_FLOOR
    return f


@kernel
def wind_factor_slope(z, profile, z_ref, z0, alpha, k):
    """d/dz of wind_factor (for the analytic Jacobian): α f / z for the power law,
    1 / (z ln(z_ref / z0)) for the log law, their combination for the fitted profile; below
    Z_FLOOR the taper's f(Z_FLOOR) / Z_FLOOR, 0 under the ground."""
    if profile == PROFILE_UNIFORM or z < 0.0:
        return 0.0
    if z < Z_FLOOR:
        return wind_factor(Z_FLOOR, profile, z_ref, z0, alpha, k) / Z_FLOOR
    log_slope = 1.0 / (z * math.log(z_ref / z0)) if profile != PROFILE_POWER else 0.0
    power_slope = alpha * power_law_factor(z, z_ref, alpha) / z if profile != PROFILE_LOG else 0.0
    if profile == PROFILE_POWER:
        return power_slope
    if profile == PROFILE_LOG:
        return log_slope
    return log_slope + k * (log_slope - power_slope)


# Default parameters per profile (docs/model.md §4): power law 1/7; log law z0 0.07 m; fitted profile
# z0 0.0002 m, alpha 0.08163, K 1 (KiteSim's and KiteModels.jl's defaults).
DEFAULT_ALPHA = {PROFILE_POWER: 1.0 / 7.0, PROFILE_FITTED: 0.08163}
DEFAULT_Z0 = {PROFILE_LOG: 0.07, PROFILE_FITTED: 0.0002}


@dataclass(frozen=True)
class Environment(Checked):
    """Reference wind and the profile law (§5.4); a parameter left none is the profile's own."""
    v_ref: float = setting(6.92, "wind speed at z_ref, m/s, along +x_W", ge=0.0)
    z_ref: float = setting(6.0, "height of v_ref, m", gt=0.0)
    profile: str = setting("fitted", "the wind profile: uniform, power, log or fitted",
                           choices=tuple(PROFILES))
    alpha: float | None = setting(None, "power-law exponent (power: 1/7; fitted: 0.08163)",
                                  gt=0.0, lt=1.0)
    z0: float | None = setting(None, "roughness length, m (log: 0.07; fitted: 0.0002)", gt=0.0)
    k: float = setting(1.0, "the fitted profile's K")
    rho_0: float = setting(RHO_0, "air density at the ground, kg/m³ (0: a vacuum, for tests)",
                           ge=0.0)

    def profile_parameters(self):
        """(profile id, z_ref, z0, alpha, K) as the compiled wind_factor takes them."""
        pid = PROFILES[self.profile]
        alpha = self.alpha if self.alpha is not None else DEFAULT_ALPHA.get(pid, 0.0)
        z0 = self.z0 if self.z0 is not None else DEFAULT_Z0.get(pid, 0.0)
        return pid, self.z_ref, z0, alpha, self.k

    def wind_speed(self, z: float) -> float:
        """The wind speed at height z, m/s (the profile the model flies in)."""
        return self.v_ref * wind_factor(z, *self.profile_parameters())
