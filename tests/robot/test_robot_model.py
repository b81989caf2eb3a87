"""Pinocchio (RobotModel) against MuJoCo on the same MJCF, and J̇q̇ against finite differences."""
import mujoco
import numpy as np
import pytest

from hrc_gym.assets import asset_path
from hrc_gym.robot import RobotModel, names

RTOL = 1e-9


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


@pytest.fixture(scope="module")
def mj():
    m = mujoco.MjModel.from_xml_path(str(asset_path("ur5e.xml")))
    return m, mujoco.MjData(m)


def _states(n, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform(-np.pi, np.pi, 6)
        qd = rng.uniform(-2.0, 2.0, 6)
        qf = rng.uniform(0.0, 0.04, 2)
        qdf = rng.uniform(-0.1, 0.1, 2)
        yield q, qd, qf, qdf


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-12)


def test_dynamics_agree_with_mujoco_at_50_random_states(robot, mj):
    m, d = mj
    worst = {}
    for q, qd, qf, qdf in _states(50):
        d.qpos[:] = np.r_[q, qf]
        d.qvel[:] = np.r_[qd, qdf]
        mujoco.mj_forward(m, d)
        s = robot.compute(q, qd, qf, qdf)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        checks = {"M": (s.M, M[:6, :6]), "bias": (s.bias, d.qfrc_bias[:6])}
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, jr, m.site(names.EE_SITE).id)
        checks["J_v"] = (s.J_v, jp[:, :6].copy())
        checks["J_w"] = (s.J_w, jr[:, :6].copy())
        checks["ee_pos"] = (s.ee_pos, d.site(names.EE_SITE).xpos)
        checks["ee_rot"] = (s.ee_rot, d.site(names.EE_SITE).xmat.reshape(3, 3))
        for k, c in enumerate(robot.capsule_names):
            for e, site in enumerate(names.capsule_sites(c)):
                mujoco.mj_jacSite(m, d, jp, jr, m.site(site).id)
                checks[f"{site}_pos"] = (s.cap_pos[k, e], d.site(site).xpos)
                checks[f"{site}_jac"] = (s.cap_jac[k, e], jp[:, :6].copy())
                checks[f"{site}_vel"] = (s.cap_vel[k, e], jp[:, :6] @ qd + jp[:, 6:] @ qdf)
        for key, (a, b) in checks.items():
            worst[key] = max(worst.get(key, 0.0), _rel(a, b))
    bad = {k: v for k, v in worst.items() if v > RTOL}
    assert not bad, bad


def test_gravity_agrees_with_mujoco(robot, mj):
    m, d = mj
    for q, _, qf, _ in _states(10, seed=1):
        d.qpos[:] = np.r_[q, qf]
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        assert _rel(robot.gravity(q, qf), d.qfrc_bias[:6]) < RTOL


def test_damping_and_armature_from_the_file(robot, mj):
    m, _ = mj
    np.testing.assert_array_equal(robot.damping, m.dof_damping[:6])
    np.testing.assert_array_equal(robot.model.armature[:6], m.dof_armature[:6])
    np.testing.assert_array_equal(robot.tau_max, [150, 150, 150, 28, 28, 28])


def _all_points(robot, s):
    pts = [s.ee_pos] + [s.cap_pos[k, e] for k in range(robot.n_capsules) for e in range(2)]
    jac = [s.J_v] + [s.cap_jac[k, e] for k in range(robot.n_capsules) for e in range(2)]
    dJdq = [s.ee_dJdq_v] + [s.cap_dJdq[k, e] for k in range(robot.n_capsules) for e in range(2)]
    return np.array(pts), np.array(jac), np.array(dJdq)


def test_dJdq_matches_directional_finite_difference(robot):
    h = 1e-6
    for q, qd, _, _ in _states(20, seed=2):
        s = robot.compute(q, qd)
        _, _, dJdq = _all_points(robot, s)
        _, Jp, _ = _all_points(robot, robot.compute(q + h * qd, qd))
        _, Jm, _ = _all_points(robot, robot.compute(q - h * qd, qd))
        fd = np.einsum("kij,j->ki", (Jp - Jm) / (2 * h), qd)
        np.testing.assert_allclose(dJdq, fd, rtol=1e-6, atol=1e-6)
        # angular part of the EE
        Jw_fd = (robot.compute(q + h * qd, qd).J_w - robot.compute(q - h * qd, qd).J_w) / (2 * h)
        np.testing.assert_allclose(s.ee_dJdq_w, Jw_fd @ qd, rtol=1e-6, atol=1e-6)


def test_dJdq_along_simulated_motion(robot, mj):
    """Point acceleration from finite differences of simulated velocities = J q̈ + J̇ q̇."""
    m, d = mj
    mujoco.mj_resetData(m, d)
    d.qpos[:6] = [0.3, -1.5, 1.6, -1.4, -1.2, 0.4]
    d.qvel[:6] = [0.8, -0.6, 1.0, 1.2, -0.9, 1.5]
    m.opt.timestep = 1e-4
    rng = np.random.default_rng(3)
    tau = rng.uniform(-5, 5, 6)
    vel = []
    for _ in range(3):
        d.ctrl[:6] = tau
        mujoco.mj_forward(m, d)
        s = robot.compute(d.qpos[:6].copy(), d.qvel[:6].copy(), d.qpos[6:8].copy(), d.qvel[6:8].copy())
        vel.append((s, d.qvel[:6].copy()))
        mujoco.mj_step(m, d)
    (s0, v0), (s1, v1), (s2, v2) = vel
    h = m.opt.timestep
    qdd = (v2 - v0) / (2 * h)
    p0, _, _ = _all_points(robot, s0)
    pts_v = [np.r_[[x.ee_vel], x.cap_vel.reshape(-1, 3)] for x in (s0, s1, s2)]
    acc_fd = (pts_v[2] - pts_v[0]) / (2 * h)
    _, J1, dJdq1 = _all_points(robot, s1)
    pred = np.einsum("kij,j->ki", J1, qdd) + dJdq1
    np.testing.assert_allclose(pred, acc_fd, rtol=1e-4, atol=2e-4)


def test_effective_mass_is_positive_and_bounded(robot):
    s = robot.compute(np.array([-0.3, -1.7, 1.8, -1.7, -1.57, -1.87]), np.zeros(6))
    m_r = robot.effective_mass(s, s.J_v, np.array([0.0, 1.0, 0.0]))
    assert 0.5 < m_r < 30.0


def test_bad_shapes_raise(robot):
    with pytest.raises(ValueError, match="shape"):
        robot.compute(np.zeros(5), np.zeros(6))


def test_inverse_inertia_and_free_acceleration_agree_with_mujoco(robot, mj):
    """``M^-1`` (compiled Cholesky) and ``q̈_free = -M^-1 (C q̇ + G + D q̇)`` against MuJoCo's
    forward dynamics at zero torque (fingers at rest, so the finger coupling vanishes)."""
    m, d = mj
    for q, qd, qf, _ in _states(10, seed=4):
        d.qpos[:] = np.r_[q, qf]
        d.qvel[:] = np.r_[qd, 0.0, 0.0]
        d.ctrl[:] = 0.0
        mujoco.mj_forward(m, d)
        s = robot.compute(q, qd, qf, np.zeros(2))
        np.testing.assert_allclose(s.Minv @ s.M, np.eye(6), atol=1e-10)
        np.testing.assert_allclose(s.Minv, s.Minv.T, atol=1e-12)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        qdd = np.linalg.solve(M[:6, :6], -(d.qfrc_bias[:6] + m.dof_damping[:6] * qd))
        np.testing.assert_allclose(s.qdd_free, qdd, rtol=1e-9, atol=1e-9)


def test_compiled_joint_placements_match_pinocchio(robot):
    import pinocchio as pin

    from hrc_gym.robot.arm_kernel import joint_placements

    data = robot.model.createData()
    R, o = np.empty((6, 3, 3)), np.empty((6, 3))
    for q, _, qf, _ in _states(20, seed=5):
        pin.forwardKinematics(robot.model, data, np.r_[q, qf])
        joint_placements(q, robot._parent, robot._R0, robot._t0, robot._axis, R, o)
        for j in range(6):
            np.testing.assert_allclose(R[j], data.oMi[j + 1].rotation, atol=1e-13)
            np.testing.assert_allclose(o[j], data.oMi[j + 1].translation, atol=1e-13)


def test_repeated_state_is_memoised_and_fresh_states_do_not_alias(robot):
    q, qd = np.array([0.1, -1.2, 1.3, -1.1, -1.5, 0.2]), np.array([0.3, -0.2, 0.1, 0.4, -0.5, 0.6])
    s1 = robot.compute(q, qd)
    assert robot.compute(q.copy(), qd.copy()) is s1
    M1 = s1.M.copy()
    s2 = robot.compute(q + 0.1, qd)
    assert s2 is not s1 and not np.shares_memory(s1.M, s2.M)
    np.testing.assert_array_equal(s1.M, M1)  # the earlier state is untouched


def test_point_jacobian_rate_and_mass_matrix_rate_match_central_difference(robot):
    """``cap_djac`` = d/dt cap_jac and ``mass_matrix_rate`` = d/dt M along (q̇, q̇_f), by a
    central difference of the model itself (error ~ h²)."""
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-np.pi, np.pi, 6), rng.uniform(-1.5, 1.5, 6)
    qf, qdf = rng.uniform(0.0, 0.04, robot.n_extra), rng.uniform(-0.3, 0.3, robot.n_extra)
    s = robot.compute(q, qd, qf, qdf)
    cap_djac, M_dot = s.cap_djac.copy(), robot.mass_matrix_rate(s).copy()
    h = 1e-6
    p = robot.compute(q + h * qd, qd, qf + h * qdf, qdf)
    jp, Mp = p.cap_jac.copy(), p.M.copy()
    m = robot.compute(q - h * qd, qd, qf - h * qdf, qdf)
    assert np.abs((jp - m.cap_jac) / (2 * h) - cap_djac).max() < 1e-7 * max(1.0, np.abs(cap_djac).max())
    assert np.abs((Mp - m.M) / (2 * h) - M_dot).max() < 1e-7 * max(1.0, np.abs(M_dot).max())
    assert np.abs(cap_djac).max() > 0.1 and np.abs(M_dot).max() > 0.01
