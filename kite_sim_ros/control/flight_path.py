"""Flight path control of a tethered rigid wing, in layers (each a plain object: a pure
`calc_output` and an `update` that commits its state):

    target course (guidance)  → course PI  → bank command
    bank command              → bank PD on the roll rate → aileron
    sideslip                  → rudder (β → 0, with a yaw damper)
    angle-of-attack set point → the elevator's trim slope (feed-forward) + α PI with pitch
                                damping → elevator

The yaw and pitch dampers act on the body rates less those of the flight path (path_rate.py),
so that they damp the kite's oscillations without opposing its turns.

Signs (docs/model.md §1): +aileron rolls left, +elevator pitches nose down, +rudder yaws nose left;
a positive bank (right wing towards the ground station) turns the course clockwise, χ̇ > 0."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.fields import Checked, setting
from .commands import Inputs
from .kite_state import KiteState
from .path_rate import PathRate


def wrap(angle: float) -> float:
    """Into (-π, π]."""
    return angle - 2.0 * math.pi * math.floor((angle + math.pi) / (2.0 * math.pi))


def bearing(elevation, azimuth, target_elevation, target_azimuth) -> float:
    """Great-circle course from a point of the wind-window sphere to a target (elevation as
    latitude, azimuth as longitude): 0 up, +π/2 towards +azimuth."""
    d = target_azimuth - azimuth
    return math.atan2(math.sin(d) * math.cos(target_elevation),
                      math.cos(elevation) * math.sin(target_elevation)
                      - math.sin(elevation) * math.cos(target_elevation) * math.cos(d))


def clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


@dataclass(frozen=True)
class PIGains(Checked):
    kp: float = setting(0.0, "proportional gain", ge=0.0)
    ki: float = setting(0.0, "integral gain, per s", ge=0.0)
    limit: float | None = setting(None, "|output| limit (none: no limit)", gt=0.0)
    integral_limit: float | None = setting(None, "|ki ∫e| limit (none: no limit)", gt=0.0)


class PI:
    """u = kp e + ki ∫e, clamped; the integral is clamped (anti-windup) and frozen while the
    output saturates in the direction of the error. (The loops' damping comes from the body
    rates, in FlightPathController, not from a derivative of the error.)"""

    def __init__(self, gains: PIGains):
        self.gains = gains
        self.integral = 0.0

    def advance(self, error: float, dt: float, limit: float | None = None) -> tuple[float, float]:
        """This step's output and the next integral (pure); `limit` tightens the output limit
        for this step (e.g. a pattern's largest bank)."""
        g = self.gains
        own = math.inf if g.limit is None else g.limit
        limit = own if limit is None else min(limit, own)
        integral_limit = math.inf if g.integral_limit is None else g.integral_limit
        proportional = g.kp * error
        integral = clamp(self.integral + g.ki * error * dt, min(integral_limit, limit))
        frozen = not (abs(proportional + integral) < limit or abs(integral) < abs(self.integral))
        return clamp(proportional + integral, limit), self.integral if frozen else integral

    def calc_output(self, error: float, dt: float, limit: float | None = None) -> float:
        return self.advance(error, dt, limit)[0]

    def update(self, error: float, dt: float, limit: float | None = None) -> None:
        self.integral = self.advance(error, dt, limit)[1]

    def reset(self) -> None:
        self.integral = 0.0


@dataclass(frozen=True)
class FlightPathGains(Checked):
    """Tuned on thesis case 3 (AP2, v_ref 8.9 m/s, reeling out at 3.4 m/s): a bank gain of 3
    halves the course error of a gain of 1 (13 vs 27 deg rms on the straight stretches); a
    course gain above 0.8 saturates the ailerons for longer without tracking better. The α loop
    (docs/force_band.md): with the feed-forwards and the path-relative dampers its rms error on
    case 3 fell from 2.6 to 0.6 deg; a larger α integral gain without them oscillated."""
    course: PIGains = setting(PIGains(kp=0.8, ki=0.1, limit=0.873, integral_limit=0.349),
                              "course error (rad) -> bank set point (rad): limits 50 and 20 deg")
    bank_kp: float = setting(3.0, "aileron rad per rad of bank error", ge=0.0)
    roll_damping: float = setting(0.15, "aileron rad per rad/s of roll rate", ge=0.0)
    sideslip_kp: float = setting(1.0, "rudder rad per rad of sideslip", ge=0.0)
    yaw_damping: float = setting(0.1, "rudder rad per rad/s of yaw rate (relative to the "
                                 "path's)", ge=0.0)
    alpha: PIGains = setting(PIGains(kp=1.0, ki=1.0, limit=0.524, integral_limit=0.524),
                             "α error (rad) -> elevator (rad): limits 30 deg")
    pitch_damping: float = setting(0.4, "elevator rad per rad/s of pitch rate (relative to the "
                                   "path's)", ge=0.0)
    # the AP2's trim slope, 2.3-2.9 deg of elevator per deg of α on the straight stretches of
    # the pumping cycles, so that the elevator moves with the set point at once and the PI only
    # trims (it alone took about 3 s to follow a step)
    alpha_feedforward: float = setting(2.5, "elevator rad per rad of α set point (the kite's "
                                       "trim slope)")
    # in a turn the tail meets the air at an angle q l_t / v that pitches the nose down (the
    # aerodynamic damping): the α lagged 1.5-2 deg behind its set point in the reel-in's turns
    path_pitch_feedforward: float = setting(0.15, "elevator rad per rad/s of the path's pitch "
                                            "rate")
    # a kite whose aileron rolls it harder than the tuning kite's at full deflection rolls
    # faster than its yaw follows: the calibrated 2017 AP2 (twice the aileron) sideslipped
    # 44 deg when a turn's bank step saturated it (control/handling.py carries the limit)
    aileron_limit: float | None = setting(None, "|aileron| the bank loop commands at most, rad "
                                          "(none: the kite's own limit)", gt=0.0)
    # the gains above are the thesis AP2's; another kite gets them carried to its own control
    # and stability derivatives (control/handling.py), so that they ask the air for the same
    # moments
    tuned_on: str | None = setting("ap2_thesis", "the kite these gains were tuned on (a name "
                                   "or path): flying another, they are scaled to its handling "
                                   "(control/handling.py); none: used as they are")


class FlightPathController:
    """Course and angle-of-attack set points → deflections (rad, before the kite's limits)."""

    def __init__(self, gains: FlightPathGains = FlightPathGains()):
        self.gains = gains
        self.course_pi = PI(gains.course)
        self.alpha_pi = PI(gains.alpha)
        self.path_rate = PathRate()

    @staticmethod
    def _course_error(state: KiteState, course_set: float, turn: int) -> float:
        error = wrap(course_set - state.course)
        if turn > 0 and error < 0.0:        # a turn forced clockwise (or anticlockwise)
            error += 2.0 * math.pi
        elif turn < 0 and error > 0.0:
            error -= 2.0 * math.pi
        return error

    def advance(self, state: KiteState, course_set: float, alpha_set: float, dt: float,
                turn: int = 0, max_bank: float | None = None) -> tuple[Inputs, tuple]:
        """The deflections (with no winch set point) and the next state of the loops (pure).
        `turn` = +1 / -1 forces the direction of the turn towards course_set (0: shortest);
        `max_bank` (rad) limits the bank below the course loop's own limit."""
        course_error = self._course_error(state, course_set, turn)
        bank_set, course_next = self.course_pi.advance(course_error, dt, max_bank)
        inputs, (alpha_next, path_next) = self._attitude(state, bank_set, alpha_set, dt)
        return inputs, (course_next, alpha_next, path_next)

    def advance_bank(self, state: KiteState, bank_set: float, alpha_set: float, dt: float,
                     bank: float | None = None) -> tuple[Inputs, tuple]:
        """As advance, from a bank set point (rad) instead of a course: the inner loops alone,
        as a fly-by-wire pilot flies them (the course loop's integral is left as it is). `bank`:
        the bank measured against the set point (default state.bank, from the sphere's plane;
        control/assisted.py flies the horizon's)."""
        inputs, (alpha_next, path_next) = self._attitude(state, bank_set, alpha_set, dt, bank)
        return inputs, (self.course_pi.integral, alpha_next, path_next)

    def _attitude(self, state: KiteState, bank_set: float, alpha_set: float, dt: float,
                  bank: float | None = None):
        """Bank and α set points -> deflections, and the α loop's and path rate's next state."""
        g = self.gains
        alpha_error = state.angle_of_attack - alpha_set
        omega, path_next = self.path_rate.advance(state.position, state.velocity, dt)
        path = state.attitude.T @ omega
        p, q, r = state.body_rates - np.array([0.0, path[1], path[2]])    # the turn's own q, r
        alpha_term, alpha_next = self.alpha_pi.advance(alpha_error, dt)
        # +aileron rolls left: a bank short of the set point (to the right) needs -aileron
        bank = state.bank if bank is None else bank
        aileron = -g.bank_kp * (bank_set - bank) + g.roll_damping * p
        if g.aileron_limit is not None:
            aileron = clamp(aileron, g.aileron_limit)
        # +rudder yaws left: sideslip from the right (β > 0) is turned into by yawing right
        rudder = -g.sideslip_kp * state.sideslip + g.yaw_damping * r
        # +elevator pitches nose down: too much α needs +elevator, more α set (or a turn
        # pitching the nose up) -elevator
        elevator = (alpha_term + g.pitch_damping * q
                    - g.alpha_feedforward * alpha_set - g.path_pitch_feedforward * path[1])
        return Inputs(aileron, elevator, rudder, winch_speed=None), (alpha_next, path_next)

    def commit(self, next_state: tuple) -> None:
        """Take the state advance() returned."""
        self.course_pi.integral, self.alpha_pi.integral, path_next = next_state
        self.path_rate.commit(path_next)

    def calc_output(self, *args, **kwargs) -> Inputs:
        """This step's deflections (the arguments of advance), without changing the state."""
        return self.advance(*args, **kwargs)[0]

    def update(self, *args, **kwargs) -> None:
        """Commit this step (the same arguments as calc_output)."""
        self.commit(self.advance(*args, **kwargs)[1])

    def reset(self) -> None:
        self.course_pi.reset()
        self.alpha_pi.reset()
        self.path_rate.reset()
