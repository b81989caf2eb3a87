"""The compiled substep kernels against the numpy code they replace."""
import numpy as np

from hrc_gym.envs.step_kernels import drive_force, hand_capsule_points
from hrc_gym.envs.track import TrackEnv
from hrc_gym.human import HandDrive
from hrc_gym.safety.kernels import pair_kinematics


def test_drive_kernel_equals_hand_drive_force_raw_with_and_without_the_limits_binding():
    rng = np.random.default_rng(0)
    drive = HandDrive(m_h=5.6)
    par = np.array([drive.m_h, drive.kp, drive.kd, drive.f_max, drive.v_max, drive.k_v])
    xfrc = np.zeros((4, 6))
    bound = {"speed": 0, "force": 0, "free": 0}
    for _ in range(3000):
        qpos, qvel = rng.normal(0, 0.3, 8), rng.normal(0, 1.0, 8)
        u = rng.normal(0, 1, 3)
        qvel[3:6] = u / np.linalg.norm(u) * rng.uniform(0.0, 2.4)  # speeds up to past v_max = 2 m/s
        err = rng.uniform(0.0, 0.08)
        cmd = np.stack([qpos[2:5] + rng.normal(0, err, 3), qvel[3:6] + rng.normal(0, 0.5, 3), rng.normal(0, 2, 3)])
        f_ee = rng.normal(0, 5, 3) if rng.random() < 0.3 else np.zeros(3)
        ts = float(rng.choice([0.0, 0.002, 0.008]))
        drive_force(qpos, qvel, 2, 3, cmd, ts, par, f_ee, xfrc, 1)
        p, v = qpos[2:5], qvel[3:6]
        ref = drive.force_raw(p, v, cmd[0] + cmd[1] * ts + 0.5 * cmd[2] * ts * ts, cmd[1] + cmd[2] * ts, cmd[2]) - f_ee
        np.testing.assert_allclose(xfrc[1, :3], ref, rtol=1e-13, atol=1e-11)
        raw = drive.m_h * (cmd[2] + drive.kp * (cmd[0] + cmd[1] * ts + 0.5 * cmd[2] * ts * ts - p) + drive.kd * (cmd[1] + cmd[2] * ts - v))
        s = np.linalg.norm(v)
        key = "force" if np.linalg.norm(ref + f_ee) >= drive.f_max - 1e-9 else ("speed" if raw @ v / s > drive.m_h * drive.k_v * (drive.v_max - s) else "free")
        bound[key] += 1
    assert min(bound.values()) > 150, bound  # every branch exercised


def test_closest_points_kernel_equals_pair_kinematics():
    env = TrackEnv(human="still")
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    ix, d = env.ix, env.data
    K = len(ix.capsule_radii)
    for _ in range(20):
        env.step(rng.uniform(-0.3, 0.3, 6) * env.tau_max)
        dist, n, surface = np.empty(K), np.empty((K, 3)), np.empty((K, 3))
        hand = d.xpos[ix.hand_body] + rng.normal(0, 0.2, 3)
        hand_capsule_points(d.site_xpos, ix.capsule_sites, hand, ix.capsule_radii, env.contact.r_h, dist, n, surface)
        a, b = d.site_xpos[ix.capsule_sites[:, 0]], d.site_xpos[ix.capsule_sites[:, 1]]
        z = np.zeros((K, 3))
        t, _, n_ref, d_ref, *_ = pair_kinematics(np.tile(hand, (K, 1)), z, z, a, z, z, b, z, z, ix.capsule_radii,
                                                 np.full(K, env.contact.r_h))
        assert np.array_equal(dist, d_ref) and np.array_equal(n, -n_ref)
        np.testing.assert_array_equal(surface, a + t[:, None] * (b - a) + ix.capsule_radii[:, None] * n_ref)


def test_stiffness_of_a_pair_whose_link_cannot_move_along_the_normal_is_the_hand_alone():
    # The shoulder capsule on its own joint axis: n^T J = 0 exactly, m_r = inf, A = 1/m_h.
    from hrc_gym.envs.step_kernels import pair_stiffness

    rows, x = np.zeros((1, 4)), np.zeros((1, 4))
    m_r, solref = np.zeros(2), np.zeros((3, 2))
    imp, D = np.array([0.01, 0.01]), np.array([0.5, 0.7])
    pair_stiffness(rows, x, np.array([1]), 5.6, 75000.0, 0.05, imp, D, np.array([0, 2]), m_r, solref)
    A = 1.0 / 5.6
    Ae = 0.01 * A + 0.99 * 0.7
    assert m_r[1] == np.inf
    np.testing.assert_allclose(solref[2], [-75000.0 * Ae, -2 * 0.05 * np.sqrt(75000.0 / A) * Ae], rtol=1e-15)
