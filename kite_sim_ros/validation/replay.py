"""Open-loop replays of a flight log (docs/validation.md): windows started from measured samples,
flown with the measured deflections, reel speed and wind, compared with what was measured.

Each window starts at a sample: the kite's position, velocity, attitude and body rates as
measured; its structure loaded as its accelerations say (Simulator.settle_structure); the
surfaces where the commands before the window left them (the actuator model run over
ACTUATOR_HISTORY samples); and either the particle tether, as long as makes the tension at the
ground the measured one with its inner particles in equilibrium in the drag of their motion
(InitialState.tether_fit = "tension"; the drum at the measured reel speed), or no tether and the
measured tension pulling the kite towards the station (`tether: measured`, tether_pull). Along
the window, sample by sample (zero-order hold): the measured deflections (the log's signs are
the model's), the measured reel speed as the winch's set point (or the measured tension as its
force set point, or with the length budget's slow rate added: `reel_speeds`),
and the wind at the kite as `wind_field` says, the profile below it scaled to
it. The errors of a horizon h are those of every sample in (t0, t0 + h] of every window.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import uniform_filter1d

from ..control.commands import Inputs
from ..io.flight_log import FlightLog
from ..model.atmosphere import Environment, air_density
from ..model.observables import air_velocity_body, equivalent_tether_drag_coefficient
from ..model.fields import Checked, setting
from ..model.tether import TetherParameters
from ..sim.initial_state import InitialState
from ..sim.simulator import Simulator
from .frames import WindFrame, quaternion_wxyz
from .quasi_steady import log_derivative
from .reel_out import reeled_length

# what is compared, and in which unit it is reported (angles in deg, rates in deg/s)
QUANTITIES = ("airspeed", "alpha", "beta", "roll", "pitch", "p", "q", "r", "tension",
              "position")
ANGLES = ("alpha", "beta", "roll", "pitch", "p", "q", "r")
WIND_FIELDS = ("reconstructed", "file")
WINCH_MODES = ("speed", "force", "kinematic")
TETHERS = ("model", "measured")
# samples of commands before a window's start run through the actuator model, so that the
# surfaces start where the commands left them (0.5 s: ten of the servo's time constants)
ACTUATOR_HISTORY = 25
# a window whose fitted tether starts further than this from the measured tension is counted:
# the fit found no length that gives it (where one exists the fit reaches it to 0.1 %, and the
# kite's loaded shape, millimetres at the tether's end, moves it by a few tenths of a per cent)
TENSION_FIT_TOLERANCE = 0.01
# the length budget's rate that --winch kinematic adds to the reel speed: a quadratic over 2 s,
# which keeps the figure of eight's swing (10 m/s over seconds in FC114) and leaves out what a
# tether of the model makes itself within a second (a simulated log replays as with `speed`)
BUDGET_WINDOW = 2.0


@dataclass(frozen=True)
class ReplaySettings(Checked):
    """How kite_validate replays a flight log."""
    horizons: tuple = setting((0.5, 1.0, 2.0, 5.0), "the horizons errors are reported at, s")
    every: float = setting(1.0, "time between window starts, s", gt=0.0)
    wind_field: str = setting("reconstructed", "the wind at the kite: reconstructed (the "
                              "ground velocity less the air-data velocity, a centred mean over "
                              "wind_window) or file (the log's own wind estimate)",
                              choices=WIND_FIELDS)
    wind_window: float = setting(1.0, "the reconstructed wind's centred mean, s", gt=0.0)
    winch: str = setting("speed", "the winch follows the measured reel speed (speed), holds "
                         "the measured tension (force), or reels at the measured speed plus the "
                         "rate of the log's length budget over 2 s (kinematic: the tether's "
                         "slow shape change, docs/validation.md)", choices=WINCH_MODES)
    tether: str = setting("model", "the particle tether from the ground station (model), or the "
                          "measured tension pulling the kite towards the station (measured: "
                          "the aircraft alone, whatever the tether's unknown start state; the "
                          "tension is then an input, not compared)", choices=TETHERS)


@dataclass
class Track:
    """One quantity set of a window, sample by sample: measured and simulated."""
    t: np.ndarray                                   # (k,) s since the window's start
    measured: dict = field(default_factory=dict)    # {quantity: (k,) or (k, 3)}
    simulated: dict = field(default_factory=dict)
    ended: str = ""                                 # "", "crashed" or "failed"
    # the tension the fitted tether starts at, over the measured (tether: model; NaN otherwise):
    # 0 where the fit found a length that gives it, else the stretched chord's own
    start_tension_error: float = math.nan


def measured_quantities(log: FlightLog, frame: WindFrame) -> dict:
    """{quantity: (n,) array} of the log, in the model's frames and SI units (angles rad)."""
    return {"airspeed": log.airspeed, "alpha": log.alpha, "beta": log.beta,
            "roll": log.euler[:, 0], "pitch": log.euler[:, 1], "p": log.body_rates[:, 0],
            "q": log.body_rates[:, 1], "r": log.body_rates[:, 2], "tension": log.tether_tension,
            "position": frame.to_world(log.position_ned)}


def simulated_quantities(obs, frame: WindFrame) -> dict:
    """The same quantities of an Observation."""
    roll, pitch = obs.euler[:2]       # relative to the horizon: the same in W's NED as in the log's
    p, q, r = obs.body_rates
    return {"airspeed": obs.airspeed, "alpha": obs.angle_of_attack, "beta": obs.sideslip,
            "roll": roll, "pitch": pitch, "p": p, "q": q, "r": r,
            "tension": obs.tether_force_ground, "position": obs.position.copy()}


def wind_series(log: FlightLog, frame: WindFrame, settings: ReplaySettings) -> np.ndarray:
    """(n, 3) wind at the kite in W along the log."""
    if settings.wind_field == "file":
        return frame.to_world(log.wind_ned)
    air = np.einsum("nij,nj->ni", log.ned_from_body,
                    air_velocity_body(log.airspeed, log.alpha, log.beta))
    samples = max(1, int(round(settings.wind_window / log.step)))
    return frame.to_world(uniform_filter1d(log.velocity_ned - air, samples, axis=0,
                                           mode="nearest"))


def reel_speeds(log: FlightLog, settings: ReplaySettings,
                tether: TetherParameters = TetherParameters()) -> np.ndarray:
    """(n,) the drum's speed set point along the log (unused with winch: force): the measured
    reel speed, with `kinematic` plus the rate of the length budget's slow part."""
    if settings.winch != "kinematic":
        return log.tether_speed
    return log.tether_speed + budget_rate(log, tether)


def budget_rate(log: FlightLog, tether: TetherParameters = TetherParameters()) -> np.ndarray:
    """(n,) d/dt of the length budget over BUDGET_WINDOW, m/s: the part of the kite's distance
    rate that neither the reel speed nor the tether's stretch explains and that changes over
    seconds (the tether's shape along the figure of eight; docs/validation.md), not the
    tether's own waves, which the particle tether makes itself."""
    return log_derivative(log, length_budget(log, tether),
                          samples=int(round(BUDGET_WINDOW / log.step)) // 2 * 2 + 1)


def length_budget(log: FlightLog, tether: TetherParameters | None = None) -> np.ndarray:
    """(n,) what the kite's distance from the station gained since the log's start beyond the
    tether reeled out and, given the tether, beyond its stretch (T d / EA), m. A straight tether
    keeps it at 0; what it swings by, the tether's shape (its bow and sag) must take up."""
    reeled = reeled_length(log)
    distance = np.linalg.norm(log.position_ned, axis=1)
    budget = distance - distance[0] - reeled
    if tether is not None:
        stretch = log.tether_tension * distance / tether.unit_stiffness
        budget -= stretch - stretch[0]
    return budget


def window_starts(log: FlightLog, settings: ReplaySettings) -> tuple[list[int], int]:
    """The samples windows start at (every `every` s while the longest horizon fits) and how
    many were skipped for spanning a gap."""
    longest = max(settings.horizons)
    gaps = log.gaps()
    starts, skipped = [], 0
    t0 = float(log.t[0])
    while t0 + longest <= log.t[-1] + 1e-9:
        if any(a < t0 + longest and b > t0 for a, b in gaps):
            skipped += 1
        else:
            starts.append(log.index(t0))
        t0 += settings.every
    return starts, skipped


def initial_state(log: FlightLog, frame: WindFrame, k: int,
                  reel_speed: float | None = None) -> InitialState:
    """The tethered state of sample k (module docstring); the drum at `reel_speed` (m/s; the
    measured one by default)."""
    return InitialState(
        position=tuple(frame.to_world(log.position_ned[k])),
        velocity=tuple(frame.to_world(log.velocity_ned[k])),
        attitude_wxyz=quaternion_wxyz(frame.world_from_body(log.ned_from_body[k])),
        body_rates=tuple(log.body_rates[k]), pretension=float(log.tether_tension[k]),
        reel_out_speed=float(log.tether_speed[k] if reel_speed is None else reel_speed),
        tether_fit="tension")


def tether_pull(log: FlightLog, k: int, obs, tether: TetherParameters) -> np.ndarray:
    """What a straight tether does to the kite of `obs` (world, N): the measured tension of
    sample k towards the ground station, and the share of its drag the kite carries. A straight
    line turning about the station meets the air at j/L of the kite's speed at distance j, so
    its drag's moment about the station is a quarter of a drag at the kite: ½ ρ |v_a| v_a C_D,t
    d_t L / 4 (the line's length L the kite's distance; its weight left out)."""
    distance = float(np.linalg.norm(obs.position))
    apparent = obs.wind - obs.velocity
    drag_area = equivalent_tether_drag_coefficient(tether.drag_coefficient, distance,
                                                   tether.diameter, 1.0, factor=0.25)
    rho = air_density(obs.position[2])
    return (-float(log.tether_tension[k]) * obs.position / distance
            + 0.5 * rho * np.linalg.norm(apparent) * drag_area * apparent)


def replay_window(sim: Simulator, log: FlightLog, frame: WindFrame, wind: np.ndarray, k0: int,
                  seconds: float, settings: ReplaySettings,
                  tether: TetherParameters = TetherParameters(),
                  reel_speed: np.ndarray | None = None) -> Track:
    """Fly one window from sample k0 for `seconds` (module docstring); reel_speed (n,): the
    drum's set points, `reel_speeds` by default."""
    measured = measured_quantities(log, frame)
    reel_speed = reel_speeds(log, settings, tether) if reel_speed is None else reel_speed
    end = min(len(log.t) - 1, int(np.searchsorted(log.t, log.t[k0] + seconds + 1e-9)) - 1)
    obs = sim.reset(initial_state(log, frame, k0, float(reel_speed[k0])))
    start_tension_error = (obs.tether_force_ground / log.tether_tension[k0] - 1.0
                           if settings.tether == "model" else math.nan)
    first = max(0, k0 - ACTUATOR_HISTORY)
    sim.set_actuators(sim.actuator_response(log.deflections[first:k0],
                                            np.diff(log.t[first:k0])) if k0 > first
                      else log.deflections[k0])
    sim.set_wind(wind[k0], obs.position[2])
    if settings.tether == "measured":
        sim.set_external_force(tether_pull(log, k0, obs, tether))
    obs = sim.settle_structure()
    track = Track(t=log.t[k0 + 1:end + 1] - log.t[k0], start_tension_error=start_tension_error)
    rows = []
    for k in range(k0, end):
        sim.set_wind(wind[k], obs.position[2])
        if settings.tether == "measured":
            sim.set_external_force(tether_pull(log, k, obs, tether))
        aileron, elevator, rudder = log.deflections[k]
        if settings.winch != "force":
            inputs = Inputs(aileron, elevator, rudder, winch_speed=float(reel_speed[k]))
        else:
            inputs = Inputs(aileron, elevator, rudder, winch_speed=None,
                            winch_force=float(log.tether_tension[k]))
        obs = sim.step(float(log.t[k + 1] - log.t[k]), inputs)
        if obs.crashed or obs.failed:
            track.ended = "crashed" if obs.crashed else "failed"
            break
        rows.append(simulated_quantities(obs, frame))
        if settings.tether == "measured":
            rows[-1]["tension"] = math.nan         # an input here, not a prediction
    count = len(rows)
    track.t = track.t[:count]
    for name in QUANTITIES:
        track.measured[name] = measured[name][k0 + 1:k0 + 1 + count]
        track.simulated[name] = np.array([row[name] for row in rows])
    return track


def errors(track: Track, horizon: float) -> dict:
    """{quantity: (k,) simulated - measured} over (0, horizon] (angles wrapped to ±π, the
    position as the distance)."""
    inside = track.t <= horizon + 1e-9
    out = {}
    for name in QUANTITIES:
        diff = track.simulated[name][inside] - track.measured[name][inside]
        if name == "position":
            diff = np.linalg.norm(diff, axis=1) if diff.size else diff
        elif name in ("roll", "pitch"):
            diff = (diff + math.pi) % (2 * math.pi) - math.pi
        out[name] = diff
    return out


def statistics(tracks: list[Track], horizons, mean_tension: float) -> dict:
    """{f"{h:.1f}": {quantity: {"rmse", "bias"}}} in the report's units (module QUANTITIES)."""
    out = {}
    for h in horizons:
        per = {name: [] for name in QUANTITIES}
        for track in tracks:
            for name, diff in errors(track, h).items():
                per[name].append(diff)
        row = {}
        for name in QUANTITIES:
            diff = np.concatenate(per[name]) if per[name] else np.zeros(0)
            scale = math.degrees(1.0) if name in ANGLES else 1.0
            row[name] = _rmse_bias(diff * scale)
        row["tension_pct"] = {k: None if v is None else 100.0 * v / mean_tension
                              for k, v in row["tension"].items()}
        out[f"{h:.1f}"] = row
    return out


def _rmse_bias(diff: np.ndarray) -> dict:
    """RMSE and mean; None (JSON null) for a quantity not compared (no samples, or NaN)."""
    if diff.size == 0 or not np.all(np.isfinite(diff)):
        return {"rmse": None, "bias": None}
    return {"rmse": float(np.sqrt(np.mean(diff ** 2))), "bias": float(np.mean(diff))}


@dataclass
class Validation:
    """A replayed log: its windows and the errors at each horizon."""
    kite: str
    file: str
    kite_definition: object          # the KiteDefinition flown
    mass: float                      # kg, the particle model's
    wing_area: float                 # m², the reference area of C_L
    frame: WindFrame
    tracks: list
    starts: list
    skipped: int
    horizons: dict
    length_budget_swing: float       # m, max - min of length_budget (stretch out) over the log

    def summary(self) -> dict:
        """kite_validate --json's document."""
        return {"kite": self.kite, "file": self.file, "windows": len(self.tracks),
                "skipped_for_gaps": self.skipped,
                "ended_early": sum(1 for t in self.tracks if t.ended),
                # windows whose tether fit found no length that gives the measured tension
                "tension_fit_missed": sum(1 for t in self.tracks
                                          if abs(t.start_tension_error) > TENSION_FIT_TOLERANCE),
                "tension_fit_worst": max((abs(t.start_tension_error) for t in self.tracks
                                          if math.isfinite(t.start_tension_error)), default=None),
                "wind_heading_deg": math.degrees(self.frame.heading),
                "length_budget_swing_m": self.length_budget_swing,
                "horizons": self.horizons}


def validate(log: FlightLog, kite="ap2", settings: ReplaySettings = ReplaySettings(),
             tether: TetherParameters = TetherParameters(), solver=None, progress=None) -> Validation:
    """Replay every window of `log` with `kite` (a name, path or KiteDefinition).

    Parameters
    ----------
    progress : callable(done, total) or None
        called after each window.
    """
    frame = WindFrame.of_wind(log.wind_ned)
    wind = wind_series(log, frame, settings)
    reel_speed = reel_speeds(log, settings, tether)
    starts, skipped = window_starts(log, settings)
    kwargs = {} if solver is None else {"solver": solver}
    # the profile (Environment's default) scaled at every step to the measured wind at the
    # kite: the tether below it sees the wind slowing towards the ground
    sim = Simulator(kite, environment=Environment(),
                    tether=None if settings.tether == "measured" else tether, **kwargs)
    tracks = []
    for i, k0 in enumerate(starts):
        tracks.append(replay_window(sim, log, frame, wind, k0, max(settings.horizons), settings,
                                    tether, reel_speed))
        if progress is not None:
            progress(i + 1, len(starts))
    measured = [t.measured["tension"] for t in tracks if len(t.t)]
    mean_tension = float(np.mean(np.concatenate(measured))) if measured else math.nan
    return Validation(kite=sim.kite.name, file=log.path, kite_definition=sim.kite,
                      mass=float(np.sum(sim.particles.masses)), wing_area=sim.wing_area,
                      frame=frame, tracks=tracks,
                      starts=starts, skipped=skipped,
                      horizons=statistics(tracks, settings.horizons, mean_tension),
                      length_budget_swing=float(np.ptp(length_budget(log, tether))))
