"""Gymnasium environments of the simulator (docs/gym.md). Importing this registers
KiteSim/AP2-v0: the AP2 of the pumping-cycle scenario, 60 s episodes at 50 Hz.

    import gymnasium as gym
    import kite_sim_ros.gym
    env = gym.make("KiteSim/AP2-v0")
    envs = gym.make_vec("KiteSim/AP2-v0", num_envs=8, vectorization_mode="vector_entry_point")
"""
import gymnasium

from .env import ACTION, OBSERVATION, KiteEnv, PowerReward, observe
from .vector_env import KiteVectorEnv

ENV_ID = "KiteSim/AP2-v0"
EPISODE_STEPS = 3000                     # 60 s at the scenario's 50 Hz

if ENV_ID not in gymnasium.registry:
    # gym.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point"): the batch
    gymnasium.register(id=ENV_ID, entry_point="kite_sim_ros.gym.env:KiteEnv",
                       vector_entry_point="kite_sim_ros.gym.vector_env:KiteVectorEnv",
                       max_episode_steps=EPISODE_STEPS, kwargs={"scenario": "pumping_cycles"})

__all__ = ["ACTION", "ENV_ID", "EPISODE_STEPS", "OBSERVATION", "KiteEnv", "KiteVectorEnv",
           "PowerReward", "observe"]
