"""The three channels of the winch controller (thesis Appendix G): a speed controller and the
lower and upper force controllers. Each owns its state; calc_output is pure and update commits
the same step. A channel that is not in charge tracks the mixed output (K_t), and one that takes
charge starts from it, so the hand-over is bumpless.
"""
from __future__ import annotations

from dataclasses import dataclass

from .tracking_pid import PIDGains, PIDState, TrackingPID, saturate


@dataclass(frozen=True)
class ChannelState:
    """Whether the channel is in charge, and its PID state."""
    active: bool = False
    pid: PIDState = PIDState()


class _Channel:
    def __init__(self, gains: PIDGains, v_ri_max: float, v_ro_max: float, max_acceleration: float,
                 dt: float, active: bool):
        self.pid = TrackingPID(gains, -v_ri_max, v_ro_max, max_acceleration, dt)
        self._initially_active = active
        self.reset()

    def reset(self, v_set: float = 0.0) -> None:
        """Back to the start, continuing from the speed set point v_set."""
        self.state = ChannelState(self._initially_active, self.pid.engaged_state(v_set))

    @property
    def active(self) -> bool:
        return self.state.active

    def calc_output(self, *args, **kwargs) -> float:
        """This step's speed set point (m/s), without changing the state."""
        return self.advance(*args, **kwargs)[0]

    def update(self, *args, **kwargs) -> None:
        """Commit this step (same arguments as calc_output)."""
        self.state = self.advance(*args, **kwargs)[1]

    def _run(self, active: bool, error: float, tracking: float) -> tuple[float, ChannelState]:
        pid = self.state.pid
        if active and not self.state.active:
            pid = self.pid.engaged_state(tracking, error)
        # out of charge the error is ignored: the channel follows the mixed output exactly
        out, pid = self.pid.step(pid, error if active else 0.0, tracking, tracking_on=not active)
        return out, ChannelState(active, pid)


class SpeedController(_Channel):
    """PI on the reel-out speed error; the error is clipped to ±max_error so a large step does
    not saturate the machine."""

    def __init__(self, gains: PIDGains, max_error: float, v_ri_max: float, v_ro_max: float,
                 max_acceleration: float, dt: float):
        self.max_error = max_error
        super().__init__(gains, v_ri_max, v_ro_max, max_acceleration, dt, active=True)

    def advance(self, v_set_in: float, v_act: float, tracking: float,
                 active: bool) -> tuple[float, ChannelState]:
        """Output and next state (pure): v_set_in is the speed wanted, tracking the mixed
        output, active whether the mixer has this channel selected."""
        error = saturate(v_set_in - v_act, -self.max_error, self.max_error)
        return self._run(active, error, tracking)


class _ForceLimit(_Channel):
    """A force controller with the SR flip-flop of Appendix G: set when the force crosses its
    limit, reset only once both the force and the reel-out speed are back on the speed
    controller's side (v_switch), so it cannot chatter at the limit."""

    def __init__(self, gains: PIDGains, v_ri_max: float, v_ro_max: float,
                 max_acceleration: float, dt: float):
        super().__init__(gains, v_ri_max, v_ro_max, max_acceleration, dt, active=False)

    def advance(self, force: float, v_act: float, f_set: float, v_switch: float,
                 tracking: float, enabled: bool = True) -> tuple[float, ChannelState]:
        """Output and next state (pure); not enabled, the channel stays out of charge."""
        active = self.state.active
        if active and (not enabled or self._released(force, v_act, f_set, v_switch)):
            active = False
        if not active and enabled and self._engages(force, f_set):
            active = True
        return self._run(active, force - f_set, tracking)


class LowerForceController(_ForceLimit):
    """PI holding F ≥ f_set: takes charge below f_set (reeling in if it must)."""

    @staticmethod
    def _engages(force, f_set):
        return force < f_set

    @staticmethod
    def _released(force, v_act, f_set, v_switch):
        return v_act >= v_switch and force > f_set


class UpperForceController(_ForceLimit):
    """PID with a filtered derivative holding F ≤ f_set: takes charge at f_set (reeling out)."""

    @staticmethod
    def _engages(force, f_set):
        return force >= f_set

    @staticmethod
    def _released(force, v_act, f_set, v_switch):
        return v_act <= v_switch and force < f_set
