"""Environment rows (safety/environment.py): the scene is read from the MJCF; predicted ḣ matches MuJoCo."""
import mujoco
import numpy as np
import pytest

from hrc_gym.errors import UnknownNameError
from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.environment import EnvironmentSet, StaticObstacle, StaticScene
from tests.safety.sim_fd import central_difference, context, rigid_arm, site_state

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def test_scene_reads_the_table_top():
    scene = StaticScene.from_mjcf()
    (table,) = scene.obstacles
    assert table.name == "table"
    top = np.flatnonzero(np.isclose(table.normals[:, 2], 1.0))
    assert top.size == 1 and table.offsets[top[0]] == pytest.approx(0.0, abs=1e-12)


def test_unknown_obstacle_and_capsule_raise(tmp_path, robot):
    bad = tmp_path / "s.xml"
    bad.write_text('<mujoco><custom><text name="static_obstacles" data="nope"/></custom>'
                   '<worldbody><geom name="floor" type="plane" size="1 1 .1"/></worldbody></mujoco>')
    with pytest.raises(UnknownNameError, match="nope"):
        StaticScene.from_mjcf(bad)
    with pytest.raises(UnknownNameError, match="elbow"):
        EnvironmentSet(StaticScene(()), robot.capsule_names, robot.capsule_radii, exclude=("elbow",))


@pytest.mark.parametrize("seed", [0, 1])
def test_predicted_h_dot_matches_simulation(robot, seed):
    # a tilted plane as the obstacle, so every end point and every joint enters the rows
    rng = np.random.default_rng(seed)
    nrm = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])
    scene = StaticScene((StaticObstacle("slope", nrm[None, :], np.array([-0.05])),))
    es = EnvironmentSet(scene, robot.capsule_names, robot.capsule_radii, margin=0.01, gamma=5.0, lam=10.0)
    m, d = rigid_arm()
    q_init, qd_init = Q0 + rng.uniform(-0.3, 0.3, 6), rng.uniform(-1.0, 1.0, 6)
    tau = rng.uniform(-0.3, 0.3, 6) * robot.tau_max + robot.gravity(q_init)
    keep = [c for c in robot.capsule_names if c != "shoulder"]

    def measured(m, d, t):
        out = []
        for c in keep:
            r = m.geom(names.capsule_geom(c)).size[0]
            for s in names.capsule_sites(c):
                p, v = site_state(m, d, s)
                out.append(nrm @ v + es.gamma * (nrm @ p + 0.05 - r - es.margin))
        return np.array(out)

    def predicted(m, d, t):
        rows = es.rows(context(robot, d, np.full(3, 5.0), np.zeros(3), np.zeros(3), 0.05))
        return np.r_[ZeroingBarrier.h_dot(rows, tau, es.lam), rows.info["h"]]

    d.qpos[:6], d.qvel[:6] = q_init, qd_init
    h_mid, h_dot_fd = central_difference(m, d, tau, measured)
    mujoco.mj_resetData(m, d)
    d.qpos[:6], d.qvel[:6] = q_init, qd_init
    pred, _ = central_difference(m, d, tau, predicted)
    k = h_mid.shape[0]
    assert k == 2 * len(keep) and es.labels[0] == "slope:upper_arm_a"
    np.testing.assert_allclose(pred[k:], h_mid, atol=1e-9)
    np.testing.assert_allclose(pred[:k], h_dot_fd, rtol=1e-6, atol=1e-5)


def test_clearance_above_the_table_is_the_height_over_its_top(robot):
    # above the table the face of largest clearance is its top (z = 0)
    scene = StaticScene.from_mjcf()
    es = EnvironmentSet(scene, robot.capsule_names, robot.capsule_radii, margin=0.0)
    m, d = rigid_arm()
    d.qpos[:6] = Q0
    mujoco.mj_forward(m, d)
    ctx = context(robot, d, np.full(3, 5.0), np.zeros(3), np.zeros(3), 0.05)
    h1 = es.clearance(ctx)
    i = es.labels.index("table:gripper_b")
    p = d.site("gripper_b").xpos
    assert h1[i] == pytest.approx(p[2] - 0.05, abs=1e-9)  # above the table: its top face
