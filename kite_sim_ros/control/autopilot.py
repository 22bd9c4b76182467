"""The autopilot: figures of eight in the power zone while reeling out, and (with a cycle) the
pumping cycle: POWER → TRANSITION (out of the power zone, up) → REEL_IN (depowered, high, the
winch pulling in at low force) → POWER again; PARK is a holding pattern high in the window with
the drum held, where the supervisor (control/cut_out.py) sends it outside the wind the cycle
flies in. Layers: this state machine picks the pattern, the angle of attack and the winch
set point; FigureEightPlanner the course; FlightPathController the deflections.
`advance` computes a step once into a frozen record (the command and every block's next state),
`commit` takes it; `step` does both, `calc_output` and `update` either."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..model.fields import Checked, SettingError, setting
from .alpha_set_point import AlphaSetPoint, LiftHoldSettings
from .assisted import horizon_bank
from .commands import Inputs
from .cut_out import CutOutSettings, CutOutState, judging, next_cut_out
from .depower import DepowerSettings, next_depower
from .figure_eight import FigureEightPlanner, FigureEightSettings, Guidance
from .flight_path import FlightPathController, FlightPathGains
from .force_alpha import ForceAlphaGains
from .glide_back import (GlideBackSettings, glide_alpha_deg, glide_bank, speed_across_tether,
                         turn_out_bank)
from .handling import gains_for_kite
from .kite_state import KiteState
from .turn_lift import kite_lift, turn_lift_floor_deg
from .winch_controller import WinchControlParameters, WinchController, WinchMode, WinchStep

PHASES = ("park", "power", "transition", "reel_in")


WINCH_MODES = ("controller", "speed", "force")
FORCE_MODES = (WinchMode.LOWER_FORCE.name.lower(), WinchMode.UPPER_FORCE.name.lower())


@dataclass(frozen=True)
class WinchSetPoint(Checked):
    """How the winch is commanded in a phase: `controller`, the winch controller of
    docs/model.md §6 (v = k sqrt(F), or v_set_in, between f_low and f_high; none: its configured
    limits); `speed`, a fixed reel-out speed (0 holds the drum); `force`, a tether force set
    point for the simulator's force mode."""
    mode: str = setting("controller", "controller, speed or force", choices=WINCH_MODES)
    speed: float = setting(0.0, "speed mode: the reel-out speed set point, m/s")
    force: float = setting(600.0, "force mode: the tether force set point, N", ge=0.0)
    f_low: float | None = setting(None, "controller: its lower force limit, N (none: the winch "
                                  "controller's f_low)", ge=0.0)
    f_high: float | None = setting(None, "controller: its upper force limit, N (none: the winch "
                                   "controller's f_high)", gt=0.0)
    v_set_in: float | None = setting(None, "controller: the speed controller's set point instead "
                                     "of the law, m/s (< 0 reels in); the force controllers still "
                                     "take charge at f_low and f_high")
    # in an up-loop's turn the kite climbs on its own kinetic energy, and the drum takes T v of
    # it on top (1.4 kN at 6 m/s: 8 kW, beside the climb's 5 kW); slowed there, the drum leaves
    # the kite the energy to keep its tension (docs/power_curve.md, The drum in the turns)
    turn_law_factor: float | None = setting(None, "controller: in the pattern's turns the "
                                            "speed law's set point times this (none: 1)",
                                            ge=0.0, le=1.0)


@dataclass(frozen=True)
class PhaseSettings(Checked):
    """A phase's pattern, angle of attack and winch. The angle of attack gives way to the
    tether force (`force_alpha`, control/force_alpha.py: a kite depowers faster than a winch can
    reel), and with `lift_hold` follows the bank and the airspeed so that the lift along the
    tether stays (control/alpha_set_point.py), within [alpha_min_deg, alpha_max_deg]."""
    pattern: FigureEightSettings = setting(FigureEightSettings(), "the figure-of-eight pattern")
    alpha_deg: float = setting(5.0, "angle of attack set point, deg", ge=-10.0, le=15.0)
    winch: WinchSetPoint = setting(WinchSetPoint(), "how the winch is commanded")
    force_alpha: ForceAlphaGains = setting(ForceAlphaGains(), "α gives way to the tether force")
    lift_hold: LiftHoldSettings = setting(LiftHoldSettings(), "α holds the lift along the tether "
                                          "through bank and airspeed")
    alpha_min_deg: float = setting(-3.0, "the α set point's lower limit, deg", ge=-10.0, le=15.0)
    alpha_max_deg: float = setting(9.0, "the α set point's upper limit, deg", ge=-10.0, le=15.0)
    alpha_rise_deg_s: float | None = setting(None, "the α set point rises at most this fast, "
                                             "deg/s (none: it steps)", gt=0.0)
    depower: DepowerSettings = setting(DepowerSettings(), "α moves down while the winch reels "
                                       "out at its limit and the force is above f_high "
                                       "(control/depower.py)")
    turn_lift_margin: float | None = setting(None, "α keeps this times the lift that turns "
                                             "the kite up at the pattern's largest bank against "
                                             "its weight (control/turn_lift.py; none: no floor)",
                                             ge=1.0)
    glide_back: GlideBackSettings = setting(GlideBackSettings(), "instead of the pattern, glide "
                                            "back towards the station at a height "
                                            "(control/glide_back.py)")

    def check(self) -> None:
        if not self.alpha_min_deg <= self.alpha_deg <= self.alpha_max_deg:
            raise SettingError("alpha_deg", f"must be within [alpha_min_deg, alpha_max_deg] = "
                               f"[{self.alpha_min_deg}, {self.alpha_max_deg}] (got {self.alpha_deg})")


@dataclass(frozen=True)
class CycleSettings(Checked):
    """Pumping between two tether lengths; disabled: reel out for ever (thesis cases 3, 4)."""
    enabled: bool = setting(False, "pump between min_length and max_length")
    max_length: float = setting(490.0, "power -> transition at this tether length, m", gt=0.0)
    min_length: float = setting(330.0, "reel_in -> power at this tether length, m", gt=0.0)
    reel_in_elevation_deg: float = setting(40.0, "transition -> reel_in once this high, deg",
                                           gt=0.0, lt=90.0)
    reel_in_force: float | None = setting(None, "transition -> reel_in once the tether force is "
                                          "below this instead, N (a return that glides back "
                                          "does not climb; none: by reel_in_elevation_deg)",
                                          gt=0.0)

    def check(self) -> None:
        if self.enabled and not self.min_length < self.max_length:
            raise SettingError("max_length", f"must be > min_length ({self.min_length}) "
                               f"(got {self.max_length})")


# α gives way above f_high, with the upper force controller of the winch (which alone took
# seconds). (It also grew below 0.95 f_low, for the dips after a turn: on FC114's faster speed
# law, at v_ref 5.5 it pulled the slow kite from 9 to 13 deg in a turn's dip, which stalled it
# and crashed; without the floor the cycles there fly, and at v_ref 9.3 make 4.38 kW against
# 4.40; cases 3 and 4 change by 0.01 % and 0.5 %. pumping_cycles_thesis keeps it.)
POWER_FORCE_ALPHA = ForceAlphaGains(kp=3.0, ki=10.0, ceiling=1.0)


@dataclass(frozen=True)
class AutopilotSettings(Checked):
    """The autopilot: its flight path controller, a pattern, α and winch per phase, the cycle
    and the winch controller it runs. Scenarios override single keys under `autopilot:`."""
    start: str = setting("power", "the phase it starts in: park, power, transition or reel_in",
                         choices=PHASES)
    gains: FlightPathGains = setting(FlightPathGains(), "the flight path controller (tuned on "
                                     "thesis case 3)")
    # figures of eight around 27 deg elevation, +-30 deg azimuth; from the reel-in high in the
    # window the kite descends (the attractors at most 10 deg below it) instead of diving 30 deg
    # into the pattern; turns at 40 deg of bank at most. α rises at 3 deg/s at most: from the
    # reel-in's -5 deg the reel-out's step pulled the calibrated AP2, banked high in the window,
    # up to 14 deg of α within two seconds; it lost half its airspeed, then its tether's
    # tension, and stalled (docs/validation.md, The pumping cycle against FC114)
    power: PhaseSettings = setting(PhaseSettings(
        FigureEightSettings(max_bank_deg=40.0, max_descent_deg=10.0), force_alpha=POWER_FORCE_ALPHA,
        alpha_rise_deg_s=3.0, depower=DepowerSettings(enabled=True)),
        "reel-out: figures of eight in the power zone, the winch controller on v = k sqrt(F)")
    # the return glides back towards the station at the pattern's height (control/glide_back.py;
    # docs/validation.md, The return): the transition turns the kite towards it while the
    # drum reverses, and ends once the tether force is below the cycle's reel_in_force. The
    # winch on its speed controller alone (f_low 0): the glide's tension, 30-160 N, is the
    # kite's drag, and the lower force controller, tuned for kN, held 20-45 N by reeling in at
    # 1-5 m/s where 8 m/s cost no more. (The pattern is the one of a return that climbs: the
    # figure of eight high in the window of the thesis' kite, pumping_cycles_thesis.yaml.)
    transition: PhaseSettings = setting(PhaseSettings(
        FigureEightSettings(elevation_deg=50.0, azimuth_deg=25.0, turn_azimuth_deg=20.0),
        alpha_deg=3.0, alpha_min_deg=-6.0, winch=WinchSetPoint(f_low=0.0, v_set_in=-8.0),
        force_alpha=POWER_FORCE_ALPHA, glide_back=GlideBackSettings(enabled=True)),
        "out of the power zone: towards the station (a glide back) or up towards the reel-in "
        "pattern")
    # The glide back (shipped): 8 m/s of reel-in at 30-160 N; the turn out into the next
    # reel-out begins 30 m of tether before min_length, the drum slowing to 3 m/s of reel-in
    # (FC114's log begins at 2.2 m/s of reel-in, 700 N, 32 m/s of airspeed: its turn out),
    # and ends the reel-in once the kite flies across the tether at 25 m/s. At v_ref 9.3 the
    # drum's speed there trades the reel-out's start against its overshoot: at the glide's
    # 8 m/s the start pulled 3.7 kN (f_high + 10 %: 2.75), at 4 m/s 3.2 kN (2.2 s per cycle
    # outside the band), at 3 m/s 2.7 kN (1.0 s) for 1 % less power; held, the cycle made 8 %
    # less than at 3 m/s. Turned out at min_length the reel-out pulled 10 % less than the flight's
    # (docs/validation.md, The return the AP2 flew).
    # The figure of eight (glide_back off), as the thesis' kite flew it:
    # depowered, high in the window: wide turns at 35 deg of bank at most (a 45 deg bank tilted
    # a third of the lift off the tether, and the pitch rate of a tight turn took more elevator
    # than the slow kite has; at 25 deg the lift's sideways part no longer always beat the
    # weight's: the kite sank away). The winch at a third of the thesis' f_low (on the thesis
    # kite, at 600 N the reel-in cost 20 % of the reel-out energy, at 300 N 13 %; the calibrated
    # kite at 200 N and -5 deg: 9 %, FC114's 8 %); while the force is still above it the speed
    # controller reverses the drum towards 6 m/s of reel-in (docs/force_band.md, third round;
    # at 3 m/s the calibrated kite's return took twice FC114's 23 s). α down to -5 deg (at the
    # thesis kite's -3 the calibrated kite, with more lift at the same α, held 400-1100 N).
    # α holds the force just under f_low both ways (on the thesis kite at 0.97 f_low, 21 N
    # above the band's bottom; at 0.95 every reel-in turn's dip left it), so the lower force
    # controller reels in as fast as it may while the lift keeps the tether from slackening in
    # the turns; with the winch at its limit, at f_low itself (limit_floor): the margin would
    # only ask for a faster reel-in. α follows the bank and the airspeed (over 5 s): the lift hold.
    reel_in: PhaseSettings = setting(PhaseSettings(
        FigureEightSettings(elevation_deg=60.0, azimuth_deg=30.0, turn_azimuth_deg=20.0,
                            max_bank_deg=35.0),
        alpha_deg=0.0, alpha_min_deg=-6.0, winch=WinchSetPoint(f_low=0.0, v_set_in=-8.0),
        lift_hold=LiftHoldSettings(enabled=True), turn_lift_margin=1.3,
        force_alpha=ForceAlphaGains(kp=5.0, ki=20.0, floor=0.97, hold_floor=True, max_error=0.3,
                                    limit_floor=1.0),
        glide_back=GlideBackSettings(enabled=True, turn_out_length=30.0,
                                     turn_out_reel_speed=-3.0, turn_out_speed=25.0)),
        "the glide back towards the station at the pattern's height, the winch reeling in "
        "(or, glide_back off, figures of eight high in the window)")
    park: PhaseSettings = setting(PhaseSettings(
        FigureEightSettings(elevation_deg=45.0, azimuth_deg=25.0, turn_azimuth_deg=20.0),
        alpha_deg=3.0, winch=WinchSetPoint(mode="speed", speed=0.0)),
        "a holding pattern with the drum held")
    cycle: CycleSettings = setting(CycleSettings(reel_in_force=300.0), "the pumping cycle")
    cut_out: CutOutSettings = setting(CutOutSettings(), "outside the wind it flies in, the "
                                      "autopilot gives the cycle up and parks "
                                      "(control/cut_out.py)")
    # reel-in up to 8 m/s (the thesis' winch: 5): FC114 reeled its 155 m in within 23 s
    winch_control: WinchControlParameters = setting(WinchControlParameters(v_ri_max=8.0),
                                                    "the winch controller it runs")
    zero_lift_alpha_deg: float = setting(-8.4, "the kite's α of zero lift, deg, for the lift "
                                         "hold (the AP2: the wing's -4.4 less its 4 incidence)",
                                         ge=-20.0, le=0.0)
    # a step up had the lower force controller reel in hard at the start of the reel-out, as
    # the kite dived
    force_limit_rate: float = setting(100.0, "f_low and f_high move to a new phase's at this "
                                      "rate, N/s", gt=0.0)
    # a lower f_low only lets the speed controller take over sooner; followed at 100 N/s, the
    # glide back's reel-in began with the lower force controller holding 500 N while the force
    # fell to none as the kite turned to the station
    force_limit_fall_rate: float | None = setting(1000.0, "and fall to it at this rate, N/s "
                                                  "(none: force_limit_rate)", gt=0.0)

    def check(self) -> None:
        w = self.winch_control
        for phase in ("power", "park"):
            if getattr(self, phase).glide_back.enabled:
                raise SettingError(f"{phase}.glide_back.enabled", "only the return (transition, "
                                   "reel_in) glides back towards the station")
        for phase in PHASES:
            v = getattr(self, phase).winch.v_set_in
            if v is not None and not -w.v_ri_max <= v <= w.v_ro_max:
                raise SettingError(f"{phase}.winch.v_set_in",
                                   f"must be within the winch controller's [-v_ri_max, v_ro_max] "
                                   f"= [{-w.v_ri_max}, {w.v_ro_max}] m/s (got {v})")


@dataclass(frozen=True)
class AutopilotOutput:
    inputs: Inputs                  # the step's command
    phase: str
    pattern_phase: str
    # the winch controller's selected channel ("speed", "lower_force", "upper_force"; "" when
    # the phase commands the winch directly) and the force limits it works to, (f_low, f_high)
    winch_mode: str = ""
    force_limits: tuple[float, float] | None = None
    # why the autopilot gave the cycle up and parks (control/cut_out.py); "": it did not
    cut_out: str = ""


@dataclass(frozen=True)
class AutopilotStep:
    """One control step of the autopilot: its output and every block's next state."""
    output: AutopilotOutput
    phase: str
    planner: FigureEightPlanner     # the phase's planner (a new one at a phase change)
    planner_next: tuple
    alpha_next: tuple
    flight_next: tuple
    force_limits: tuple[float, float]
    winch: WinchController | None   # the winch controller in charge (None: not this phase's)
    winch_next: WinchStep | None
    cycles: int
    commanded_phase: str | None
    depower: float                  # deg, the reel-out's α depower (control/depower.py)
    supervisor: CutOutState         # the mean wind and the cut-out (control/cut_out.py)
    turn_out: tuple[str, float] | None   # turning out of a glide back: its phase, since (s)


class Autopilot:
    def __init__(self, settings: AutopilotSettings = AutopilotSettings(), *, kite):
        """`kite` (a name, path or KiteDefinition): the kite it flies, to which the inner loops'
        gains are carried from the kite they were tuned on (control/handling.py) and whose mass
        and lift set the turns' α floor (control/turn_lift.py). None, said on purpose: the
        gains as they are, and no floor (the state machine alone, for tests). Required: the
        gains are the thesis kite's and the default kite is another, on which they crash."""
        if isinstance(kite, str):          # loaded once: the gains' carry and the floor share it
            from ..io.kite_files import load_kite
            kite = load_kite(kite)
        self.kite = kite
        uses_floor = any(getattr(settings, phase).turn_lift_margin is not None for phase in PHASES)
        self.lift = kite_lift(kite) if kite is not None and uses_floor else None
        settings = replace(settings, gains=gains_for_kite(settings.gains, kite))
        self.settings = settings
        self.flight = FlightPathController(settings.gains)
        self.winch = WinchController(settings.winch_control)
        self.winch_engaged = False          # the winch controller in charge at the last step
        self.alpha = AlphaSetPoint(settings.zero_lift_alpha_deg)
        self.phase = settings.start
        self.force_limits = self._phase_limits(self._phase_settings(self.phase))
        self.planner = FigureEightPlanner(self._phase_settings(self.phase).pattern)
        self.cycles = 0
        self.commanded_phase: str | None = None      # start / park requests (services)
        self.depower = 0.0                           # deg, learnt in the reel-out's stretches
        self._floored: dict[str, PhaseSettings] = {}  # the phases' settings at the hold's floor
        self.supervisor = CutOutState()
        self.turn_out: tuple[str, float] | None = None

    def _phase_settings(self, phase: str) -> PhaseSettings:
        return getattr(self.settings, phase)

    def _next_phase(self, state: KiteState) -> str:
        c, phase = self.settings.cycle, self.phase
        if self.commanded_phase is not None:
            return self.commanded_phase
        if not c.enabled:
            return phase
        if phase == "power" and state.tether_length >= c.max_length:
            return "transition"
        if phase == "transition" and (state.elevation >= math.radians(c.reel_in_elevation_deg)
                                      if c.reel_in_force is None
                                      else state.tether_force < c.reel_in_force):
            return "reel_in"
        if phase == "reel_in" and (state.tether_length <= c.min_length
                                   or self._turn_out_over(self.turn_out, state)):
            return "power"
        return phase

    def _planner_for(self, phase: str) -> FigureEightPlanner:
        """The planner of a phase: this one, or for a new phase one with its pattern that goes
        on from this one's pattern phase and figure count."""
        if phase == self.phase:
            return self.planner
        planner = FigureEightPlanner(self._phase_settings(phase).pattern, self.planner.phase)
        planner.figures = self.planner.figures
        return planner

    def _phase_limits(self, settings: PhaseSettings) -> tuple[float, float]:
        """(f_low, f_high) of the winch controller in a phase: the phase's, else the configured."""
        w, c = settings.winch, self.settings.winch_control
        return (w.f_low if w.f_low is not None else c.f_low,
                w.f_high if w.f_high is not None else c.f_high)

    def _next_limits(self, settings: PhaseSettings, dt: float) -> tuple[float, float]:
        """This step's (f_low, f_high): on their way to the phase's at force_limit_rate (down at
        force_limit_fall_rate)."""
        rise = self.settings.force_limit_rate * dt
        fall = rise if self.settings.force_limit_fall_rate is None else (
            self.settings.force_limit_fall_rate * dt)
        return tuple(now + max(-fall, min(rise, target - now))
                     for now, target in zip(self.force_limits, self._phase_limits(settings)))

    def _alpha_settings(self, phase: str) -> PhaseSettings:
        """The phase's settings for its α set point: with the winch reeling in at its limit,
        the force hold's floor at `force_alpha.limit_floor`."""
        p = self._phase_settings(phase)
        hold = p.force_alpha
        if (hold.limit_floor > 0.0 and phase == self.phase and self.winch_engaged
                and self.winch.at_reel_in_limit):
            if phase not in self._floored:   # once: a replace() validates every field, 0.1 ms
                self._floored[phase] = replace(p, force_alpha=replace(hold, floor=hold.limit_floor))
            return self._floored[phase]
        return p

    def _next_depower(self, settings: PhaseSettings, phase: str, state: KiteState,
                      guidance: Guidance, f_high: float, dt: float) -> float:
        """The depower after this step: learnt on the phase's stretches (control/depower.py)."""
        at_limit = phase == self.phase and self.winch_engaged and self.winch.at_reel_out_limit
        return next_depower(settings.depower, self.depower,
                            stretch=guidance.phase in ("to_left", "to_right"),
                            at_reel_out_limit=at_limit, force=state.tether_force,
                            f_high=f_high, dt=dt)

    def _turn_lift_floor(self, settings: PhaseSettings, state: KiteState,
                         guidance: Guidance) -> float | None:
        """The phase's α floor (deg) for the lift its turns need; none without a margin."""
        if settings.turn_lift_margin is None or self.lift is None:
            return None
        max_bank = (guidance.max_bank if guidance.max_bank is not None
                    else self.settings.gains.course.limit)
        return turn_lift_floor_deg(self.lift, margin=settings.turn_lift_margin,
                                   elevation=state.elevation, airspeed=state.airspeed,
                                   height=float(state.position[2]), max_bank=max_bank,
                                   zero_lift_alpha_deg=self.settings.zero_lift_alpha_deg)

    def _glide_height(self, glide: GlideBackSettings) -> float:
        """The height a glide back holds, m: its own, else the power pattern's, else the power
        pattern's elevation at the cycle's min_length (where the next reel-out begins)."""
        pattern = self.settings.power.pattern
        if glide.height_m is not None:
            return glide.height_m
        if pattern.height_m is not None:
            return pattern.height_m
        return self.settings.cycle.min_length * math.sin(math.radians(pattern.elevation_deg))

    def _next_turn_out(self, phase: str, new_phase: bool,
                       state: KiteState) -> tuple[str, float] | None:
        """(the phase that glided back, since when) while the kite turns out of a glide back into
        this phase's pattern (control/glide_back.py); None otherwise."""
        turn_out, c = self.turn_out, self.settings.cycle
        glide = self._phase_settings(phase).glide_back
        if new_phase:
            if glide.enabled:
                turn_out = None
            elif turn_out is None and self._phase_settings(self.phase).glide_back.enabled:
                turn_out = (self.phase, state.time)
        elif (turn_out is None and glide.enabled and phase == "reel_in" and c.enabled
              and state.tether_length <= c.min_length + glide.turn_out_length):
            return phase, state.time       # begun in the glide, with its winch still reeling in
        if turn_out is not None and turn_out[0] != phase and self._turn_out_over(turn_out, state):
            return None
        return turn_out

    def _turn_out_over(self, turn_out: tuple[str, float] | None, state: KiteState) -> bool:
        """Whether a turn out is over: the kite flies across the tether at turn_out_speed, or
        turn_out_max_s are over (begun in the glide, that ends the glide's phase)."""
        if turn_out is None:
            return False
        glide = self._phase_settings(turn_out[0]).glide_back
        return (speed_across_tether(state) >= glide.turn_out_speed
                or state.time - turn_out[1] >= glide.turn_out_max_s)

    def _winch_controller(self, state: KiteState, dt: float) -> WinchController:
        """The winch controller, starting bumplessly from the drum's speed when it takes over,
        at the control step of that moment."""
        if not self.winch_engaged:
            controller = WinchController(self.settings.winch_control, dt)
            controller.reset(state.reel_out_speed)
            return controller
        return self.winch

    def advance(self, state: KiteState, dt: float) -> AutopilotStep:
        """This step's record, without changing the state: the command and every block's next
        state (the phase, the pattern, α, the flight path loops, the winch controller)."""
        c = self.settings.cut_out
        wind = (float(np.linalg.norm(state.wind)) if judging(c, self.supervisor)  # 10 µs
                else math.nan)
        supervisor = next_cut_out(c, self.supervisor, wind, dt)
        given_up = bool(supervisor.reason) and self.commanded_phase is None
        phase = "park" if given_up else self._next_phase(state)
        settings = self._phase_settings(phase)
        new_phase = phase != self.phase
        planner = self._planner_for(phase)
        guidance, planner_next = planner.advance(state)
        turn_out = self._next_turn_out(phase, new_phase, state)
        # turning out, the winch keeps the glide's force limits: at the reel-out's f_low its lower
        # force controller reeled in at 8 m/s as the kite turned, which then pulled 3.5 kN
        limits = self._next_limits(settings if turn_out is None
                                   else self._phase_settings(turn_out[0]), dt)
        glide, bank_set, pattern_phase = settings.glide_back, None, guidance.phase
        side = 1 if guidance.phase in ("to_left", "turn_at_right") else -1
        if glide.enabled:
            if turn_out is None:
                alpha_deg = glide_alpha_deg(glide, state, self._glide_height(glide),
                                            settings.alpha_min_deg, settings.alpha_max_deg)
                bank_set, pattern_phase = glide_bank(glide, state), "glide_back"
            else:
                alpha_deg = glide.turn_out_alpha_deg
                bank_set, pattern_phase = turn_out_bank(glide, state, side), "turn_out"
            # the α set point's state as a phase it ends leaves it: the next starts from here
            alpha_set, alpha_next = math.radians(alpha_deg), (0.0, None, alpha_deg)
        else:
            alpha_set, alpha_next = self.alpha.advance(
                self._alpha_settings(phase), state.tether_force, state.airspeed, state.bank,
                *limits, dt, new_phase, self._turn_lift_floor(settings, state, guidance),
                self.depower if settings.depower.enabled else 0.0)
            if turn_out is not None:
                bank_set = turn_out_bank(self._phase_settings(turn_out[0]).glide_back, state, side)
                pattern_phase = "turn_out"
        if bank_set is None:
            deflections, flight_next = self.flight.advance(state, guidance.course, alpha_set, dt,
                                                           guidance.turn, guidance.max_bank)
        else:
            deflections, flight_next = self.flight.advance_bank(
                state, bank_set, alpha_set, dt, bank=horizon_bank(state.attitude))
        w = settings.winch
        controller, winch_next, mode, reported = None, None, "", None
        if w.mode == "speed":
            speed, force = w.speed, None
        elif w.mode == "force":
            speed, force = None, w.force
        else:
            controller = self._winch_controller(state, dt)
            v_set_in = w.v_set_in
            if turn_out is not None:
                held = self._phase_settings(turn_out[0]).glide_back.turn_out_reel_speed
                v_set_in = v_set_in if held is None else held
            elif (w.turn_law_factor is not None and v_set_in is None
                  and guidance.phase.startswith("turn_at")):
                v_set_in = w.turn_law_factor * controller.speed_law(state.tether_force)
            winch_next = controller.advance(state.tether_force, state.reel_out_speed, *limits,
                                            v_set_in=v_set_in)
            speed, force = winch_next.v_set, None
            mode, reported = winch_next.mode.name.lower(), limits
        output = AutopilotOutput(replace(deflections, winch_speed=speed, winch_force=force), phase,
                                 pattern_phase, mode, reported, supervisor.reason)
        cycles = self.cycles + (new_phase and self.phase == "reel_in" and phase == "power")
        commanded = None if self.commanded_phase == phase else self.commanded_phase
        depower = self._next_depower(settings, phase, state, guidance, limits[1], dt)
        return AutopilotStep(output, phase, planner, planner_next, alpha_next, flight_next,
                             limits, controller, winch_next, cycles, commanded, depower,
                             supervisor, turn_out)

    def commit(self, step: AutopilotStep) -> None:
        """Take a step record of advance(): the control step is done."""
        self.phase, self.planner = step.phase, step.planner
        self.planner.commit(step.planner_next)
        self.alpha.commit(step.alpha_next)
        self.flight.commit(step.flight_next)
        self.force_limits = step.force_limits
        if step.winch is not None:
            self.winch = step.winch
            self.winch.commit(step.winch_next)
        self.winch_engaged = step.winch is not None
        self.cycles, self.commanded_phase = step.cycles, step.commanded_phase
        self.depower = step.depower
        self.supervisor = step.supervisor
        self.turn_out = step.turn_out

    def step(self, state: KiteState, dt: float) -> AutopilotOutput:
        """This step's command, committed: what a control loop calls once per step."""
        record = self.advance(state, dt)
        self.commit(record)
        return record.output

    def calc_output(self, state: KiteState, dt: float) -> AutopilotOutput:
        """This step's command, without changing the state."""
        return self.advance(state, dt).output

    def update(self, state: KiteState, dt: float) -> None:
        """Commit this step (the same arguments as calc_output)."""
        self.commit(self.advance(state, dt))

    def request(self, phase: str) -> None:
        """Switch to a phase at the next step (the node's start and park services). A phase
        other than PARK overrides a cut-out: the supervisor judges the wind afresh."""
        if phase not in PHASES:
            raise ValueError(f"unknown phase {phase!r} (known: {', '.join(PHASES)})")
        self.commanded_phase = phase
        if phase != "park":
            self.supervisor = CutOutState()

    @property
    def figures(self) -> float:
        return self.planner.figures
