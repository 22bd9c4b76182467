"""Figures of eight on the wind-window sphere: fly towards an attractor point at one side, turn
upwards at the end of the stretch (as the thesis' pilot did: the lift tilted towards the zenith
keeps the kite from sinking in the turn), fly towards the other side, turn up again.
`advance` gives the course set point, the forced turn direction and the next phase (pure);
`commit` takes them (`calc_output` and `update` do either)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.fields import Checked, setting
from .flight_path import bearing, wrap
from .kite_state import KiteState

PHASES = ("to_left", "turn_at_left", "to_right", "turn_at_right")
# a pattern at a height, on a tether too short for it, at 60 deg at most
MAX_HEIGHT_SINE = math.sin(math.radians(60.0))


@dataclass(frozen=True)
class FigureEightSettings(Checked):
    elevation_deg: float = setting(27.0, "elevation of the attractor points, deg", gt=0.0, lt=90.0)
    # FC114 flew its reel-out at 150-219 m, from 33 deg at 330 m down to 18 deg at 488 m: at a
    # height, so that the return glides back along it (control/glide_back.py)
    height_m: float | None = setting(None, "the attractors at this height instead: at the "
                                     "elevation asin(height / distance), m (none: at "
                                     "elevation_deg)", gt=0.0)
    azimuth_deg: float = setting(30.0, "the attractors at ± this azimuth, deg", gt=0.0, lt=90.0)
    turn_azimuth_deg: float = setting(25.0, "turn at ± this azimuth, deg", gt=0.0, lt=90.0)
    turn_done_deg: float = setting(45.0, "a turn ends when the course is within this of the "
                                   "next attractor's bearing, deg", gt=0.0, le=180.0)
    # wider turns lose less of the lift along the tether and need less pitch rate, which a slow
    # kite's elevator may lack
    max_bank_deg: float | None = setting(None, "the pattern's largest bank, deg (none: the "
                                         "course loop's limit)", gt=0.0, lt=90.0)
    # a kite coming from high in the window descends into the pattern instead of diving into
    # it, which turned 20 deg of height into speed and the tether force past f_high within 2 s
    max_descent_deg: float | None = setting(None, "the attractors at most this far below the "
                                            "kite, deg (none: where the pattern has them)",
                                            gt=0.0, lt=90.0)
    turns: str = setting("up", "the turns at the ends go up (up-loops: the legs descend "
                         "through the centre) or down (down-loops)", choices=("up", "down"))


@dataclass(frozen=True)
class Guidance:
    course: float        # rad
    turn: int            # +1 clockwise (χ growing), -1 anticlockwise, 0 the shortest way
    phase: str
    max_bank: float | None = None     # rad; None: the course loop's limit


class FigureEightPlanner:
    def __init__(self, settings: FigureEightSettings = FigureEightSettings(), phase: str = "to_left"):
        self.settings = settings
        self.phase = phase
        self.figures = 0.0            # completed half figures / 2

    def _target(self, side: int, state: KiteState) -> tuple[float, float]:
        s = self.settings
        elevation = math.radians(s.elevation_deg)
        if s.height_m is not None:
            distance = float(np.linalg.norm(state.position))
            elevation = math.asin(min(s.height_m / distance, MAX_HEIGHT_SINE))
        if s.max_descent_deg is not None:
            elevation = max(elevation, state.elevation - math.radians(s.max_descent_deg))
        return elevation, side * math.radians(s.azimuth_deg)

    def _next_phase(self, state: KiteState) -> str:
        s = self.settings
        az, turn_az = state.azimuth, math.radians(s.turn_azimuth_deg)
        if self.phase == "to_left" and az > turn_az:
            return "turn_at_left"
        if self.phase == "to_right" and az < -turn_az:
            return "turn_at_right"
        if self.phase in ("turn_at_left", "turn_at_right"):
            side = -1 if self.phase == "turn_at_left" else 1
            course = bearing(state.elevation, az, *self._target(side, state))
            if abs(wrap(course - state.course)) < math.radians(s.turn_done_deg):
                return "to_right" if side < 0 else "to_left"
        return self.phase

    def advance(self, state: KiteState) -> tuple[Guidance, tuple[str, float]]:
        """This step's guidance and the next (phase, figures) (pure)."""
        phase = self._next_phase(state)
        side = 1 if phase in ("to_left", "turn_at_right") else -1
        course = bearing(state.elevation, state.azimuth, *self._target(side, state))
        # at the left end (flying towards +azimuth, χ ≈ +π/2) turning up means χ falls through 0
        turn = {"turn_at_left": -1, "turn_at_right": 1}.get(phase, 0)
        if self.settings.turns == "down":      # through π, towards the ground
            turn = -turn
        max_bank = None if self.settings.max_bank_deg is None else math.radians(self.settings.max_bank_deg)
        figures = self.figures
        if phase != self.phase and phase in ("to_left", "to_right"):
            figures += 0.5
        return Guidance(course, turn, phase, max_bank), (phase, figures)

    def commit(self, next_state: tuple[str, float]) -> None:
        self.phase, self.figures = next_state

    def calc_output(self, state: KiteState) -> Guidance:
        return self.advance(state)[0]

    def update(self, state: KiteState) -> None:
        self.commit(self.advance(state)[1])
