"""KiteSim/AP2-v0 (kite_sim_ros.gym): registered on import, passes Gymnasium's checker, maps
actions to what the kite and the drive can do and back, starts where a seed says, and pays the
winch's energy: the shipped autopilot, flown through the env, harvests it where a random stick
crashes and pays the penalty."""
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import kite_sim_ros.gym as kite_gym
from kite_sim_ros.control.autopilot import Autopilot
from kite_sim_ros.control.commands import Inputs


@pytest.fixture(scope="module")
def env():
    env = gym.make(kite_gym.ENV_ID)
    yield env
    env.close()


def test_registered_with_a_60_s_time_limit_and_passes_gymnasiums_checker(env):
    assert isinstance(env.unwrapped, kite_gym.KiteEnv)
    assert env.spec.max_episode_steps * env.unwrapped.dt == pytest.approx(60.0)
    check_env(env.unwrapped, skip_render_check=True)


def test_actions_span_the_deflection_limits_and_the_drives_speed_range(env):
    kite = env.unwrapped
    limits = kite.limits
    full = kite.inputs(np.ones(4))
    assert full.deflections == pytest.approx(limits.deflection)
    assert full.winch_speed == pytest.approx(limits.reel_out)
    assert kite.inputs(-np.ones(4)).winch_speed == pytest.approx(-limits.reel_in)
    command = Inputs(0.1, -0.2, 0.05, winch_speed=-3.0)
    back = kite.inputs(kite.action(command))
    assert back.deflections == pytest.approx(command.deflections, abs=1e-6)
    assert back.winch_speed == pytest.approx(command.winch_speed, abs=1e-5)
    with pytest.raises(ValueError):
        kite.action(Inputs(winch_speed=None, winch_force=1000.0))


def test_a_seed_sets_the_start_and_the_observation_is_the_kites_state():
    kite = kite_gym.KiteEnv(azimuth_noise_deg=10.0)
    first, _ = kite.reset(seed=3)
    again, _ = kite.reset(seed=3)
    other, _ = kite.reset(seed=4)
    assert np.array_equal(first, again) and not np.array_equal(first, other)
    names = [name for name, *_ in kite_gym.OBSERVATION]
    state = kite.state
    assert other[names.index("azimuth")] == pytest.approx(state.azimuth, abs=1e-6)
    assert other[names.index("tether_force")] == pytest.approx(1e-3 * state.tether_force, rel=1e-6)
    assert abs(math.degrees(first[names.index("azimuth")] - other[names.index("azimuth")])) < 20


def test_the_autopilot_through_the_env_harvests_the_winchs_energy_and_a_random_stick_crashes(env):
    kite = env.unwrapped
    env.reset(seed=0)
    pilot = Autopilot(kite.scenario.autopilot, kite=kite.sim.kite)
    total, energy, truncated, terminated = 0.0, 0.0, False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(
            kite.action(pilot.step(kite.state, kite.dt).inputs))
        total += reward
        energy += 1e-3 * info["power"] * kite.dt
    assert truncated and not terminated and info["time"] == pytest.approx(60.0)
    assert energy > 10.0                                   # kJ: a minute of the pumping cycle
    # the default reward is the energy in kJ, less its penalties: the autopilot keeps the
    # tension in the band nearly all the time
    assert 0.9 * energy < total <= energy + 1e-9
    env.reset(seed=0)
    env.action_space.seed(0)
    returns, terminated = 0.0, False
    for _ in range(env.spec.max_episode_steps):
        _, reward, terminated, truncated, info = env.step(env.action_space.sample())
        returns += reward
        if terminated or truncated:
            break
    assert terminated and info["crashed"]
    assert returns < total - kite.reward_function.crash_penalty / 2


# --- the vector environment over the batch stepper ------------------------------------------

def test_the_vector_env_is_n_kite_envs_stepped_together_to_the_bit():
    n, steps = 3, 60
    envs = gym.make_vec(kite_gym.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    assert isinstance(envs, kite_gym.KiteVectorEnv) and envs.max_episode_steps == 3000
    singles = [kite_gym.KiteEnv() for _ in range(n)]
    observations, _ = envs.reset(seed=1)
    assert envs.observation_space.contains(observations)
    for k, single in enumerate(singles):
        assert np.array_equal(single.reset(seed=1)[0], observations[k])
    actions = np.random.default_rng(5).uniform(-0.3, 0.3, (steps, n, 4)).astype(np.float32)
    for step in range(steps):
        observations, rewards, terminated, truncated, info = envs.step(actions[step])
        assert envs.observation_space.contains(observations)
        for k, single in enumerate(singles):
            o, r, term, trunc, i = single.step(actions[step, k])
            assert np.array_equal(o, observations[k]) and r == rewards[k]
            assert (term, trunc) == (terminated[k], truncated[k])
            assert i["power"] == info["power"][k] and i["time"] == info["time"][k]
    assert len(set(map(tuple, observations))) == n           # three different flights
    envs.close()


def test_the_vector_env_truncates_and_resets_an_episode_at_the_next_step():
    envs = kite_gym.KiteVectorEnv(2, max_episode_steps=5, azimuth_noise_deg=10.0)
    first, _ = envs.reset(seed=0)
    assert first[0, 1] != first[1, 1]                     # each kite its own start's azimuth
    hold = np.zeros((2, 4), np.float32)
    for step in range(5):
        observations, rewards, terminated, truncated, info = envs.step(hold)
    assert truncated.all() and not terminated.any() and info["time"] == pytest.approx([0.1, 0.1])
    observations, rewards, terminated, truncated, info = envs.step(hold)
    assert (info["time"] == 0.0).all() and (rewards == 0.0).all()     # new starts, no reward
    assert not (truncated.any() or terminated.any())
    assert not np.array_equal(observations, first)      # drawn afresh from the generator
    observations, *_ , info = envs.step(hold)
    assert info["time"] == pytest.approx([0.02, 0.02])
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros(4))
    envs.close()
