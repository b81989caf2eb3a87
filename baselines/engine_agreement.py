"""Report: Pinocchio (RobotModel) vs MuJoCo on the same MJCF at N random states.

    python baselines/engine_agreement.py [--n 200]

Writes baselines/results/engine_agreement.json (max relative differences).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np

from hrc_gym.assets import asset_path
from hrc_gym.robot import RobotModel, names


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200)
    args = ap.parse_args()
    robot = RobotModel()
    m = mujoco.MjModel.from_xml_path(str(asset_path("ur5e.xml")))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    worst = {"M": 0.0, "bias": 0.0, "J_ee": 0.0, "capsule_pos": 0.0, "capsule_jac": 0.0}
    rel = lambda a, b: float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-12))  # noqa: E731
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for _ in range(args.n):
        q, qd = rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2, 2, 6)
        d.qpos[:] = np.r_[q, 0, 0]
        d.qvel[:] = np.r_[qd, 0, 0]
        mujoco.mj_forward(m, d)
        s = robot.compute(q, qd)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        worst["M"] = max(worst["M"], rel(s.M, M[:6, :6]))
        worst["bias"] = max(worst["bias"], rel(s.bias, d.qfrc_bias[:6]))
        mujoco.mj_jacSite(m, d, jp, jr, m.site(names.EE_SITE).id)
        worst["J_ee"] = max(worst["J_ee"], rel(np.r_[s.J_v, s.J_w], np.r_[jp, jr][:, :6]))
        for k, c in enumerate(robot.capsule_names):
            for e, site in enumerate(names.capsule_sites(c)):
                mujoco.mj_jacSite(m, d, jp, jr, m.site(site).id)
                worst["capsule_pos"] = max(worst["capsule_pos"], rel(s.cap_pos[k, e], d.site(site).xpos))
                worst["capsule_jac"] = max(worst["capsule_jac"], rel(s.cap_jac[k, e], jp[:, :6]))
    worst["states"] = args.n
    print(json.dumps(worst, indent=2))
    (Path(__file__).parent / "results" / "engine_agreement.json").write_text(json.dumps(worst, indent=2))


if __name__ == "__main__":
    main()
