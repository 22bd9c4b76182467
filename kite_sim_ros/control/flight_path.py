"""Flight path control of a tethered rigid wing, in layers (each a plain object: a pure
`calc_output` and an `update` that commits its state):

    target course (guidance)  → course PI  → bank command
    bank command              → bank PD on the roll rate → aileron
    sideslip                  → rudder (β → 0, with a yaw damper)
    angle-of-attack set point → α PI with pitch damping → elevator

Signs (MODEL.md §1): +aileron rolls left, +elevator pitches nose down, +rudder yaws nose left;
a positive bank (right wing towards the ground station) turns the course clockwise, χ̇ > 0."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .kite_state import KiteState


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
class PIGains:
    kp: float = 0.0
    ki: float = 0.0
    limit: float = field(default=math.inf, metadata={"gt": 0.0})          # output
    integral_limit: float = field(default=math.inf, metadata={"gt": 0.0})  # of ki·∫e


class PI:
    """u = kp e + ki ∫e, clamped; the integral is clamped (anti-windup) and frozen while the
    output saturates in the direction of the error. (The loops' damping comes from the body
    rates, in FlightPathController, not from a derivative of the error.)"""

    def __init__(self, gains: PIGains):
        self.gains = gains
        self.integral = 0.0

    def _terms(self, error, dt):
        g = self.gains
        return g.kp * error, clamp(self.integral + g.ki * error * dt, g.integral_limit)

    def calc_output(self, error: float, dt: float) -> float:
        proportional, integral = self._terms(error, dt)
        return clamp(proportional + integral, self.gains.limit)

    def update(self, error: float, dt: float) -> None:
        proportional, integral = self._terms(error, dt)
        if abs(proportional + integral) < self.gains.limit or abs(integral) < abs(self.integral):
            self.integral = integral

    def reset(self) -> None:
        self.integral = 0.0


@dataclass(frozen=True)
class FlightPathGains:
    """Tuned on thesis case 3 (AP2, v_ref 8.9 m/s, reeling out at 3.4 m/s): a bank gain of 3
    halves the course error of a gain of 1 (13 vs 27 deg rms on the straight stretches); a
    course gain above 0.8 saturates the ailerons for longer without tracking better."""
    course: PIGains = PIGains(kp=0.8, ki=0.1, limit=math.radians(50.0),
                                integral_limit=math.radians(20.0))
    bank_kp: float = 3.0               # aileron rad per rad of bank error
    roll_damping: float = 0.15         # aileron rad per rad/s of roll rate
    sideslip_kp: float = 1.0           # rudder rad per rad of sideslip
    yaw_damping: float = 0.1           # rudder rad per rad/s of yaw rate
    alpha: PIGains = PIGains(kp=1.0, ki=1.0, limit=math.radians(30.0),
                               integral_limit=math.radians(30.0))
    pitch_damping: float = 0.2         # elevator rad per rad/s of pitch rate


@dataclass(frozen=True)
class Command:
    aileron: float
    elevator: float
    rudder: float


class FlightPathController:
    """Course and angle-of-attack set points → deflections (rad, before the kite's limits)."""

    def __init__(self, gains: FlightPathGains = FlightPathGains()):
        self.gains = gains
        self.course_pi = PI(gains.course)
        self.alpha_pi = PI(gains.alpha)

    def _errors(self, state: KiteState, course_set: float, alpha_set: float, turn: int):
        error = wrap(course_set - state.course)
        if turn > 0 and error < 0.0:        # a turn forced clockwise (or anticlockwise)
            error += 2.0 * math.pi
        elif turn < 0 and error > 0.0:
            error -= 2.0 * math.pi
        return error, state.angle_of_attack - alpha_set

    def calc_output(self, state: KiteState, course_set: float, alpha_set: float, dt: float,
                    turn: int = 0) -> Command:
        """`turn` = +1 / -1 forces the direction of the turn towards course_set (0: shortest)."""
        g = self.gains
        course_error, alpha_error = self._errors(state, course_set, alpha_set, turn)
        p, q, r = state.body_rates
        bank_set = self.course_pi.calc_output(course_error, dt)
        # +aileron rolls left: a bank short of the set point (to the right) needs -aileron
        aileron = -g.bank_kp * (bank_set - state.bank) + g.roll_damping * p
        # +rudder yaws left: sideslip from the right (β > 0) is turned into by yawing right
        rudder = -g.sideslip_kp * state.sideslip + g.yaw_damping * r
        # +elevator pitches nose down: too much α needs +elevator
        elevator = self.alpha_pi.calc_output(alpha_error, dt) + g.pitch_damping * q
        return Command(aileron, elevator, rudder)

    def update(self, state: KiteState, course_set: float, alpha_set: float, dt: float,
               turn: int = 0) -> None:
        course_error, alpha_error = self._errors(state, course_set, alpha_set, turn)
        self.course_pi.update(course_error, dt)
        self.alpha_pi.update(alpha_error, dt)

    def reset(self) -> None:
        self.course_pi.reset()
        self.alpha_pi.reset()
