"""KiteVectorEnv: N kites of a scenario as one Gymnasium vector environment over the batch
stepper (sim/batch.py): one compiled, GIL-free solver call per thread and step for all kites,
observations and rewards from the batch's compiled state rows, no Observation objects on the
way. Each kite is the KiteEnv of the same scenario (docs/gym.md): the same observation, action
and reward, to the bit (tested). An ended episode is reset at the next step (Gymnasium's
next-step autoreset): that step's action is ignored for it, and it returns the new start with
reward 0."""
from __future__ import annotations

from typing import Callable

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..control.commands import CommandLimits
from ..sim.batch import BatchSimulator, KitesView
from ..sim.runner import build
from ..sim.scenario import Scenario, load_scenario
from .env import (ACTION, OBSERVATION_HIGH, OBSERVATION_LOW, PowerReward, action_inputs,
                  drawn_start, observation_vector)


def observations(view: KitesView) -> np.ndarray:
    """(N, len(OBSERVATION)) float32 of the kites' state columns (env.observation_vector)."""
    return observation_vector(view.elevation, view.azimuth, view.course, view.bank,
                              view.airspeed, view.angle_of_attack, view.sideslip, view.p, view.q,
                              view.r, view.tether_force_ground, view.tether_length,
                              view.reel_out_speed)


class KiteVectorEnv(VectorEnv):
    """`num_envs` kites of `scenario` (a name, a path or a Scenario), stepped every `dt` s (the
    scenario's rate by default) on `threads` threads (default: sim/batch.py's default_threads);
    episodes truncated after `max_episode_steps` (None: never). `reward(previous, current, dt)`
    of two KitesViews ((N,) columns; PowerReward by default); `azimuth_noise_deg` as KiteEnv's,
    drawn per kite."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 8, scenario: str | Scenario = "pumping_cycles", *,
                 dt: float | None = None, reward: Callable | None = None,
                 azimuth_noise_deg: float = 0.0, max_episode_steps: int | None = 3000,
                 threads: int | None = None):
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1 (got {num_envs})")
        self.scenario = load_scenario(scenario) if not isinstance(scenario, Scenario) else scenario
        self.num_envs = num_envs
        simulators = [build(self.scenario)[0] for _ in range(num_envs)]
        self.dt = dt if dt is not None else 1.0 / self.scenario.rate_hz
        simulators[0].warm_up(self.dt)                  # compiled (or loaded) once for all
        self.batch = BatchSimulator(simulators, threads=threads)
        self.limits: CommandLimits = simulators[0].command_limits
        self.reward_function = reward if reward is not None else PowerReward()
        self.azimuth_noise = azimuth_noise_deg
        self.max_episode_steps = max_episode_steps
        self.single_observation_space = gym.spaces.Box(OBSERVATION_LOW, OBSERVATION_HIGH,
                                                       dtype=np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (len(ACTION),), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._elapsed = np.zeros(num_envs, np.int64)
        self._autoreset = np.zeros(num_envs, np.bool_)

    def _start(self, k: int) -> None:
        self.batch.reset_kite(k, drawn_start(self.scenario.initial, self.np_random,
                                             self.azimuth_noise))
        self._elapsed[k] = 0

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        for k in range(self.num_envs):
            self._start(k)
        self._autoreset[:] = False
        view = self.batch.view()
        return observations(view), self._info(view)

    def step(self, actions):
        actions = np.asarray(actions, float)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have the shape {self.action_space.shape} "
                             f"(got {actions.shape})")
        resetting = self._autoreset.copy()
        for k in np.flatnonzero(resetting):
            self._start(k)
        previous = self.batch.view()
        self.batch.step(self.dt, [action_inputs(a, self.limits) for a in actions],
                        only=~resetting)
        current = self.batch.view()
        self._elapsed[~resetting] += 1
        reward = np.asarray(self.reward_function(previous, current, self.dt), float)
        terminated = np.logical_or(current.crashed, current.failed)
        truncated = (np.zeros(self.num_envs, np.bool_) if self.max_episode_steps is None
                     else self._elapsed >= self.max_episode_steps) & ~terminated
        reward = np.where(resetting, 0.0, reward)
        terminated[resetting], truncated[resetting] = False, False
        self._autoreset = terminated | truncated
        return observations(current), reward, terminated, truncated, self._info(current)

    def _info(self, view: KitesView) -> dict:
        return {"time": view.time, "power": view.power, "tether_force": view.tether_force_ground,
                "crashed": view.crashed, "failed": view.failed}

    def close(self, **kwargs):
        self.batch.close()
        super().close(**kwargs)
