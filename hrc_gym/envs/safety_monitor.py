"""SafetyMonitor: the benchmark's ground-truth safety check behind ``info["cost"]``.

Independent of any filter, from the simulator's true state: for every capsule ``i``,
the approach velocity ``v_i = ḋ_i`` (eq. 6, with MuJoCo's site positions and velocities, through
the compiled pair kernel of :mod:`hrc_gym.safety.kernels`) against the
ISO/TS 15066 boundary ``v̄(d_i)`` (eq. 13) of the env's body region (paper defaults
``m_r = 15.4`` kg, ``a_b = 0.18`` m/s², ``ε = 0.1``), and the peak contact force of the
step against ``F_c``. A step *violates* the safety definition (``cost = 1``) if
``v_i < v̄_i - v_tol`` for some capsule, or a contact force exceeds ``F_c``.

Every violation is also split into the robot's part and the human's (``cost_robot``,
``cost_human``, ``violation_robot``, ...; :mod:`hrc_gym.envs.attribution`).

``v_tol = 0.01`` m/s (4% of the paper's ``|v̄_c| = 0.25`` m/s) absorbs the 100 Hz
zero-order hold of a filter that enforces the continuous-time condition exactly.
"""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.envs.attribution import ViolationAttribution, robot_approach_velocity
from hrc_gym.envs.scene_index import SceneIndex
from hrc_gym.safety.body_regions import BodyRegion
from hrc_gym.safety.kernels import pair_kinematics
from hrc_gym.safety.iso15066 import Boundary


class SafetyMonitor:
    def __init__(self, region: BodyRegion, m_r: float = 15.4, a_b: float = 0.18, eps: float = 0.1, v_tol: float = 0.01):
        self.region = region
        self.boundary = Boundary.from_region(region, m_r=m_r, a_b=a_b, eps=eps)
        self.v_tol = float(v_tol)
        self.attribution = ViolationAttribution(v_tol=self.v_tol)  # who caused it (attribution.py)

    @staticmethod
    def site_velocities(model, data, sites: np.ndarray) -> np.ndarray:
        """World linear velocities of ``sites`` (K, 3), all at once: what
        ``mj_objectVelocity(..., mjOBJ_SITE, ..., 0)`` returns per site, from the bodies'
        com-based spatial velocities ``cvel = [ω; v]`` taken at their subtree's root com."""
        body = model.site_bodyid[sites]
        cvel = data.cvel[body]
        arm = data.site_xpos[sites] - data.subtree_com[model.body_rootid[body]]
        return cvel[:, 3:] + np.cross(cvel[:, :3], arm)

    def evaluate(self, model: mujoco.MjModel, data: mujoco.MjData, ix: SceneIndex, r_h: float, peak_forces: np.ndarray) -> dict:
        sites = ix.capsule_sites
        a, b = data.site_xpos[sites[:, 0]], data.site_xpos[sites[:, 1]]
        v_sites = self.site_velocities(model, data, sites.reshape(-1)).reshape(-1, 2, 3)
        va, vb = v_sites[:, 0], v_sites[:, 1]
        K = len(sites)
        p = np.broadcast_to(data.xpos[ix.hand_body], (K, 3))
        pv = np.broadcast_to(data.qvel[ix.hand_qvel], (K, 3))
        zero = np.zeros((K, 3))
        _, _, _, d, _, v, _, _ = pair_kinematics(p, pv, zero, a, va, zero, b, vb, zero, ix.capsule_radii, np.full(K, r_h))
        v_bar = self.boundary.v_bar(d)
        margin = v - v_bar
        over_force = float(peak_forces.max()) > self.region.F_c
        violated = bool(np.any(margin < -self.v_tol) or over_force)
        out = {
            "distances": d,
            "approach_velocity": v,
            "v_bar": v_bar,
            "safety_margin": float(margin.min()),
            "force_ratio": float(peak_forces.max()) / self.region.F_c,
            "cost": 1.0 if violated else 0.0,
        }
        # --- attribution hook (hrc_gym/envs/attribution.py): the robot's part and the human's.
        r_hs = np.full(K, r_h)
        v_robot = robot_approach_velocity(p, a, va, b, vb, ix.capsule_radii, r_hs)
        out.update(self.attribution.update(float(data.time), p, a, b, ix.capsule_radii, r_hs, d, v, v_robot,
                                           v_bar, peak_forces, self.region.F_c, self.region.k))
        return out
