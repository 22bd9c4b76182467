"""KiteEnv: one kite of a scenario as a Gymnasium environment (docs/gym.md).

The observation is what a flight controller measures, relative to the wind window (the same
quantities the shipped autopilot flies by, control/kite_state.py); the action the three
surfaces and the winch's speed set point, each scaled to [-1, 1] of what the kite and the
drive can do; the reward by default the energy the winch takes in the step (kJ), less
penalties for a tension outside the limits and for a crash. A crash or a solver failure
ends the episode (terminated); the registered KiteSim/AP2-v0 truncates it after 60 s.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable

import gymnasium as gym
import numpy as np

from ..control.commands import CommandLimits, Inputs
from ..control.kite_state import KiteState
from ..sim.runner import build
from ..sim.scenario import Scenario, load_scenario

# the observation's entries, in order, with their bounds (physical: a flying kite stays inside)
OBSERVATION = (
    ("elevation", -math.pi / 2, math.pi / 2),    # rad, of the kite in the wind window
    ("azimuth", -math.pi, math.pi),              # rad, > 0 towards +y (left, looking downwind)
    ("course_sin", -1.0, 1.0),                   # the course on the sphere (0 up, +π/2 to +az)
    ("course_cos", -1.0, 1.0),
    ("bank", -math.pi / 2, math.pi / 2),         # rad, the wings out of the sphere's plane
    ("airspeed", 0.0, 200.0),                    # m/s
    ("angle_of_attack", -math.pi, math.pi),      # rad
    ("sideslip", -math.pi / 2, math.pi / 2),     # rad
    ("p", -50.0, 50.0),                          # rad/s, body rates (FRD)
    ("q", -50.0, 50.0),
    ("r", -50.0, 50.0),
    ("tether_force", 0.0, 100.0),                # kN, at the ground
    ("tether_length", 0.0, 5000.0),              # m
    ("reel_out_speed", -100.0, 100.0),           # m/s
)
ACTION = ("aileron", "elevator", "rudder", "winch_speed")
OBSERVATION_LOW = np.array([b[1] for b in OBSERVATION], np.float32)
OBSERVATION_HIGH = np.array([b[2] for b in OBSERVATION], np.float32)


def observation_vector(elevation, azimuth, course, bank, airspeed, alpha, beta, p, q, r,
                       tether_force, tether_length, reel_out_speed) -> np.ndarray:
    """OBSERVATION's entries, float32, clipped to the bounds: of one kite (scalars, shape
    (len(OBSERVATION),)) or of many ((N,) arrays, shape (N, len(OBSERVATION)))."""
    values = np.stack(np.broadcast_arrays(
        elevation, azimuth, np.sin(course), np.cos(course), bank, airspeed, alpha, beta, p, q, r,
        1e-3 * np.asarray(tether_force), tether_length, reel_out_speed), axis=-1).astype(float)
    return np.clip(np.nan_to_num(values), OBSERVATION_LOW, OBSERVATION_HIGH).astype(np.float32)


def observe(state: KiteState) -> np.ndarray:
    """(len(OBSERVATION),) float32 of a kite state, clipped to the bounds."""
    p, q, r = state.body_rates
    return observation_vector(state.elevation, state.azimuth, state.course, state.bank,
                              state.airspeed, state.angle_of_attack, state.sideslip, p, q, r,
                              state.tether_force, state.tether_length, state.reel_out_speed)


def action_inputs(action, limits: CommandLimits) -> Inputs:
    """The command of an action: the surfaces at ±1 their full deflection, the winch at +1
    its fastest reel-out, -1 its fastest reel-in."""
    a = np.clip(np.asarray(action, float), -1.0, 1.0)
    deflections = a[:3] * np.array(limits.deflection)
    speed = a[3] * (limits.reel_out if a[3] >= 0 else limits.reel_in)
    return Inputs(*deflections, winch_speed=float(speed))


def drawn_start(initial, rng: np.random.Generator, azimuth_noise_deg: float):
    """The scenario's start, its azimuth drawn uniformly within ± azimuth_noise_deg (0: as it
    is, and nothing drawn)."""
    if not azimuth_noise_deg:
        return initial
    offset = rng.uniform(-azimuth_noise_deg, azimuth_noise_deg)
    return dataclasses.replace(initial, azimuth_deg=initial.azimuth_deg + offset)


@dataclass(frozen=True)
class PowerReward:
    """The energy the winch takes in a step (kJ: P dt / 1000, negative while reeling in), less
    `tension_penalty` kJ per second and per kN outside [low_force, high_force], and
    `crash_penalty` kJ when the kite crashes or the solver fails it. Works on one kite's
    Observation and on many kites' columns (sim/batch.py: KitesView) alike."""
    low_force: float = 200.0           # N: below it the tether is slack
    high_force: float = 6000.0         # N: above it the tether or the drive is overloaded
    tension_penalty: float = 1.0
    crash_penalty: float = 100.0

    def __call__(self, previous, current, dt: float) -> float:
        force = current.tether_force_ground
        outside = np.maximum(0.0, self.low_force - force) + np.maximum(0.0, force - self.high_force)
        reward = 1e-3 * current.power * dt - self.tension_penalty * 1e-3 * outside * dt
        ended = np.logical_or(current.crashed, current.failed)
        return reward - np.where(ended, self.crash_penalty, 0.0)


class KiteEnv(gym.Env):
    """One kite of `scenario` (a name under config/scenarios, a path, or a Scenario) stepped
    every `dt` s (the scenario's rate by default). `reward(previous, current, dt)` of two
    Observations (PowerReward by default). `azimuth_noise_deg`: the start's azimuth drawn
    uniformly within ± this (0: every reset starts the same)."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: str | Scenario = "pumping_cycles", *, dt: float | None = None,
                 reward: Callable | None = None, azimuth_noise_deg: float = 0.0):
        self.scenario = load_scenario(scenario) if not isinstance(scenario, Scenario) else scenario
        self.sim, _ = build(self.scenario)          # the Simulator kite_run flies
        self.dt = dt if dt is not None else 1.0 / self.scenario.rate_hz
        self.sim.warm_up(self.dt)
        self.reward_function = reward if reward is not None else PowerReward()
        self.azimuth_noise = azimuth_noise_deg
        self.observation_space = gym.spaces.Box(OBSERVATION_LOW, OBSERVATION_HIGH,
                                                dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(ACTION),), dtype=np.float32)
        self.limits = self.sim.command_limits

    def inputs(self, action) -> Inputs:
        """The command of an action (action_inputs)."""
        return action_inputs(action, self.limits)

    def action(self, inputs: Inputs) -> np.ndarray:
        """The action of a command (a speed set point): `inputs`' inverse, clipped."""
        if inputs.winch_speed is None:
            raise ValueError("KiteEnv's winch action is a speed set point (got a force)")
        speed = inputs.winch_speed
        winch = speed / self.limits.reel_out if speed >= 0 else speed / self.limits.reel_in
        a = np.array([*(np.array(inputs.deflections) / np.array(self.limits.deflection)), winch])
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    @property
    def state(self) -> KiteState:
        return KiteState.from_observation(self.sim.observation)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.sim.reset(drawn_start(self.scenario.initial, self.np_random, self.azimuth_noise))
        return observe(self.state), self._info()

    def step(self, action):
        previous = self.sim.observation
        current = self.sim.step(self.dt, self.inputs(action))
        reward = float(self.reward_function(previous, current, self.dt))
        terminated = bool(current.crashed or current.failed)
        return observe(self.state), reward, terminated, False, self._info()

    def _info(self) -> dict:
        o = self.sim.observation
        return {"time": o.time, "power": o.power, "tether_force": o.tether_force_ground,
                "crashed": o.crashed, "failed": o.failed}
