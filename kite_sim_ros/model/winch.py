"""The winch: an asynchronous machine behind a gearbox on a drum (docs/model.md §6; KiteSim's model,
Fechner et al. 2015; parameters of thesis Appendix G). Scalar, numba-compiled.

Tether speed v_ro (reel-out positive) and motor speed ω = (n/r) v_ro; the speed set point gives
the synchronous speed ω_sync = (n/r) v_set, and the slip Δ = ω_sync - ω drives the torque.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fields import Checked, SettingError, setting
from .kernel import kernel

RPM = 2.0 * math.pi / 60.0


@dataclass(frozen=True)
class WinchParameters(Checked):
    """Machine, gearbox, drum and brake (thesis Appendix G, "winch 8000 RW", plus the machine's
    rating, from which the rotor resistance follows), and the drive's handling of set points."""
    gear_ratio: float = setting(6.2, "gearbox ratio n", gt=0.0)
    drum_radius: float = setting(0.1615, "drum radius r, m", gt=0.0)
    inertia: float = setting(0.328, "inertia of motor, gearbox and drum at the motor, kg m²",
                             gt=0.0)
    voltage: float = setting(231.0, "phase voltage u_nom, V", gt=0.0)
    inductivity: float = setting(2.97e-3, "inductivity L, H", gt=0.0)
    synchronous_speed_rpm: float = setting(1500.0, "nominal synchronous speed ω_sn, rpm", gt=0.0)
    rated_speed_rpm: float = setting(1460.0, "rated speed, rpm (below ω_sn: the rated slip)",
                                     gt=0.0)
    rated_torque: float = setting(121.0, "rated torque, N m", gt=0.0)
    breakdown_torque: float = setting(363.0, "breakdown torque, N m (above the rated torque)",
                                      gt=0.0)
    coulomb_friction: float = setting(3.18, "Coulomb friction τ_s, N m", ge=0.0)
    viscous_friction: float = setting(0.799, "viscous friction c_f, N m per m/s", ge=0.0)
    friction_epsilon: float = setting(6.0, "width ε of the smooth sign of the friction, rad/s",
                                      gt=0.0)
    brake_speed: float = setting(0.2, "|v_set| below this applies the brake, m/s", gt=0.0)
    brake_hysteresis: float = setting(0.05, "the brake releases only above brake_speed + this, "
                                      "m/s", ge=0.0)
    brake_rate: float = setting(25.0, "braked deceleration a = -brake_rate v_ro, 1/s", gt=0.0)
    max_acceleration_set: float = setting(4.0, "rate limit of the speed set point, m/s², "
                                          "applied once per step", gt=0.0)
    max_force: float = setting(8000.0, "the winch's largest tether force f_max, N: a force set "
                               "point is clamped to [0, max_force]", gt=0.0)
    # about twice the synchronous speed (3000 rpm: 8.2 m/s of tether); the winch controller's
    # own limits (v_ro_max 8, v_ri_max 5 m/s) lie within
    max_reel_out_speed: float = setting(8.0, "the drive's largest reel-out speed set point, m/s",
                                        gt=0.0)
    max_reel_in_speed: float = setting(8.0, "the drive's largest reel-in speed set point, m/s",
                                       gt=0.0)
    # the drive's force mode (a force set point instead of a speed): a PI on F - F_set giving
    # the speed set point, tuned on thesis case 1 (the AP2 uncontrolled at v_ref 35 m/s): gains
    # 2.5x smaller let the force swing twice as far; larger ones run into the set point's rate limit
    force_kp: float = setting(5.0e-3, "force mode: m/s of speed set point per N of excess force",
                              ge=0.0)
    force_ki: float = setting(2.0e-3, "force mode: m/s² per N of excess force", ge=0.0)

    def check(self) -> None:
        if not self.rated_speed_rpm < self.synchronous_speed_rpm:
            raise SettingError("rated_speed_rpm", f"must be below synchronous_speed_rpm "
                               f"({self.synchronous_speed_rpm}) (got {self.rated_speed_rpm})")
        if not self.breakdown_torque > self.rated_torque:
            raise SettingError("breakdown_torque", f"must be above rated_torque "
                               f"({self.rated_torque}) (got {self.breakdown_torque})")

    def synchronous_speed_nom(self) -> float:
        """ω_sn (rad/s). Appendix G's speed_nom 4.09 m/s is this speed as tether speed, rounded
        (1500 rpm · r/n = 4.0917 m/s); the rotor resistance needs the machine's exact value."""
        return self.synchronous_speed_rpm * RPM

    def rotor_resistance(self) -> float:
        """R2 from the rating: u²(ω_sn - ω_mn)/(2 ω_sn²) (1/τ_n + sqrt(1/τ_n² - 1/τ_b²)) (§5b)."""
        w_sn, w_mn = self.synchronous_speed_nom(), self.rated_speed_rpm * RPM
        tau_n, tau_b = self.rated_torque, self.breakdown_torque
        return (self.voltage**2 * (w_sn - w_mn) / (2.0 * w_sn**2)
                * (1.0 / tau_n + math.sqrt(1.0 / tau_n**2 - 1.0 / tau_b**2)))

    def packed(self) -> np.ndarray:
        """The numbers winch_acceleration takes, in its order."""
        return np.array([self.gear_ratio, self.drum_radius, self.inertia, self.voltage,
                         self.inductivity, self.synchronous_speed_nom(), self.rotor_resistance(),
                         self.coulomb_friction, self.viscous_friction, self.friction_epsilon,
                         self.brake_rate])


@kernel
def smooth_sign(x, eps):
    """Δsign(x) = x / sqrt(x² + ε²), a sign that is smooth through 0 (§5b)."""
    return x / math.sqrt(x * x + eps * eps)


@kernel
def generator_torque(slip, omega_sync, voltage, rotor_resistance, inductivity, omega_sync_nom):
    """Torque of the asynchronous machine, τ_g = u² R2 Δ / (ω_s² (R2² + L² Δ²)), with field
    weakening above the nominal synchronous speed: ω_s = max(ω_sn, |ω_sync|) (§5b)."""
    omega_s = max(omega_sync_nom, abs(omega_sync))
    return (voltage * voltage * rotor_resistance * slip
            / (omega_s * omega_s * (rotor_resistance**2 + (inductivity * slip) ** 2)))


@kernel
def friction_torque(omega, v_ro, coulomb, viscous, eps):
    """Drum and gearbox friction τ_f = τ_s Δsign(ω) + c_f v_ro (§5b)."""
    return coulomb * smooth_sign(omega, eps) + viscous * v_ro


@kernel
def winch_acceleration(v_ro, v_set, tether_force, braking, p):
    """Reel-out acceleration a = (r/n)(τ_g + (r/n) F_t - τ_f) / I, or -25 v_ro with the brake on
    (§5b). `p` is WinchParameters.packed()."""
    n, r, inertia = p[0], p[1], p[2]
    if braking:
        return -p[10] * v_ro
    omega = n / r * v_ro
    omega_sync = n / r * v_set
    tau_g = generator_torque(omega_sync - omega, omega_sync, p[3], p[6], p[4], p[5])
    tau_f = friction_torque(omega, v_ro, p[7], p[8], p[9])
    return r / n * (tau_g + r / n * tether_force - tau_f) / inertia


def brake_engaged(v_set: float, was_braking: bool, params: WinchParameters) -> bool:
    """The brake holds while |v_set| is below brake_speed; it releases only above brake_speed
    plus the hysteresis, so a set point hovering at the threshold does not chatter."""
    limit = params.brake_speed + (params.brake_hysteresis if was_braking else 0.0)
    return abs(v_set) < limit


def rate_limited_set_speed(v_set_wanted: float, v_set_last: float, dt: float,
                           params: WinchParameters) -> float:
    """The speed set point moved towards the wanted one by at most max_acceleration_set · dt."""
    step = params.max_acceleration_set * dt
    return v_set_last + min(max(v_set_wanted - v_set_last, -step), step)


@kernel
def winch_acceleration_derivatives(v_ro, v_set, tether_force, braking, p):
    """∂a/∂v_ro and ∂a/∂F_t of winch_acceleration (§5b): dτ_g/dΔ = u² R2 (R2² - L²Δ²) /
    (ω_s² (R2² + L²Δ²)²), dΔsign/dω = ε² / (ω² + ε²)^(3/2)."""
    n, r, inertia = p[0], p[1], p[2]
    if braking:
        return -p[10], 0.0
    omega = n / r * v_ro
    omega_sync = n / r * v_set
    slip = omega_sync - omega
    voltage, inductivity, omega_s = p[3], p[4], max(p[5], abs(omega_sync))
    resistance, eps = p[6], p[9]
    denominator = resistance**2 + (inductivity * slip) ** 2
    dtau_g_dslip = (voltage * voltage * resistance * (resistance**2 - (inductivity * slip) ** 2)
                    / (omega_s * omega_s * denominator * denominator))
    dtau_f_dv = p[7] * eps * eps / (omega * omega + eps * eps) ** 1.5 * (n / r) + p[8]
    return r / n * (-(n / r) * dtau_g_dslip - dtau_f_dv) / inertia, (r / n) ** 2 / inertia
