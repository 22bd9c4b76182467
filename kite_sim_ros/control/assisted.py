"""Assisted (fly-by-wire) flight: the pilot commands a bank angle and an angle of attack, the
autopilot's inner loops (flight_path.py: bank on the ailerons, sideslip on the rudder, α on the
elevator) move the surfaces. As in a fly-by-wire aircraft the bank is the wings' roll from the
horizon, so that a stick let go levels the wings: the lift then points up, and a kite left alone
climbs to the top of the wind window and waits there instead of spiralling into the ground, as
it does with its surfaces left neutral (its neutral elevator trims it at α ≈ -1.5°, and on a
crosswind path with the wings in the sphere's plane gravity turns it down; docs/model.md §8).

kite_sim runs these loops for controls/attitude (the keyboard's and the stick's assisted mode)
and, with the failsafe `level`, for a pilot who stopped commanding. `calc_output` is pure,
`update` commits, as everywhere in control/."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..model.fields import Checked, setting
from .commands import Inputs
from .flight_path import FlightPathController, FlightPathGains
from .handling import gains_for_kite
from .kite_state import KiteState

# the joints of controls/attitude, in this order
ATTITUDE = ("bank", "angle_of_attack")


@dataclass(frozen=True)
class AttitudeCommand:
    """A bank angle (rad, > 0 right wing down, from the horizon) and an angle of attack (rad)."""
    bank: float = 0.0
    angle_of_attack: float = math.radians(5.0)


@dataclass(frozen=True)
class AssistedSettings(Checked):
    """kite_sim's fly-by-wire: what it takes and how it flies it."""
    level_alpha_deg: float = setting(5.0, "the α of wings level with the stick let go (the "
                                     "failsafe `level`), deg", ge=-5.0, le=15.0)
    max_bank_deg: float = setting(60.0, "|bank| set points are clamped to this, deg", gt=0.0,
                                  le=80.0)
    min_alpha_deg: float = setting(-2.0, "α set points are clamped to [min, max], deg", ge=-10.0)
    max_alpha_deg: float = setting(12.0, "(the AP2 stalls near 14 deg)", le=20.0)
    gains: FlightPathGains = setting(FlightPathGains(), "the inner loops (the autopilot's)")

    def check(self) -> None:
        from ..model.fields import SettingError
        if not self.min_alpha_deg < self.max_alpha_deg:
            raise SettingError("min_alpha_deg", "must be below max_alpha_deg")

    @property
    def level(self) -> AttitudeCommand:
        return AttitudeCommand(0.0, math.radians(self.level_alpha_deg))

    def bounded(self, command: AttitudeCommand) -> tuple[AttitudeCommand, int]:
        """The set points within the limits, and how many were clamped."""
        bank_limit = math.radians(self.max_bank_deg)
        bank = min(max(command.bank, -bank_limit), bank_limit)
        alpha = min(max(command.angle_of_attack, math.radians(self.min_alpha_deg)),
                    math.radians(self.max_alpha_deg))
        clamped = (bank != command.bank) + (alpha != command.angle_of_attack)
        return AttitudeCommand(bank, alpha), int(clamped)


def horizon_bank(attitude: np.ndarray) -> float:
    """The roll of the wings from the horizon (ZYX Euler roll), > 0 right wing down; attitude
    world-from-body (FRD), world z up."""
    return math.atan2(-float(attitude[2, 1]), -float(attitude[2, 2]))


class FlyByWire:
    """Bank and α set points -> deflections, through the autopilot's inner loops."""

    def __init__(self, settings: AssistedSettings = AssistedSettings(), *, kite):
        """`kite`: the kite it flies, as for the Autopilot (control/handling.py; required, None
        on purpose: the gains as they are)."""
        self.settings = replace(settings, gains=gains_for_kite(settings.gains, kite))
        self.loops = FlightPathController(self.settings.gains)

    def advance(self, state: KiteState, command: AttitudeCommand, dt: float):
        """The deflections (no winch set point) and the loops' next state (pure)."""
        return self.loops.advance_bank(state, command.bank, command.angle_of_attack, dt,
                                       bank=horizon_bank(state.attitude))

    def commit(self, next_state) -> None:
        self.loops.commit(next_state)

    def calc_output(self, state: KiteState, command: AttitudeCommand, dt: float) -> Inputs:
        return self.advance(state, command, dt)[0]

    def update(self, state: KiteState, command: AttitudeCommand, dt: float) -> None:
        self.commit(self.advance(state, command, dt)[1])

    def reset(self) -> None:
        self.loops.reset()


@dataclass(frozen=True)
class StickAttitude(Checked):
    """A stick in assisted mode: full roll stick banks max_bank_deg, the pitch stick moves α
    from trim_alpha_deg by up to alpha_span_deg (stick forward, nose down: less α)."""
    max_bank_deg: float = setting(45.0, "bank at full roll stick, deg", gt=0.0, le=80.0)
    trim_alpha_deg: float = setting(5.0, "α with the pitch stick centred, deg", ge=-5.0, le=15.0)
    alpha_span_deg: float = setting(5.0, "α change at full pitch stick, deg", ge=0.0, le=10.0)

    def command(self, roll_stick: float, pitch_stick: float) -> AttitudeCommand:
        """Sticks in [-1, 1] with the signs of the raw mode (docs/model.md §1): roll stick +
        rolls left (a negative bank), pitch stick + pitches the nose down (less α)."""
        bank = 0.0 - roll_stick * math.radians(self.max_bank_deg)     # 0.0 -: no -0.0
        return AttitudeCommand(bank, math.radians(self.trim_alpha_deg
                                                  - pitch_stick * self.alpha_span_deg))
