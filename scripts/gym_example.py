"""KiteSim/AP2-v0 through the Gymnasium interface (docs/gym.md): a random policy, the neutral
one (surfaces centred, drum held) and the shipped autopilot, each for one episode; their
returns, the energy the winch took in, and how each episode ended. Then the random policy on
--kites kites at once through the vector environment over the batch stepper (KiteVectorEnv),
until every kite's first episode has ended: their returns and the steps per second.

    python scripts/gym_example.py [--seconds 60] [--seed 0] [--kites 8]
"""
from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np

import kite_sim_ros.gym  # noqa: F401  (registers KiteSim/AP2-v0)
from kite_sim_ros.control.autopilot import Autopilot


def episode(env, policy, seed: int) -> dict:
    """Run `policy(observation) -> action` for one episode; its return and what it harvested."""
    observation, info = env.reset(seed=seed)
    total, energy, steps = 0.0, 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated):
        observation, reward, terminated, truncated, info = env.step(policy(observation))
        total += reward
        energy += info["power"] * env.unwrapped.dt
        steps += 1
    ended = "crashed" if info["crashed"] else "failed" if info["failed"] else "time limit"
    return {"return": total, "energy_kJ": 1e-3 * energy, "seconds": info["time"],
            "ended": ended, "steps": steps}


def autopilot_policy(env):
    """The shipped autopilot (control/autopilot.py) answering the env's own state."""
    kite = env.unwrapped
    pilot = Autopilot(kite.scenario.autopilot, kite=kite.sim.kite)

    def policy(_observation):
        return kite.action(pilot.step(kite.state, kite.dt).inputs)
    return policy


def vector_episodes(kites: int, seconds: float, seed: int) -> tuple[np.ndarray, float]:
    """Each kite's first-episode return under the random policy, and the kite-steps per second."""
    envs = gym.make_vec("KiteSim/AP2-v0", num_envs=kites, vectorization_mode="vector_entry_point",
                        max_episode_steps=int(round(seconds * 50.0)))
    envs.action_space.seed(seed)
    envs.reset(seed=seed)
    returns, done, steps = np.zeros(kites), np.zeros(kites, bool), 0
    began = time.perf_counter()
    while not done.all():
        _, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
        returns += np.where(done, 0.0, reward)
        done |= terminated | truncated
        steps += 1
    rate = kites * steps / (time.perf_counter() - began)
    envs.close()
    return returns, rate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="the episode's length, s")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--kites", type=int, default=8, help="kites of the vector env (0: none)")
    args = parser.parse_args(argv)
    env = gym.make("KiteSim/AP2-v0",
                   max_episode_steps=int(round(args.seconds * 50.0)))
    env.action_space.seed(args.seed)
    policies = {"random": lambda _obs: env.action_space.sample(),
                "neutral": lambda _obs: np.zeros(4, np.float32),
                "autopilot": autopilot_policy(env)}
    print(f"{'policy':10s} {'return':>9s} {'energy kJ':>10s} {'flown s':>8s}  ended")
    for name, policy in policies.items():
        r = episode(env, policy, args.seed)
        print(f"{name:10s} {r['return']:9.1f} {r['energy_kJ']:10.1f} {r['seconds']:8.1f}  "
              f"{r['ended']}", flush=True)
    if args.kites > 0:
        returns, rate = vector_episodes(args.kites, args.seconds, args.seed)
        print(f"random on {args.kites} kites (KiteVectorEnv): returns "
              f"{', '.join(f'{r:.1f}' for r in returns)}; {rate:.0f} kite-steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
