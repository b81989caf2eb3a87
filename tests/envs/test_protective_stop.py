"""The env's protective stop (envs/protective_stop.py): a joint over its speed limit is flagged,
the arm brakes to standstill ignoring the action, then control returns."""
import gymnasium as gym
import numpy as np

import hrc_gym  # noqa: F401

KICK = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -28.0])  # the light wrist 3 reaches 8.7 rad/s in 10 ms


def test_over_speed_triggers_a_stop_that_brakes_and_releases():
    env = gym.make("hrc_gym/Track-v0")
    _, info = env.reset(seed=0)
    assert info["protective_stop"] == {} and not info["protective_stop_active"]
    _, _, _, _, info = env.step(KICK)
    ev = info["protective_stop"]
    assert ev["joint"] == "joint6" and ev["speed"] > ev["limit"] and abs(ev["limit"] - np.pi) < 1e-8
    assert info["protective_stop_active"]
    speeds = []
    for _ in range(60):  # the kick goes on, but the arm brakes
        _, _, _, _, info = env.step(KICK)
        speeds.append(abs(info["qd"][5]))
    assert speeds[-1] < 0.05 < speeds[0] and np.all(np.diff(speeds) <= 1e-9)
    for _ in range(200):
        _, _, _, _, info = env.step(np.zeros(6))
        if not info["protective_stop_active"]:
            break
    assert not info["protective_stop_active"]  # released after 0.5 s at standstill


def test_disabled_stop_only_flags():
    env = gym.make("hrc_gym/Track-v0", protective_stop=False)
    env.reset(seed=0)
    _, _, _, _, info = env.step(KICK)
    assert info["protective_stop"]["joint"] == "joint6" and not info["protective_stop_active"]


def test_a_stop_in_one_env_of_a_vector_env_stacks():
    """``protective_stop`` has one type ({} or the event), so Gymnasium's vector info merge works
    when one env stops and the other does not (a None/dict mix crashed it)."""
    envs = gym.make_vec("hrc_gym/Track-v0", 2, vectorization_mode="sync")
    envs.reset(seed=0)
    _, _, _, _, info = envs.step(np.stack([KICK, np.zeros(6)]))
    stop = info["protective_stop"]
    assert list(stop["_joint"]) == [True, False] and stop["joint"][0] == "joint6"
    envs.close()
