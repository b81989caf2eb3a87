"""Benchmark: bare Track-v0 steps/s and the RobotModel.compute cost, in the same run.

    python baselines/bench_env.py [--steps 2000]

Writes baselines/results/bench_env.json. Ratios are against raw ``mj_step`` x frame_skip
(the physics alone), measured in the same process.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import mujoco
import numpy as np

from hrc_gym.envs.track import TrackEnv
from hrc_gym.robot import RobotModel


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    env = TrackEnv()
    _, info = env.reset(seed=0)
    robot = RobotModel()
    tau = robot.gravity(info["q"], info["q_fingers"])
    # physics alone
    m, d = env.model, env.data
    t0 = time.perf_counter()
    for _ in range(args.steps):
        mujoco.mj_step(m, d, nstep=env.frame_skip)
    physics = args.steps / (time.perf_counter() - t0)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(args.steps):
        env.step(tau)
    bare = args.steps / (time.perf_counter() - t0)
    rng = np.random.default_rng(0)
    states = [(rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6)) for _ in range(args.steps)]  # no memo hits
    t0 = time.perf_counter()
    for q, qd in states:
        robot.compute(q, qd)
    compute_us = (time.perf_counter() - t0) / args.steps * 1e6
    res = {
        "physics_only_control_steps_per_s": physics,
        "bare_env_steps_per_s": bare,
        "bare_env_over_physics": bare / physics,
        "robot_model_compute_us": compute_us,
        "frame_skip": env.frame_skip,
    }
    for k, v in res.items():
        print(f"{k:36s} {v:10.2f}")
    out = Path(__file__).parent / "results" / "bench_env.json"
    out.write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
