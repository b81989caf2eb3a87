"""Hard rows in simulation: a hand chasing the arm at 2 m/s never drives a joint over its speed
limit nor a capsule into the table, for every filter; the README's TV-ZCBF example keeps the
fingers off the table; position limits hold; a trap is flagged."""
import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.control import UnifiedTaskController
from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.hard_set import HardRows
from hrc_gym.wrappers import NoFilter

QD_MAX = np.pi


def _table_distance(env) -> float:
    """MuJoCo's signed distance to the table of the nearest link capsule (not the base-mounted
    shoulder, nor the gripper's hand-safety envelope) and of every geom of the gripper itself
    (body, fingers, pads)."""
    m, d = env.unwrapped.model, env.unwrapped.data
    t = m.geom("table").id
    geoms = [m.geom(names.capsule_geom(c)).id for c in names.CAPSULES[1:-1]]
    bodies = {m.body(b).id for b in ("gripper", "finger_left", "finger_right")}
    geoms += [g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies]
    return min(mujoco.mj_geomDistance(m, d, g, t, 1.0, None) for g in geoms)


def _run(filter_name, human, steps):
    ctrl = UnifiedTaskController()
    env = gym.make("hrc_gym/Track-v0", safety_filter=filter_name, filter_kwargs={"controller": ctrl}, human=human)
    _, info = env.reset(seed=0)
    out = []
    for _ in range(steps):
        _, _, term, _, info = env.step(ctrl(info))
        assert not term
        out.append((info, _table_distance(env)))
    env.close()
    return out


@pytest.mark.parametrize("filter_name", ["tvzcbf", "ssm", "none"])
@pytest.mark.parametrize("link", ["gripper", "forearm"])
def test_chasing_hand_at_2_m_s_keeps_speed_and_table_limits(filter_name, link):
    steps = _run(filter_name, ("approach", {"link": link, "speed": 2.0}), 250)
    qd = np.array([float(np.abs(i["qd"]).max()) for i, _ in steps])
    over = np.flatnonzero(qd >= QD_MAX)
    # The robot never gets there by itself (measured: <= 3.006 rad/s; rows at 0.95 π = 2.985).
    # Only a hand's impact can shove a joint over its limit (method I, forearm: 341 N, joint 5 at
    # 5.1 rad/s): then the env's protective stop flags it and brakes the arm.
    if over.size:
        assert steps[over[0]][0]["contact_force"] > 0.0
        assert all(steps[k][0]["protective_stop"] for k in over)
    assert min(dist for _, dist in steps) > 0.0
    for i, _ in steps:
        assert i["filter_hard_slack"] < 1e-6 or i["filter_status"] != "optimal"
        if i["filter_trapped"]:  # Remark 2: a human row and a hard row named
            assert i["filter_status"] == "relaxed"
            rows = i["filter_trapped_rows"]
            assert any(":" in r for r in rows) and any(":" not in r for r in rows)


def test_readme_example_keeps_the_fingers_off_the_table():
    # README "Safety filters": hand approaching wrist_2 at 0.6 m/s; before: fingers on the table
    # for 42 steps, the arm at 6.3 rad/s
    steps = _run("tvzcbf", ("approach", {"link": "wrist_2", "speed": 0.6}), 500)
    assert min(dist for _, dist in steps) > 0.0
    assert max(float(np.abs(i["qd"]).max()) for i, _ in steps) < QD_MAX
    assert sum(i["cost"] for i, _ in steps) == 0


def test_position_limits_hold_under_a_pushing_nominal():
    # the nominal: gravity compensation and a stiff joint PD to an elbow target beyond +π
    robot = RobotModel()
    env = NoFilter(gym.make("hrc_gym/Track-v0").unwrapped, robot=robot, objective="joint",
                   hard_rows=HardRows(environment=False))
    _, info = env.reset(seed=0)
    target = info["q"].copy()
    target[2] = 4.0
    q3 = []
    for _ in range(300):
        tau = robot.gravity(info["q"]) + 200.0 * (target - info["q"]) - 20.0 * info["qd"]
        _, _, _, _, info = env.step(tau)
        q3.append(info["q"][2])
        assert info["protective_stop"] == {}
    assert max(q3) <= robot.q_max[2] - 0.05 + 0.01  # the 0.05 rad margin, up to the zero-order hold
    assert max(q3) > robot.q_max[2] - 0.2  # it did get there


def test_hand_pressing_the_gripper_onto_the_table_is_flagged_and_the_table_rows_hold():
    # Remark 2 with the table: the gripper held 10 cm over the table, a hand comes down on it at
    # 1 m/s. The table rows hold throughout; the press is flagged as the trap it is (measured: 64
    # relaxed steps, every one trapped — the human rows alone are feasible, not with the hard
    # rows —, 62 of them naming a table row, the other 2 the joint-speed rows; 3 steps above the
    # limit, all human-caused). Before the base-fixed shoulder's rows left the QP
    # (Rows.controllable) its rows, infeasible for every torque under the pressing hand's
    # acceleration, hid the trap: 85 relaxed steps, none reported as trapped.
    from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory

    ctrl = UnifiedTaskController()
    traj = WaypointTrajectory([Waypoint(0.0, np.array([0.45, 0.0, 0.30])), Waypoint(1.0, np.array([0.45, 0.0, 0.10]))])
    env = gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"controller": ctrl}, trajectory=traj,
                   hand_start=[0.45, 0.0, 0.75], hand_start_noise=0.0, reset_noise_scale=0.0,
                   human=("approach", {"link": "gripper", "speed": 1.0, "start_time": 1.5}))
    _, info = env.reset(seed=0)
    trapped, dist, relaxed, robot_cost, hard_slack = [], [], 0, 0.0, 0.0
    for _ in range(400):
        _, _, _, _, info = env.step(ctrl(info))
        dist.append(_table_distance(env))
        relaxed += info["filter_status"] != "optimal"
        robot_cost += info["cost_robot"]
        hard_slack = max(hard_slack, info["filter_hard_slack"])
        if info["filter_trapped"]:
            trapped.append(info["filter_trapped_rows"])
    assert hard_slack < 1e-9  # the table rows hold in every QP
    # In MuJoCo a finger pad may graze the table: since the relaxed QP lets the EE orientation
    # yield first (qp/relax.py), the escaping gripper tilts, and an open finger's pad reaches beyond
    # the rows' 4 cm sphere-swept segment (measured: -0.12 mm; +5.6 mm with the orientation held)
    assert min(dist) > -0.5e-3
    assert relaxed > 0 and robot_cost == 0.0
    hard = ("table:", "qd_lim:", "q_lim:")
    assert trapped and all(any(r.startswith(hard) for r in rows) for rows in trapped)  # a trap names its hard rows
    assert sum(any(r.startswith("table:") for r in rows) for rows in trapped) >= 0.9 * len(trapped)  # mostly the table
