"""The unified task controller (eqs. 25-28, 32) in simulation."""
import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.envs.track import HOME_EE
from hrc_gym.errors import UnknownNameError
from hrc_gym.human import Guide, Handover


def _run(human, steps, ctrl, u=0.0):
    env = gym.make(
        "hrc_gym/Track-v0",
        trajectory=WaypointTrajectory([Waypoint(0.0, HOME_EE, u=u)]),
        human=human,
        hand_start=list(HOME_EE + np.array([0.0, 0.25, 0.05])),
        hand_start_noise=0.0,
    )
    _, info = env.reset(seed=0)
    out = []
    for _ in range(steps):
        _, _, _, _, info = env.step(ctrl(info))
        out.append((info, ctrl.mode))
    env.close()
    return out


def test_contactless_tracking_holds_the_pose():
    ctrl = UnifiedTaskController()
    out = _run("still", 200, ctrl)
    info = out[-1][0]
    assert np.linalg.norm(info["ee_pos"] - HOME_EE) < 0.01
    assert all(m == 0 for _, m in out)
    assert all(i["F_h"].sum() == 0 for i, _ in out)


def test_hand_guiding_reaches_the_humans_goal_then_returns_to_contactless():
    p_g = HOME_EE + np.array([0.0, 0.12, 0.08])
    ctrl = UnifiedTaskController(eps_F_exit=0.3)
    out = _run(Guide(goal=p_g, K_hp=200.0, start_time=0.5), 1000, ctrl)
    modes = np.array([m for _, m in out])
    assert modes.max() == 1 and modes[-1] == 0  # physical mode entered (eq. 27) and left
    final = out[-1][0]
    assert np.linalg.norm(final["ee_pos"] - p_g) < 0.02  # Theorem 2 (with the dead zone removed)
    assert not final["hand_holding"]  # the human let go; the re-planned task holds p_g


def test_handover_twist_opens_the_gripper():
    ctrl = UnifiedTaskController()
    out = _run(Handover(torque=1.0, start_time=0.5), 400, ctrl, u=1.0)
    T = np.array([np.linalg.norm(i["T_h"]) for i, _ in out])
    u = np.array([i["gripper_u"] for i, _ in out])
    assert u[0] == 1.0 and T.max() >= 0.6
    first_twist = int(np.argmax(T >= 0.6))
    assert (u[first_twist + 1 :] == 0.0).all()  # opened on ‖T_h‖ >= ε_T and stays open (latched)


def test_bad_replan_mode():
    with pytest.raises(UnknownNameError, match="offset"):
        UnifiedTaskController(replan="teleport")
    with pytest.raises(ValueError, match="eps_F_exit"):
        UnifiedTaskController(eps_F_exit=5.0)
