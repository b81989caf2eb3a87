"""TV-ZCBF rows (eqs. 18-24): predicted ḣ = A τ + a - λ h against dh/dt measured in MuJoCo."""
import mujoco
import numpy as np
import pytest

from hrc_gym.robot import RobotModel, names
from hrc_gym.safety import Boundary
from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.geometry import distance_rate, segment_distance
from hrc_gym.safety.tvzcbf import TVZCBFSet
from tests.safety.sim_fd import central_difference, context, rigid_arm, site_state

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])
R_H = 0.05


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def _hand_motion(p0, v0, a0):
    return lambda t: (p0 + v0 * t + 0.5 * a0 * t * t, v0 + a0 * t, a0)


@pytest.mark.parametrize("capsule", names.CAPSULES)
@pytest.mark.parametrize("regime", ["interior", "end"])
def test_predicted_h_dot_matches_simulation(robot, capsule, regime):
    m, d = rigid_arm()
    seed = 17 * names.CAPSULES.index(capsule) + (regime == "end")
    rng = np.random.default_rng(seed)
    q_init, qd_init = Q0 + rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.8, 0.8, 6)
    d.qpos[:6], d.qvel[:6] = q_init, qd_init
    mujoco.mj_forward(m, d)
    k = names.CAPSULES.index(capsule)
    sa, sb = names.capsule_sites(capsule)
    a, b = d.site(sa).xpos.copy(), d.site(sb).xpos.copy()
    r_r = m.geom(names.capsule_geom(capsule)).size[0]
    axis = (b - a) / np.linalg.norm(b - a)
    perp = np.cross(axis, rng.normal(size=3))
    perp /= np.linalg.norm(perp)
    if regime == "interior":
        p0 = a + 0.4 * (b - a) + perp * (r_r + R_H + 0.12)
    else:
        p0 = b + axis * (r_r + R_H + 0.12) + 0.03 * perp
    motion = _hand_motion(p0, rng.uniform(-0.5, 0.5, 3), rng.uniform(-2, 2, 3))
    boundary = Boundary.paper()
    tau = rng.uniform(-0.3, 0.3, 6) * robot.tau_max + robot.gravity(d.qpos[:6])

    def h_measured(m, d, t):
        p, v, _ = motion(t)
        (pa, va), (pb, vb) = site_state(m, d, sa), site_state(m, d, sb)
        sd = segment_distance(p, pa, pb, r_r, R_H)
        vel = distance_rate(sd, v, va, vb)
        return np.array([vel - boundary.v_bar(sd.d), sd.d, float(sd.clamped)])

    def predicted(m, d, t):
        p, v, acc = motion(t)
        rows = TVZCBFSet(boundary, robot.capsule_names, robot.capsule_radii).rows(context(robot, d, p, v, acc, R_H))
        return np.r_[ZeroingBarrier.h_dot(rows, tau, 10.0)[k], rows.info["h"][k]]

    (h_mid, _, clamped), (h_dot_fd, _, _) = central_difference(m, d, tau, h_measured)
    mujoco.mj_resetData(m, d)  # replay the same motion for the prediction at the middle sample
    d.qpos[:6], d.qvel[:6] = q_init, qd_init
    (pred_hdot, pred_h), _ = central_difference(m, d, tau, predicted)
    assert bool(clamped) == (regime == "end")
    assert pred_h == pytest.approx(h_mid, abs=1e-9)
    assert pred_hdot == pytest.approx(h_dot_fd, rel=1e-6, abs=1e-6)
