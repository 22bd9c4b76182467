"""One step's command, whoever gives it: the deflections of the three control surfaces and the
winch's set point. A scenario's schedule, the teleop, the keyboard, the autopilot and kite_sim's
command topics all produce an `Inputs`; the Simulator takes it.

Signs (docs/model.md §1): + aileron rolls left (right-wing trailing edge down), + elevator
pitches the nose down (trailing edge down), + rudder yaws the nose left (trailing edge left).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

# the joints of controls/surfaces and surfaces/state, in this order everywhere
SURFACES = ("aileron", "elevator", "rudder")
# the kite definition's surface that carries each control surface
CARRIERS = {"aileron": "wing", "elevator": "ht", "rudder": "vt"}


@dataclass(frozen=True)
class Inputs:
    """Deflections (rad) and a winch set point: a reel-out speed (m/s; |v| below the brake speed
    holds the drum) or a tether force (N). Neither (both None) is a command that leaves the winch
    to someone else (a teleop whose winch controller publishes apart); the Simulator needs one."""
    aileron: float = 0.0
    elevator: float = 0.0
    rudder: float = 0.0
    winch_speed: float | None = 0.0
    winch_force: float | None = None

    @property
    def deflections(self) -> tuple[float, float, float]:
        """(aileron, elevator, rudder) in rad, the order of SURFACES."""
        return self.aileron, self.elevator, self.rudder

    @property
    def sets_winch(self) -> bool:
        return self.winch_speed is not None or self.winch_force is not None

    def validate(self) -> None:
        """ValueError unless the deflections are finite and exactly one winch set point is."""
        for name in SURFACES:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"Inputs.{name} must be a finite number (got {value!r})")
        speed, force = self.winch_speed, self.winch_force
        if (speed is None) == (force is None):
            raise ValueError("Inputs: give exactly one of winch_speed and winch_force")
        value = speed if speed is not None else force
        if not math.isfinite(value):
            raise ValueError(f"Inputs: the winch set point must be finite (got {value!r})")


@dataclass(frozen=True)
class CommandLimits:
    """What the kite and the winch can do: |deflection| limits (rad, SURFACES' order), the
    drive's speed range (a set point reels out at most reel_out m/s, in at most reel_in) and its
    force range [0, max_force] (N)."""
    deflection: tuple[float, float, float]
    reel_out: float
    reel_in: float
    max_force: float

    @staticmethod
    def of(kite, winch) -> "CommandLimits":
        return CommandLimits(tuple(float(x) for x in deflection_limits(kite)),
                             winch.max_reel_out_speed, winch.max_reel_in_speed, winch.max_force)


def _clip(value: float, low: float, high: float) -> float:
    return min(max(value, low), high)


def bounded(inputs: Inputs, limits: CommandLimits) -> tuple[Inputs, int]:
    """The command clamped to what the kite and the winch can do, and how many of its values
    were clamped. (A reel-in set point beyond the drive's range would collapse the machine's
    torque: field weakening lowers it as the square of the speed, and the tether would pay out.)"""
    # (written out: this runs for every kite at every step, and generators over the three
    # surfaces cost more than the rest of the step's Python)
    a, e, r = inputs.aileron, inputs.elevator, inputs.rudder
    limit_a, limit_e, limit_r = limits.deflection
    aileron, elevator, rudder = (_clip(a, -limit_a, limit_a), _clip(e, -limit_e, limit_e),
                                 _clip(r, -limit_r, limit_r))
    speed, force = inputs.winch_speed, inputs.winch_force
    if speed is not None:
        speed = _clip(speed, -limits.reel_in, limits.reel_out)
    if force is not None:
        force = _clip(force, 0.0, limits.max_force)
    clamped = ((aileron != a) + (elevator != e) + (rudder != r)
               + (speed != inputs.winch_speed) + (force != inputs.winch_force))
    if not clamped:
        return inputs, 0
    return replace(inputs, aileron=aileron, elevator=elevator, rudder=rudder,
                   winch_speed=speed, winch_force=force), int(clamped)


def control_surfaces(kite) -> tuple:
    """The kite definition's ControlSurface of each of SURFACES."""
    return tuple(getattr(kite, CARRIERS[name]).control for name in SURFACES)


def deflection_limits(kite) -> np.ndarray:
    """|deflection| limits (rad) of the aileron, elevator and rudder of a kite definition."""
    return np.radians([c.max_deflection_deg for c in control_surfaces(kite)])
