import mujoco
import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.handguide import HandGuideEnv
from hrc_gym.envs.pickplace import PickPlaceEnv
from hrc_gym.envs.track import HOME_EE, TrackEnv
from hrc_gym.robot import RobotModel


def test_gripper_command_grasps_lifts_and_releases_a_block():
    up = HOME_EE + np.array([0.0, 0.0, 0.15])
    traj = WaypointTrajectory([Waypoint(0.0, HOME_EE, u=1.0), Waypoint(1.0, HOME_EE, u=1.0), Waypoint(2.0, up, u=0.0)])
    env = PickPlaceEnv(human="still", trajectory=traj, reset_noise_scale=0.0)  # the scene with the blocks
    _, info = env.reset(seed=0)
    ix = env.ix
    # Put block0 between the (closed-commanded) fingers, fingers open.
    b = env.model.body("block0")
    adr = env.model.jnt_qposadr[b.jntadr[0]]
    env.data.qpos[adr : adr + 3] = info["ee_pos"]
    env.data.qpos[ix.finger_qpos] = ix.finger_range[1]
    mujoco.mj_forward(env.model, env.data)
    robot = RobotModel()
    heights, held, fingers = [], [], []
    for _ in range(300):
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        # computed-torque tracking of the waypoint path through the TCP Jacobian (damped LS)
        e = info["p_d"] - info["ee_pos"]
        J = s.J_v
        qdd = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), 100 * e + 20 * (info["v_d"] - info["ee_vel"]))
        tau = s.bias + s.M @ (qdd - 5 * info["qd"])
        _, _, _, _, info = env.step(tau)
        heights.append(env.data.xpos[b.id][2])
        held.append(info["holding_block"])
        fingers.append(info["q_fingers"].max())
    held = np.array(held)
    heights = np.array(heights)
    assert held[:199].all()  # grasped while u = 1 (t < 2 s)
    assert max(fingers[50:199]) < 0.025  # fingers closed on the 4 cm block
    t_release = np.flatnonzero(~held)[0]
    assert 199 <= t_release <= 201  # released when u_d switched to 0 at t = 2 s
    # While held it was lifted 15 cm with the gripper; after release it fell onto the table.
    assert abs(heights[t_release - 1] - up[2]) < 0.03
    assert heights[-1] < 0.05


def test_only_the_scenarios_that_use_blocks_simulate_them():
    # Track/Approach simulate no blocks (no resting contacts: a contactless step has one constraint row).
    track, guide, pick = TrackEnv(human="still"), HandGuideEnv(human="still"), PickPlaceEnv(human="still")
    assert (track.ix.blocks, guide.ix.blocks, pick.ix.blocks) == ((), ("block0",), ("block0", "block1", "block2"))
    assert track.model.neq == 0 and guide.model.neq == 2 and pick.model.neq == 6  # their grasp/handover welds
    track.reset(seed=0)
    track.step(np.zeros(6))
    assert track.data.ncon == 0 and track.data.nefc <= 1
    pick.reset(seed=0)
    pick.step(np.zeros(6))
    assert pick.data.ncon >= 12  # the three blocks resting on the table
