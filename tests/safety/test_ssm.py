"""SSM set (method II): separation from the pair kernel, the polytope's inner bound, and
its rows' predicted ḣ against MuJoCo."""
import mujoco
import numpy as np
import pytest

from hrc_gym.robot import RobotModel, names
from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.context import HumanSpheres, SafetyContext
from hrc_gym.safety.geometry import distance_rate, segment_distance
from hrc_gym.safety.ssm import CIRCUMRADIUS, DIRECTIONS, SSMSet
from tests.safety.sim_fd import central_difference, rigid_arm, site_state

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def test_min_distance_is_the_closest_pair_over_every_capsule_and_sphere(robot):
    rng = np.random.default_rng(0)
    ssm = SSMSet(robot.capsule_radii)
    for _ in range(20):
        s = robot.compute(Q0 + rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6))
        p, v, r = rng.uniform(-0.6, 0.6, (2, 3)) + [0.3, 0, 0.4], rng.uniform(-1, 1, (2, 3)), np.array([0.05, 0.07])
        ctx = SafetyContext.build(s, np.zeros(3), np.zeros(3), HumanSpheres(p, v, np.zeros((2, 3)), r))
        sd, k, j = min(((segment_distance(p[j], *s.cap_pos[k], robot.capsule_radii[k], r[j]), k, j)
                        for k in range(robot.n_capsules) for j in range(2)), key=lambda x: x[0].d)
        d, d_dot = ssm.min_distance(ctx)
        assert d == pytest.approx(sd.d, abs=1e-12)
        assert d_dot == pytest.approx(distance_rate(sd, v[j], *s.cap_vel[k]), abs=1e-12)


def test_polytope_lies_inside_the_speed_ball():
    """``u_kᵀ v <= 1/c`` for all 26 directions implies ``‖v‖ <= 1``: along any direction w the
    polytope's boundary is at ``1 / (c max_k u_kᵀ w) <= 1``."""
    w = np.random.default_rng(1).normal(size=(20000, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    reach = 1.0 / (CIRCUMRADIUS * (w @ DIRECTIONS.T).max(axis=1))
    assert reach.max() <= 1.0 + 1e-12 and reach.min() > 0.8


@pytest.mark.parametrize("form", ["polytope", "norm"])
def test_predicted_h_dot_matches_simulation_on_the_ramp(robot, form):
    m, d = rigid_arm()
    rng = np.random.default_rng(3)
    q0, qd0 = Q0 + rng.uniform(-0.2, 0.2, 6), rng.uniform(-0.5, 0.5, 6)
    d.qpos[:6], d.qvel[:6] = q0, qd0
    mujoco.mj_forward(m, d)
    hand_p0 = d.site(names.EE_SITE).xpos + [0.0, 0.35, 0.05]  # on the ramp: 0.2 < d < 0.7
    hand_v = np.array([0.0, -0.3, 0.1])
    ssm = SSMSet(robot.capsule_radii, form=form)
    tau = rng.uniform(-0.2, 0.2, 6) * robot.tau_max + robot.gravity(q0)

    def ctx_at(d, t):
        s = robot.compute(d.qpos[:6].copy(), d.qvel[:6].copy())
        return SafetyContext.build(s, np.zeros(3), np.zeros(3), HumanSpheres.one(hand_p0 + hand_v * t, hand_v, np.zeros(3), 0.05))

    def measured(m, d, t):  # h from MuJoCo's EE velocity and the separation of the sites
        _, v_e = site_state(m, d, names.EE_SITE)
        v_lim = float(ssm.speed_limit(ssm.min_distance(ctx_at(d, t))[0])[0])
        if form == "norm":
            return np.array([0.5 * (v_lim**2 - v_e @ v_e)])
        return v_lim / CIRCUMRADIUS - DIRECTIONS @ v_e

    def predicted(m, d, t):
        rows = ssm.rows(ctx_at(d, t))
        return ZeroingBarrier.h_dot(rows, tau, ssm.lam)

    (_, h_dot_fd) = central_difference(m, d, tau, measured)
    mujoco.mj_resetData(m, d)
    d.qpos[:6], d.qvel[:6] = q0, qd0
    (pred, _) = central_difference(m, d, tau, predicted)
    dist = ssm.min_distance(ctx_at(d, 0.0))[0]
    assert 0.2 < dist < 0.7
    np.testing.assert_allclose(pred, h_dot_fd, rtol=1e-5, atol=1e-5)


def test_speed_limit_scalar_path_equals_the_vectorised_one():
    ssm = SSMSet(np.full(7, 0.05), v_max=0.5, d_full=0.7, d_stop=0.2)
    d = np.linspace(-0.1, 1.0, 1101)
    v, s = ssm.speed_limit(d)
    for i in range(0, d.size, 7):
        vi, si = ssm.speed_limit(float(d[i]))
        assert vi == pytest.approx(v[i], abs=1e-15) and si == s[i]
    assert v.min() == 0.0 and v.max() == 0.5
