"""The ground-truth monitor's batched site velocities against MuJoCo's per-object API."""
import gymnasium as gym
import mujoco
import numpy as np
import pytest

import hrc_gym  # noqa: F401
from hrc_gym.envs.safety_monitor import SafetyMonitor


def test_site_velocities_equal_mj_object_velocity_along_a_random_motion():
    env = gym.make("hrc_gym/Track-v0", human=("approach", {"link": "wrist_2", "speed": 0.4}))
    env.reset(seed=0)
    u = env.unwrapped
    rng = np.random.default_rng(0)
    sites = u.ix.capsule_sites.reshape(-1)
    v6 = np.zeros(6)
    for _ in range(15):
        env.step(rng.uniform(-0.3, 0.3, 6) * u.action_space.high)
        ours = SafetyMonitor.site_velocities(u.model, u.data, sites)
        for k, s in enumerate(sites):
            mujoco.mj_objectVelocity(u.model, u.data, mujoco.mjtObj.mjOBJ_SITE, int(s), v6, 0)
            np.testing.assert_allclose(ours[k], v6[3:], rtol=1e-12, atol=1e-12)
    env.close()


def _still_env(**kw):
    from hrc_gym.envs.track import TrackEnv

    env = TrackEnv(human="still", reset_noise_scale=0.0, hand_start_noise=0.0, **kw)
    env.reset(seed=0)
    return env


def test_per_row_robot_mass_is_mujocos_effective_mass_at_the_closest_point():
    from hrc_gym.robot import RobotModel, names
    from hrc_gym.safety.kernels import pair_kinematics

    env = _still_env()
    m, d, ix = env.model, env.data, env.ix
    sites = ix.capsule_sites
    a, b = d.site_xpos[sites[:, 0]], d.site_xpos[sites[:, 1]]
    K = len(sites)
    z = np.zeros((K, 3))
    t, _, n, _, _, _, _, _ = pair_kinematics(np.broadcast_to(d.xpos[ix.hand_body], (K, 3)), z, z, a, z, z, b, z, z,
                                             ix.capsule_radii, np.full(K, env.contact.r_h))
    w = env.monitor.inverse_masses(m, d, sites, t, n)
    robot = RobotModel()
    s = robot.compute(d.qpos[ix.arm_qpos], np.zeros(6), d.qpos[ix.finger_qpos], None)
    for k in range(1, K):  # the shoulder capsule is on the first moving body: compare the rest
        J = (1 - t[k]) * s.cap_jac[k, 0] + t[k] * s.cap_jac[k, 1]
        # MuJoCo inverts the full M: the finger joints are free DOFs there, locked in the arm
        # model's 6x6 block, which makes the links next to the fingers a little heavier (5%
        # at wrist 3 / gripper, 0.1% upstream)
        tol = 5e-3 if names.CAPSULES[k] not in ("wrist_3", "gripper") else 0.08
        assert 1.0 / w[k] == pytest.approx(robot.effective_mass(s, J, n[k]), rel=tol)
    env.close()


def test_a_clamped_or_lasting_contact_is_judged_quasi_static():
    env = _still_env()
    mon, m, d, ix = env.monitor, env.model, env.data, env.ix
    F_c = env.region.F_c
    forces = np.zeros(len(ix.capsule_sites))
    forces[2] = 0.9 * F_c
    assert mon.evaluate(m, d, ix, env.contact.r_h, forces)["force_ratio"] == pytest.approx(0.9)  # hand: F_t = F_c
    # hand_finger: transient limit 2 F_c while free and short; quasi-static F_c once clamped or > 0.5 s
    env2 = _still_env(body_region="hand_finger")
    mon2, m2, d2 = env2.monitor, env2.model, env2.data
    F2 = env2.region.F_c
    forces[2] = 1.5 * F2
    assert mon2.evaluate(m2, d2, ix, env2.contact.r_h, forces)["cost"] == 0.0  # transient: 1.5 F_c < 2 F_c
    for _ in range(60):  # 0.6 s of contact
        out = mon2.evaluate(m2, d2, ix, env2.contact.r_h, forces)
    assert out["cost"] == 1.0 and out["force_ratio"] == pytest.approx(1.5)
    mon2.evaluate(m2, d2, ix, env2.contact.r_h, np.zeros_like(forces))  # contact ends
    d2.qpos[ix.hand_qpos[2]] = env2.contact.r_h + 0.0005  # the hand rests on the table top (z = 0)
    mujoco.mj_forward(m2, d2)
    assert mon2.hand_clamped(m2, d2, ix, env2.contact.r_h)
    out = mon2.evaluate(m2, d2, ix, env2.contact.r_h, forces)
    assert out["cost"] == 1.0 and out["force_ratio"] == pytest.approx(1.5)
    env.close()
    env2.close()


def test_filter_and_env_must_assume_the_same_contact_type():
    from hrc_gym.errors import UnknownNameError
    from hrc_gym.wrappers import TVZCBFFilter

    env = _still_env(contact_type="quasi_static")
    assert TVZCBFFilter(env).row_boundary.contact_type == "quasi_static"  # taken from the env
    with pytest.raises(ValueError, match="contact_type"):
        TVZCBFFilter(env, contact_type="transient")
    with pytest.raises(UnknownNameError, match="contact_type"):
        _still_env(contact_type="pinned")
    env.close()
