"""Eq. (11) for the UR5e: the workspace-conservative braking acceleration a_b.

    python baselines/braking_acceleration.py

For a few joint-acceleration limits q̈_max, the minimum over the table workspace box of
‖J_v(q)‖ ‖q̈_max‖ (``hrc_gym.safety.braking``). Writes baselines/results/braking_acceleration.json.
The suite keeps the paper's a_b = 0.18 m/s² as its default; this shows what eq. (11) gives.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hrc_gym.robot import RobotModel
from hrc_gym.safety.braking import WORKSPACE_MAX, WORKSPACE_MIN, robot_braking_acceleration


def main() -> None:
    robot = RobotModel()
    cases = {
        "1 rad/s² per joint": np.full(6, 1.0),
        "UR default joint acceleration 1.4 rad/s²": np.full(6, 1.4),
        "0.5 rad/s² per joint": np.full(6, 0.5),
    }
    out = {"workspace_min": WORKSPACE_MIN.tolist(), "workspace_max": WORKSPACE_MAX.tolist(), "paper_a_b": 0.18, "cases": {}}
    for name, qdd in cases.items():
        a_b = robot_braking_acceleration(robot, qdd, n_samples=4000, seed=0)
        out["cases"][name] = {"qdd_max": qdd.tolist(), "a_b": a_b, "min_J_norm": a_b / float(np.linalg.norm(qdd))}
        print(f"{name:42s} a_b = {a_b:.3f} m/s²  (min ‖J_v‖ = {a_b / np.linalg.norm(qdd):.3f} m)")
    path = Path(__file__).parent / "results" / "braking_acceleration.json"
    path.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
