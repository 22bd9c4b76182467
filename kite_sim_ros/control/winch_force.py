"""A tether-force set point turned into a reel-out speed set point by a PI, once per step.
More force than wanted reels out faster. The output is a pure function of the state; `update`
commits the integrator (the calc_output / on_timer split of WinchControllers.jl)."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ForcePIGains:
    # tuned on thesis case 1 (AP2 uncontrolled at v_ref 35 m/s): gains 2.5x smaller let the force
    # swing twice as far; larger ones run into the 4 m/s² set-point rate limit
    kp: float = field(default=5.0e-3, metadata={"ge": 0.0})   # m/s per N
    ki: float = field(default=2.0e-3, metadata={"ge": 0.0})   # m/s² per N


class ForceToSpeedPI:
    """v_set = kp (F - F_set) + ki ∫ (F - F_set) dt."""

    def __init__(self, gains: ForcePIGains = ForcePIGains()):
        self.gains = gains
        self.integral = 0.0

    def calc_output(self, force: float, force_set: float, dt: float) -> float:
        """The speed set point for this step, without changing the state."""
        error = force - force_set
        return self.gains.kp * error + self.gains.ki * (self.integral + error * dt)

    def update(self, force: float, force_set: float, dt: float) -> None:
        """Commit the step: integrate the error."""
        self.integral += (force - force_set) * dt

    def reset(self) -> None:
        self.integral = 0.0
