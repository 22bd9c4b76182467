"""The winch controller of thesis Appendix G ("WinchController3", Fechner 2016; docs/model.md §6):
the reel-out speed set point from a speed controller on the square-root law v = k·sqrt(F), a
lower force controller (F ≥ f_low) and an upper one (F ≤ f_high), cross-faded by a mixer.
A given speed (v_set_in, e.g. a reel-in's) can replace the law as the speed controller's set
point; a set point from outside (v_set_pc, parking) switches the force controllers off.

advance(force, v_act, …) gives this step's record (its v_set, its mode and the blocks' next
state) without changing anything, commit(record) takes it, once per control step dt;
calc_output(…) and update(…) do either with the same arguments, step(…) both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from ..model.fields import Checked, SettingError, setting
from .mixer import Mixer
from .tracking_pid import PIDGains, saturate
from .winch_channels import (ChannelState, LowerForceController, SpeedController,
                             UpperForceController)

# The force controllers let go only once the reel-out speed is back within 5 % of what the
# square-root law gives at their limit (Appendix G's v_sw), a hysteresis against chatter.
UPPER_SWITCH_FACTOR = 0.95
LOWER_SWITCH_FACTOR = 1.05
# a set point this close to -v_ri_max or v_ro_max counts as at the limit (back-calculation lets
# it creep)
LIMIT_FRACTION = 0.99


@dataclass(frozen=True)
class WinchControlParameters(Checked):
    """Limits, law and gains of the winch controller. The defaults are the thesis' (Appendix G)
    but for the mixer's fade and the two force integrals (THESIS_WINCH_CONTROL holds its own);
    speed set points in m/s, forces in N, gains in SI."""
    dt: float = setting(0.02, "control step, s", gt=0.0)
    # the thesis' 3 s let the force rise 1 kN/s past f_high while the upper force controller
    # faded in; WinchControllers.jl uses 0.1-0.25 s
    t_blend: float = setting(0.25, "mixer fade between the controllers, s", gt=0.0)
    t_startup: float = setting(0.25, "no lower force control for this long, s: the tether may "
                               "still be slack (WinchControllers.jl)", ge=0.0)
    # the thesis' reel-outs: 3.4 m/s at ~2.9 kN (case 3), 2.9 m/s at ~2.6 kN (case 4)
    speed_law_gain: float = setting(0.06, "k of v = k sqrt(F), m/s per sqrt(N)", gt=0.0)
    f_low: float = setting(600.0, "lower force limit, N (thesis)", ge=0.0)
    f_high: float = setting(2500.0, "upper force limit = f_ro_max, N (thesis)", gt=0.0)
    v_ro_max: float = setting(8.0, "largest reel-out set point, m/s (WinchControllers.jl's "
                              "v_sat; the thesis gives none)", gt=0.0)
    v_ri_max: float = setting(5.0, "largest reel-in set point, m/s (thesis)", gt=0.0)
    max_acceleration: float = setting(4.0, "set-point rate limit, m/s² (the winch's own, so "
                                      "that anti-windup sees it)", gt=0.0)
    max_speed_error: float = setting(1.0, "the speed controller's error is clipped here, m/s "
                                     "(WinchControllers.jl's v_sat_error)", gt=0.0)
    speed: PIDGains = setting(PIDGains(p=0.125, i=4.0, k_b=4.0, k_t=5.0), "PI on the reel-out "
                              "speed (WinchControllers.jl's)")
    # the thesis' integral 7.5e-3: the reel-in took 40 s to reach 4 m/s; 5e-2 crashed the kite
    lower_force: PIDGains = setting(PIDGains(p=1.44e-4, i=2.25e-2, k_b=1.0, k_t=8.0),
                                    "PI holding F >= f_low, m/s per N and m/s² per N")
    # P: WinchControllers.jl has 2.304e-4 (docs/winch_gain_study.md); the thesis' integral 1e-3
    # left 3 kN for seconds after each turn (1.2e-2: WinchControllers.jl's)
    upper_force: PIDGains = setting(PIDGains(p=2.31e-3, i=1.2e-2, d=0.0, n=15.0, k_b=1.0, k_t=10.0),
                                    "PID with derivative filter holding F <= f_high")

    def check(self) -> None:
        if not self.f_low < self.f_high:
            raise SettingError("f_high", f"must be > f_low ({self.f_low}) (got {self.f_high})")


# The thesis' own winch controller (Appendix G), for reproducing it: a 3 s fade and the thesis'
# force integrals.
THESIS_WINCH_CONTROL = WinchControlParameters(
    t_blend=3.0, lower_force=PIDGains(p=1.44e-4, i=7.5e-3, k_b=1.0, k_t=8.0),
    upper_force=PIDGains(p=2.31e-3, i=1.0e-3, d=0.0, n=15.0, k_b=1.0, k_t=10.0))


class WinchMode(IntEnum):
    """Which channel is selected (the numbering of WinchControllers.jl)."""
    LOWER_FORCE = 0
    SPEED = 1
    UPPER_FORCE = 2


# mixer channel of each mode: the speed controller is channel 0, the one left over
_CHANNEL = {WinchMode.SPEED: 0, WinchMode.LOWER_FORCE: 1, WinchMode.UPPER_FORCE: 2}


@dataclass(frozen=True)
class WinchStep:
    """One control step's output and every block's next state (WinchController.advance)."""
    v_set: float
    mode: WinchMode
    speed: ChannelState
    lower: ChannelState
    upper: ChannelState
    mix: tuple[float, ...]
    speed_input_mix: tuple[float, ...]


class WinchController:
    """v_set from the measured tether force and reel-out speed, or from a speed set point."""

    def __init__(self, params: WinchControlParameters = WinchControlParameters(),
                 dt: float | None = None):
        self.params = p = params
        self.dt = p.dt if dt is None else dt
        limits = (p.v_ri_max, p.v_ro_max, p.max_acceleration, self.dt)
        self.speed = SpeedController(p.speed, p.max_speed_error, *limits)
        self.lower = LowerForceController(p.lower_force, *limits)
        self.upper = UpperForceController(p.upper_force, *limits)
        self.mixer = Mixer(3, p.t_blend, self.dt)
        # the speed controller's input fades from the law to a given speed set point and back
        self.speed_input_mixer = Mixer(2, p.t_blend, self.dt)
        self.reset()

    def reset(self, v_set: float = 0.0) -> None:
        """Back to the start in speed control, continuing from the set point v_set."""
        self.time, self.v_set, self.mode = 0.0, float(v_set), WinchMode.SPEED
        for block in (self.speed, self.lower, self.upper):
            block.reset(self.v_set)
        self.mixer.reset()
        self.speed_input_mixer.reset()

    def speed_law(self, force: float) -> float:
        """The square-root law v = k·sqrt(F) (no reel-in): the speed controller's set point
        unless a speed v_set_in is given."""
        return self.params.speed_law_gain * math.sqrt(max(force, 0.0))

    @property
    def at_reel_in_limit(self) -> bool:
        """Whether the last set point reels in at v_ri_max (within 1 %)."""
        return self.v_set <= -LIMIT_FRACTION * self.params.v_ri_max

    @property
    def at_reel_out_limit(self) -> bool:
        """Whether the last set point reels out at v_ro_max (within 1 %)."""
        return self.v_set >= LIMIT_FRACTION * self.params.v_ro_max

    def weights(self) -> tuple[float, float, float]:
        """The mixer's weights of the speed, lower-force and upper-force channels."""
        return self.mixer.weights()

    def advance(self, force: float, v_act: float, f_low: float | None = None,
                f_high: float | None = None, v_set_pc: float | None = None,
                v_set_in: float | None = None) -> WinchStep:
        """This step's record, without changing the state: its reel-out speed set point
        `v_set` (m/s), its `mode` and every block's next state, for `commit`. f_low and f_high
        override the configured limits (e.g. a reel-in force); a speed set point v_set_pc
        switches the force controllers off and is tracked instead of the law; v_set_in
        replaces the law as the speed controller's set point while the force controllers still
        take charge at their limits (e.g. a reel-in speed)."""
        p = self.params
        f_low = p.f_low if f_low is None else f_low
        f_high = p.f_high if f_high is None else f_high
        target = self.speed_law(force) if v_set_in is None else v_set_in
        manual = v_set_pc is not None
        speed_in = self.speed_input_mixer.calc_output(target, v_set_pc if manual else target)
        tracking = self.v_set
        # the tether may still be slack at the start: no reeling in for f_low then
        lower_enabled = not manual and self.time > p.t_startup
        # the force controllers let go at the law's speed at their limits (Appendix G's v_sw),
        # also with a given speed: in a reel-in the lower one stays in charge once it took it
        v_lower, lower = self.lower.advance(force, v_act, f_low,
                                             LOWER_SWITCH_FACTOR * self.speed_law(f_low),
                                             tracking, lower_enabled)
        v_upper, upper = self.upper.advance(force, v_act, f_high,
                                             UPPER_SWITCH_FACTOR * self.speed_law(f_high),
                                             tracking, not manual)
        mode = (WinchMode.UPPER_FORCE if upper.active else
                WinchMode.LOWER_FORCE if lower.active else WinchMode.SPEED)
        v_speed, speed = self.speed.advance(speed_in, v_act, tracking, mode == WinchMode.SPEED)
        # each channel is rate limited, but a fade between two of them adds the weights' rate
        # times their difference: limit the mix too, so the set point is one the winch follows
        # and the channels track what it is really given
        max_step = p.max_acceleration * self.dt
        v_set = saturate(self.mixer.calc_output(v_speed, v_lower, v_upper),
                         self.v_set - max_step, self.v_set + max_step)
        return WinchStep(v_set=v_set, mode=mode, speed=speed, lower=lower, upper=upper,
                         mix=self.mixer.next_weights(_CHANNEL[mode]),
                         speed_input_mix=self.speed_input_mixer.next_weights(int(manual)))

    def commit(self, s: WinchStep) -> None:
        """Take a step record of advance(): the control step is done."""
        self.speed.state, self.lower.state, self.upper.state = s.speed, s.lower, s.upper
        self.mixer.extra_weights, self.speed_input_mixer.extra_weights = s.mix, s.speed_input_mix
        self.v_set, self.mode = s.v_set, s.mode
        self.time += self.dt

    def calc_output(self, *args, **kwargs) -> float:
        """This step's reel-out speed set point (m/s; the arguments of advance)."""
        return self.advance(*args, **kwargs).v_set

    def update(self, *args, **kwargs) -> None:
        """Commit this control step (same arguments as calc_output)."""
        self.commit(self.advance(*args, **kwargs))

    def step(self, *args, **kwargs) -> float:
        """advance and commit in one call; returns v_set."""
        self.update(*args, **kwargs)
        return self.v_set
