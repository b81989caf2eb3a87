"""The ground-truth monitor's batched site velocities against MuJoCo's per-object API."""
import gymnasium as gym
import mujoco
import numpy as np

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
