"""The monitor's compiled pair geometry against MuJoCo's site Jacobians and velocities."""
import mujoco
import numpy as np

from hrc_gym.envs.attribution import robot_approach_velocity
from hrc_gym.envs.monitor_kernels import pair_geometry
from hrc_gym.envs.pickplace import PickPlaceEnv
from hrc_gym.envs.safety_monitor import SafetyMonitor
from hrc_gym.safety.kernels import pair_kinematics


def test_pair_geometry_matches_mujoco_jacobians_velocities_and_pair_kinematics():
    env = PickPlaceEnv(human="still")  # the scene with free blocks: DOFs outside the arm's chain
    env.reset(seed=0)
    m, d, ix, mon = env.model, env.data, env.ix, env.monitor
    rng = np.random.default_rng(0)
    K = len(ix.capsule_radii)
    J_r, x, tree, _ = mon._buffers(m, K)
    for _ in range(25):
        env.step(rng.uniform(-0.5, 0.5, 6) * env.tau_max)
        hp, hv = d.xpos[ix.hand_body] + rng.normal(0, 0.3, 3), rng.normal(0, 1, 3)
        va, vb, n = np.empty((K, 3)), np.empty((K, 3)), np.empty((K, 3))
        t, dist, v, v_r = (np.empty(K) for _ in range(4))
        pair_geometry(d.site_xpos, d.cvel, d.subtree_com, d.cdof, *tree, ix.capsule_sites, hp, hv, ix.capsule_radii,
                      env.contact.r_h, va, vb, t, n, dist, v, v_r, J_r)
        sv = SafetyMonitor.site_velocities(m, d, ix.capsule_sites.reshape(-1)).reshape(-1, 2, 3)
        np.testing.assert_allclose(va, sv[:, 0], atol=1e-14)
        np.testing.assert_allclose(vb, sv[:, 1], atol=1e-14)
        a, b = d.site_xpos[ix.capsule_sites[:, 0]], d.site_xpos[ix.capsule_sites[:, 1]]
        P, z, r_h = np.tile(hp, (K, 1)), np.zeros((K, 3)), np.full(K, env.contact.r_h)
        t_ref, _, n_ref, d_ref, _, v_ref, _, _ = pair_kinematics(P, np.tile(hv, (K, 1)), z, a, sv[:, 0], z, b, sv[:, 1], z,
                                                                 ix.capsule_radii, r_h)
        np.testing.assert_allclose(np.c_[t, dist, v], np.c_[t_ref, d_ref, v_ref], atol=1e-14)
        np.testing.assert_allclose(v_r, robot_approach_velocity(P, a, sv[:, 0], b, sv[:, 1], ix.capsule_radii, r_h), atol=1e-14)
        # J_r = -n^T ((1-t) J_a + t J_b) from mj_jacSite; and w = J_r M^-1 J_r^T
        ja, jb = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for k in range(K):
            mujoco.mj_jacSite(m, d, ja, None, int(ix.capsule_sites[k, 0]))
            mujoco.mj_jacSite(m, d, jb, None, int(ix.capsule_sites[k, 1]))
            np.testing.assert_allclose(J_r[k], -(n_ref[k] @ ((1 - t[k]) * ja + t[k] * jb)), atol=1e-13)
        w = mon.inverse_masses(m, d, ix.capsule_sites, t, n)
        mujoco.mj_solveM(m, d, x, J_r)
        np.testing.assert_allclose(np.einsum("ij,ij->i", J_r, x), w, rtol=1e-12)
