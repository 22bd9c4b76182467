"""The angle-of-attack set point of a phase: the phase's α, shifted by the tether force
(force_alpha.py), and with `lift_hold` grown or shrunk so that the lift along the tether stays
as the turn's bank and the airspeed change; within the phase's α limits.

Why the lift hold: in reel-in the tether force is the small difference between the lift and
the weight's pull along the tether (about 580 N of lift less 280 N of weight at 60° elevation
for 300 N), so the 10 % the force may lose are 5 % of the lift. A turn banked 30° tilts 13 %
of the lift off the tether, and turning up the kite loses a third of its airspeed, half its
lift: the force limiter's feedback alone comes too late. With C_L ∝ α − α_0, the set point
α_0 + (α − α_0) · (v̄/v)² / cos φ keeps the lift's component along the tether where the slow
airspeed v̄ (filtered over `airspeed_time`) had it; the winch still sets the mean through v̄.

A new phase never starts with less α than the last had: the force limiter's integral takes up
the difference and winds it off as the new limits allow, rather than a step down in α that the
tether force would follow at once (the change from the transition to the reel-in dropped the
force to 175 N). A step up is what the start of the reel-out wants, unless the phase limits
how fast α rises (`alpha_rise_deg_s`): the calibrated AP2, depowered to −5° in its reel-in,
met the reel-out's step high in the window and banked, pulled up to 14° of α within two
seconds, and lost half its airspeed and then its tether's tension. `calc_output` is pure,
`update` commits the step. The phase settings `p` are the autopilot's PhaseSettings (alpha_deg,
alpha_min_deg, alpha_max_deg, force_alpha, lift_hold).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.fields import Checked, setting
from .force_alpha import ForceAlphaLimiter
from .tracking_pid import low_pass, saturate

MIN_BANK_COSINE = 0.5      # the bank's part stops growing at 60 deg of bank (twice the lift)


@dataclass(frozen=True)
class LiftHoldSettings(Checked):
    enabled: bool = setting(False, "α follows the bank and the airspeed to hold the lift")
    airspeed_time: float = setting(5.0, "time constant of the slow airspeed v̄, s", gt=0.0)
    max_gain: float = setting(2.5, "largest gain on α - α_0", ge=1.0)


class AlphaSetPoint:
    def __init__(self, zero_lift_alpha_deg: float):
        self.zero_lift_alpha_deg = zero_lift_alpha_deg
        self.limiter = ForceAlphaLimiter()
        self.slow_airspeed: float | None = None      # v̄, m/s (None: not holding the lift)
        self.alpha_deg: float | None = None          # the last step's force-shifted α

    def advance(self, p, force, airspeed, bank, f_low, f_high, dt, new_phase=False,
                floor_deg=None, lowered_deg=0.0):
        """This step's α set point (rad) and the next state (pure); `new_phase`: the first
        step of another phase; `floor_deg`: the least α the set point may be (the lift a turn
        needs, control/turn_lift.py; it yields only to alpha_max_deg); `lowered_deg`: the
        phase's alpha_deg lowered by this, to alpha_min_deg at most (the depower,
        control/depower.py)."""
        alpha_set = max(p.alpha_deg - lowered_deg, p.alpha_min_deg)
        span = p.alpha_min_deg - alpha_set, p.alpha_max_deg - alpha_set
        held_speed = airspeed if new_phase or self.slow_airspeed is None else self.slow_airspeed
        gain = self._lift_gain(p, held_speed, airspeed, bank)
        a0 = self.zero_lift_alpha_deg
        floor = -math.inf if floor_deg is None else a0 + (floor_deg - a0) / gain   # before the hold
        # the force limiter winds no further down than the floor lets α go
        span = (min(max(span[0], floor - alpha_set), span[1]), span[1])
        limiter = self.limiter
        if new_phase and self.alpha_deg is not None:      # no less α than the last phase's
            wanted = saturate(self.alpha_deg - alpha_set, 0.0, max(span[1], 0.0))
            limiter = ForceAlphaLimiter(wanted - limiter.proportional(p.force_alpha, force, f_low,
                                                                      f_high))
        shift, integral = limiter.advance(p.force_alpha, force, f_low, f_high, dt, span)
        alpha = alpha_set + shift
        if p.alpha_rise_deg_s is not None and self.alpha_deg is not None:
            alpha = min(alpha, self.alpha_deg + p.alpha_rise_deg_s * dt)
        alpha = max(alpha, floor)
        held, slow = alpha, None
        if p.lift_hold.enabled:
            held = a0 + (alpha - a0) * gain
            slow = low_pass(held_speed, airspeed, dt, p.lift_hold.airspeed_time)
        return math.radians(saturate(held, p.alpha_min_deg, p.alpha_max_deg)), (integral, slow, alpha)

    @staticmethod
    def _lift_gain(p, held_speed, airspeed, bank) -> float:
        """The lift hold's gain on α − α_0 (1 without the hold)."""
        if not p.lift_hold.enabled:
            return 1.0
        gain = (held_speed / max(airspeed, 1.0)) ** 2 / max(math.cos(bank), MIN_BANK_COSINE)
        return min(gain, p.lift_hold.max_gain)

    def commit(self, next_state: tuple) -> None:
        integral, self.slow_airspeed, self.alpha_deg = next_state
        self.limiter = ForceAlphaLimiter(integral)

    def calc_output(self, *args, **kwargs) -> float:
        """This step's α set point (rad; the arguments of advance)."""
        return self.advance(*args, **kwargs)[0]

    def update(self, *args, **kwargs) -> None:
        """Commit this step (same arguments as calc_output)."""
        self.commit(self.advance(*args, **kwargs)[1])
