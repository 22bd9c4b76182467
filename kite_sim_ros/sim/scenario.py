"""Scenario files (YAML, README): which kite, wind, tether, start, commands and recording."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ..control.autopilot import AutopilotSettings
from ..control.schedule import ControlRow
from ..io.autopilot_file import load_autopilot
from ..io.kite_files import read_yaml
from ..io.messages import AUTOPILOT_TOPICS, TOPIC_TYPES
from ..io.schema import ConfigError, build, merged
from ..model.atmosphere import Environment
from ..model.tether import TetherParameters
from ..paths import resolve
from .initial_state import InitialState
from .solvers import SolverSettings


@dataclass(frozen=True)
class TetherSpec:
    """The tether of a scenario; `tether: none` is free flight."""
    segments: int = field(default=6, metadata={"ge": 1, "le": 64})
    diameter: float = field(default=0.004, metadata={"gt": 0.0})
    length: float = field(default=150.0, metadata={"gt": 0.0})
    density: float = field(default=724.0, metadata={"gt": 0.0})
    drag_coefficient: float = field(default=0.958, metadata={"ge": 0.0})
    unit_stiffness: float = field(default=614600.0, metadata={"gt": 0.0})
    unit_damping: float = field(default=473.0, metadata={"ge": 0.0})

    def parameters(self) -> TetherParameters:
        return TetherParameters(self.segments, self.diameter, self.density, self.drag_coefficient,
                                self.unit_stiffness, self.unit_damping)


@dataclass(frozen=True)
class InitialSpec:
    """Tethered: elevation, azimuth, pitch, the kite at rest; or flying along `course_deg` on the
    wind-window sphere (0 up, 90 towards +azimuth) at `speed` and `angle_of_attack_deg`; or any
    kite state: position, velocity, attitude (or quaternion `attitude_wxyz`), body rates, with
    a straight tether to it. Free flight: position and velocity in `map`, attitude (roll, pitch,
    yaw in degrees, relative to level and facing upwind), or `trim_airspeed` for a steady glide
    (the trim elevator then is the default elevator)."""
    elevation_deg: float = field(default=60.0, metadata={"ge": 0.0, "le": 90.0})
    azimuth_deg: float = field(default=0.0, metadata={"ge": -90.0, "le": 90.0})
    pitch_deg: float = field(default=0.0, metadata={"ge": -90.0, "le": 90.0})
    reel_out_speed: float = 0.0
    pretension: float | None = field(default=None, metadata={"ge": 0.0})
    position: tuple | None = field(default=None, metadata={"length": 3})
    velocity: tuple = field(default=(0.0, 0.0, 0.0), metadata={"length": 3})
    attitude_deg: tuple | None = field(default=None, metadata={"length": 3})
    trim_airspeed: float | None = field(default=None, metadata={"gt": 0.0})
    attitude_wxyz: tuple | None = field(default=None, metadata={"length": 4})
    body_rates: tuple = field(default=(0.0, 0.0, 0.0), metadata={"length": 3})
    course_deg: float | None = None
    speed: float = field(default=0.0, metadata={"ge": 0.0})
    angle_of_attack_deg: float = field(default=5.0, metadata={"ge": -30.0, "le": 30.0})


@dataclass(frozen=True)
class Scenario:
    kite: str = "ap2"
    description: str = ""
    duration: float = field(default=60.0, metadata={"gt": 0.0})
    rate_hz: float = field(default=50.0, metadata={"gt": 0.0, "le": 1000.0})
    environment: Environment = Environment()
    tether: TetherSpec | None = TetherSpec()
    initial: InitialSpec = InitialSpec()
    controls: tuple[ControlRow, ...] = ()
    record: str | tuple[str, ...] = "all"
    solver: SolverSettings = SolverSettings()
    # `autopilot: NAME` or `autopilot: {file: NAME, <keys to override>}`: flown by the autopilot
    # (config/autopilot.yaml) instead of `controls`; resolved by load_scenario
    autopilot: AutopilotSettings | None = None

    def initial_state(self) -> InitialState:
        """The simulator's InitialState (trimmed glides are resolved by the runner)."""
        i = self.initial
        roll, pitch, yaw = i.attitude_deg if i.attitude_deg is not None else (0.0, i.pitch_deg, 0.0)
        length = self.tether.length if self.tether is not None else 150.0
        height = i.position[2] if i.position is not None else 200.0
        return InitialState(elevation_deg=i.elevation_deg, azimuth_deg=i.azimuth_deg,
                            tether_length=length, reel_out_speed=i.reel_out_speed,
                            pretension=i.pretension, pitch_deg=pitch, yaw_deg=yaw, roll_deg=roll,
                            height=height, velocity=i.velocity, position=i.position,
                            attitude_wxyz=i.attitude_wxyz, body_rates=i.body_rates,
                            course_deg=i.course_deg, speed=i.speed,
                            angle_of_attack_deg=i.angle_of_attack_deg)


def load_scenario(name_or_path, overrides: dict | None = None) -> Scenario:
    """A scenario by name under config/scenarios/ or by path; `overrides` replace single keys
    of the file (nested: {"environment": {"v_ref": 9.0}}); every key is checked."""
    path = resolve(name_or_path, "scenarios", suffixes=(".yaml",))
    data = read_yaml(path)
    if overrides:
        if not isinstance(data, dict):
            raise ConfigError(path, "<top level>", "must be a mapping")
        if isinstance(data.get("autopilot"), str) and isinstance(overrides.get("autopilot"), dict):
            data = {**data, "autopilot": {"file": data["autopilot"]}}    # `autopilot: NAME`
        data = merged(data, overrides)
    autopilot = data.pop("autopilot", None) if isinstance(data, dict) else None
    scenario = build(Scenario, data, path)
    if autopilot is not None:
        if scenario.controls:
            raise ConfigError(path, "autopilot", "give controls or an autopilot, not both")
        if scenario.tether is None:
            raise ConfigError(path, "autopilot", "the autopilot flies a tethered kite")
        overrides = {"file": autopilot} if isinstance(autopilot, str) else autopilot
        if not isinstance(overrides, dict):
            raise ConfigError(path, "autopilot", "must name a file or be a mapping")
        overrides = dict(overrides)
        name = overrides.pop("file", "autopilot")
        scenario = dataclasses.replace(
            scenario, autopilot=load_autopilot(name, overrides, overrides_path=path))
    times = [row.t for row in scenario.controls]
    if times != sorted(times):
        raise ConfigError(path, "controls", "rows must be in time order")
    for k, row in enumerate(scenario.controls):
        if row.winch_speed is not None and row.winch_force is not None:
            raise ConfigError(path, f"controls[{k}]", "give winch_speed or winch_force, not both")
        for key in ("aileron_deg", "elevator_deg", "rudder_deg", "winch_speed", "winch_force"):
            value = getattr(row, key)
            if value is not None and not math.isfinite(value):
                raise ConfigError(path, f"controls[{k}].{key}", "must be finite")
    if isinstance(scenario.record, tuple):
        unknown = sorted(set(scenario.record) - set(TOPIC_TYPES) - set(AUTOPILOT_TOPICS))
        if unknown:
            raise ConfigError(path, "record", f"unknown topic {unknown[0]} (known: all, "
                              + ", ".join(TOPIC_TYPES) + ")")
    elif scenario.record not in ("all", "none"):
        raise ConfigError(path, "record", f"must be all, none or a list of topics (got {scenario.record!r})")
    if scenario.tether is None and scenario.initial.position is None \
            and scenario.initial.trim_airspeed is None:
        raise ConfigError(path, "initial.position", "free flight needs a position or trim_airspeed")
    return scenario
