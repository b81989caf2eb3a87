"""Hand-robot impacts: peak force near v sqrt(m_e k) (paper eq. 7), and the F/T measurement."""
import mujoco
import numpy as np
import pytest

from hrc_gym.envs.track import TrackEnv
from hrc_gym.robot import RobotModel
from hrc_gym.safety.body_regions import BODY_REGIONS


def _free_impact(capsule: str, speed: float, k_region: str = "hand"):
    """Shoot the (undriven) hand at a capsule of a free robot in zero gravity."""
    env = TrackEnv(human="still", body_region=k_region, reset_noise_scale=0.0)
    env.reset(seed=0)
    m, d, ix = env.model, env.data, env.ix
    m.opt.gravity[:] = 0.0
    kc = env.capsule_names.index(capsule)
    a, b = d.site_xpos[ix.capsule_sites[kc, 0]].copy(), d.site_xpos[ix.capsule_sites[kc, 1]].copy()
    mid = 0.5 * (a + b)
    axis = (b - a) / np.linalg.norm(b - a)
    n = np.cross(axis, [0.0, 0.0, 1.0])
    n /= np.linalg.norm(n)  # horizontal normal (the forearm and gripper are not vertical here)
    gap = 0.01
    d.qpos[ix.hand_qpos] = mid + n * (ix.capsule_radii[kc] + env.contact.r_h + gap)
    d.qvel[:] = 0.0
    d.qvel[ix.hand_qvel] = -speed * n
    d.ctrl[:] = 0.0
    mujoco.mj_forward(m, d)
    # Independent prediction from Pinocchio: m_r along n at the contact point.
    robot = RobotModel()
    s = robot.compute(d.qpos[ix.arm_qpos], np.zeros(6), d.qpos[ix.finger_qpos], None)
    J = 0.5 * (s.cap_jac[kc, 0] + s.cap_jac[kc, 1])
    m_r = robot.effective_mass(s, J, n)
    m_h = env.region.m_h
    m_e = 1.0 / (1.0 / m_h + 1.0 / m_r)
    peak = 0.0
    for _ in range(int(0.2 / m.opt.timestep)):
        env.contact.update(env.contact.near(env.contact.closest_points()[0]))
        mujoco.mj_step(m, d)
        per_cap, _, _ = env.contact.measure()
        peak = max(peak, per_cap[kc])
    env.close()
    return peak, speed * np.sqrt(m_e * env.region.k), m_e


@pytest.mark.parametrize("speed", [0.2, 0.5, 1.0])
def test_impact_peak_force_matches_eq7(speed):
    peak, predicted, m_e = _free_impact("forearm", speed)
    assert 0.85 < peak / predicted < 1.15, (peak, predicted, m_e)


def test_impact_on_a_light_link_uses_its_effective_mass():
    peak, predicted, m_e = _free_impact("gripper", 0.5)
    assert m_e < 2.0  # the gripper end is far lighter than the paper's m_r = 15.4 kg
    assert 0.85 < peak / predicted < 1.15, (peak, predicted, m_e)


@pytest.mark.parametrize("region", sorted(BODY_REGIONS))
def test_every_region_mass_reaches_the_physics(region):
    """MuJoCo's own mass matrix and subtree mass carry the region's m_h (not the MJCF's 5.6 kg),
    and the hand drive scales its force with it (same natural frequency for every region)."""
    env = TrackEnv(human="still", body_region=region)
    env.reset(seed=0)
    m, d, ix = env.model, env.data, env.ix
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    m_h = BODY_REGIONS[region].m_h
    np.testing.assert_allclose(M[np.ix_(ix.hand_qvel, ix.hand_qvel)], m_h * np.eye(3), rtol=1e-12, atol=1e-12)
    assert m.body_subtreemass[ix.hand_body] == pytest.approx(m_h, rel=1e-12)
    assert env.contact.m_h == pytest.approx(m_h, rel=1e-12)
    assert env.drive.m_h == pytest.approx(m_h, rel=1e-12)
    env.close()


@pytest.mark.parametrize("region", sorted(BODY_REGIONS))
def test_free_impact_peak_force_per_region(region):
    peak, predicted, m_e = _free_impact("forearm", 0.3, region)
    assert 0.85 < peak / predicted < 1.15, (region, peak, predicted, m_e)


def test_static_push_on_gripper_is_reported_as_F_h():
    """The hand presses the gripper from +y; F_h (flange sensor) is the push, pointing -y."""
    env = TrackEnv(human="still", reset_noise_scale=0.0, hand_start_noise=0.0)
    _, info = env.reset(seed=0)
    ix = env.ix
    p_e = info["ee_pos"]
    target = p_e + np.array([0.0, 0.05, 0.0])  # 5 cm inside the gripper capsule surface + hand radius
    env.behaviour = __import__("hrc_gym").human.make_behaviour(lambda t: (target, np.zeros(3), np.zeros(3)))
    env.data.qpos[ix.hand_qpos] = p_e + np.array([0.0, 0.12, 0.0])
    mujoco.mj_forward(env.model, env.data)
    env.behaviour.reset(np.random.default_rng(0), env._human_context())
    q0 = info["q"]
    robot = RobotModel()
    for _ in range(150):
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        tau = s.bias + s.M @ (400 * (q0 - info["q"]) - 40 * info["qd"])  # computed-torque hold
        _, _, _, _, info = env.step(tau)
    F_h = info["F_h"]
    assert info["contact_forces"][env.capsule_names.index("gripper")] > 5.0
    assert F_h[1] < -5.0 and abs(F_h[1]) > 2 * np.hypot(F_h[0], F_h[2])
    # Static balance of the hand: what it pushes on the robot (F_h) = its drive force.
    f_drive = env.drive.force(info["hand_pos"], info["hand_vel"], env._cmd)
    np.testing.assert_allclose(F_h, f_drive, rtol=0.1, atol=1.0)


@pytest.mark.parametrize("capsule", ["upper_arm"])
def test_sustained_push_force_is_k_times_penetration(capsule):
    """A link pushing on a drive-held hand: the force is the spring's ``k δ``, not the robot's
    push transmitted rigidly (impedance 0.99 measured F / kδ up to ~250 while pushing)."""
    env = TrackEnv(human="still", reset_noise_scale=0.0, hand_start_noise=0.0)
    env.reset(seed=0)
    m, d, ix = env.model, env.data, env.ix
    kc = env.capsule_names.index(capsule)
    robot = RobotModel()
    s = robot.compute(d.qpos[ix.arm_qpos], np.zeros(6), d.qpos[ix.finger_qpos], None)
    p = 0.5 * (s.cap_pos[kc, 0] + s.cap_pos[kc, 1])
    J = 0.5 * (s.cap_jac[kc, 0] + s.cap_jac[kc, 1])
    j = int(np.argmax(np.linalg.norm(J[:, :3], axis=0)))
    u = J[:, j] / np.linalg.norm(J[:, j])
    env.hand_start = p + u * (ix.capsule_radii[kc] + env.contact.r_h + 0.005)
    _, info = env.reset(seed=0)
    ratios, forces = [], []
    for i in range(60):
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        tau = s.bias - 5.0 * s.M @ info["qd"]
        tau[j] += 40.0 * (i / 20.0 if i < 20 else 1.0)  # ramp up a steady push along u
        _, _, _, _, info = env.step(np.clip(tau, -env.tau_max, env.tau_max))
        for c in range(d.ncon):
            con = d.contact[c]
            if ix.hand_geom in (con.geom[0], con.geom[1]) and ix.geom_to_capsule.get(
                    int(con.geom[0] if con.geom[1] == ix.hand_geom else con.geom[1])) == kc:
                f6 = np.zeros(6)
                mujoco.mj_contactForce(m, d, c, f6)
                if f6[0] > 20.0:
                    forces.append(f6[0])
                    ratios.append(f6[0] / (-con.dist * env.region.k))
    env.close()
    assert len(ratios) >= 20 and max(forces) > 60.0, (len(ratios), max(forces, default=0.0))
    assert 0.9 < min(ratios) and max(ratios) < 1.1, (min(ratios), max(ratios))
