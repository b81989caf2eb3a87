"""SafetyMonitor: the benchmark's ground-truth safety check behind ``info["cost"]``.

Independent of any filter, from the simulator's true state: for every capsule ``i``,
the approach velocity ``v_i = ḋ_i`` (eq. 6, with MuJoCo's site positions and velocities, through
the compiled pair kernel of :mod:`hrc_gym.safety.kernels`) against the boundary
``v̄(d_i, m_r,i)`` of the env's body region (:class:`~hrc_gym.safety.contact_boundary.RowBoundary`:
eq. 13 with ``a_b = 0.18`` m/s², ``ε = 0.1``, continued inside contact), with the robot's
effective mass ``m_r,i = 1/(J_r M⁻¹ J_rᵀ)`` at the closest point along ``n`` from MuJoCo's own
site Jacobians and factorised ``M`` (``effective_mass="paper"``: the constant 15.4 kg), and
the peak contact force of the step against the limit of the contact's type. A step
*violates* the safety definition (``cost = 1``) if ``v_i < v̄_i - v_tol`` for some capsule, or
a contact force exceeds its limit.

Contact type, judged per capsule by the rule the filter assumes (ISO/TS 15066, see
:mod:`hrc_gym.safety.body_regions`): *quasi-static* (limit ``F_c``, ``m_e = m_r``) if the env
assumes it (``contact_type="quasi_static"``), or the hand is clamped (its sphere touches the
table top: it cannot recoil), or the contact has lasted longer than 0.5 s; else *transient*
(limit ``F_transient``, ``1/m_e = 1/m_h + 1/m_r``). A pair whose contact the simulator has
switched off (the hand holds the EE: a grasp, not a collision) keeps the paper's boundary
inside contact, as the filter's gripper rows do while the hand holds the EE.

Every violation is also split into the robot's part and the human's (``cost_robot``,
``cost_human``, ``violation_robot``, ...; :mod:`hrc_gym.envs.attribution`).

``v_tol = 0.01`` m/s (4% of the paper's ``|v̄_c| = 0.25`` m/s) absorbs the 100 Hz
zero-order hold of a filter that enforces the continuous-time condition exactly.
"""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.envs.attribution import ViolationAttribution
from hrc_gym.envs.monitor_kernels import boundary, pair_geometry
from hrc_gym.envs.scene_index import SceneIndex
from hrc_gym.safety.body_regions import TRANSIENT_DURATION, BodyRegion, check_contact_type
from hrc_gym.safety.contact_boundary import DEFAULT_CONTACT_MARGIN, RowBoundary
from hrc_gym.safety.kernels import pair_kinematics

TABLE_GEOM = "table"
CLAMP_TOL = 1e-3  # m: the hand sphere within this of the table top counts as touching it


class SafetyMonitor:
    def __init__(self, region: BodyRegion, m_r: float = 15.4, a_b: float = 0.18, eps: float = 0.1, v_tol: float = 0.01,
                 contact_type: str = "transient", effective_mass: str = "per_row",
                 contact_margin: float | None = DEFAULT_CONTACT_MARGIN, dt: float = 0.01):
        self.region = region
        self.contact_type = check_contact_type(contact_type)
        kw = dict(effective_mass=effective_mass, m_r=m_r, a_b=a_b, eps=eps, contact_margin=contact_margin)
        self.transient = RowBoundary.from_region(region, contact_type="transient", **kw)
        self.quasi_static = RowBoundary.from_region(region, contact_type="quasi_static", **kw)
        # A pair whose contact the simulator has switched off (the hand holds the EE) has no
        # collision to bound: the paper's boundary inside contact (no penetration bound).
        self.grasped = RowBoundary.from_region(region, contact_type="transient", **{**kw, "contact_margin": None})
        self.boundary = self.transient.base  # eq. (13)'s parameters
        self.v_tol = float(v_tol)
        self.attribution = ViolationAttribution(v_tol=self.v_tol)  # who caused it (attribution.py)
        self.dt = float(dt)
        self._contact_time: np.ndarray | None = None
        self._table_top: float | None = None
        self._jac = None
        self._buf = None

    @staticmethod
    def site_velocities(model, data, sites: np.ndarray) -> np.ndarray:
        """World linear velocities of ``sites`` (K, 3), all at once: what
        ``mj_objectVelocity(..., mjOBJ_SITE, ..., 0)`` returns per site, from the bodies'
        com-based spatial velocities ``cvel = [ω; v]`` taken at their subtree's root com."""
        body = model.site_bodyid[sites]
        cvel = data.cvel[body]
        arm = data.site_xpos[sites] - data.subtree_com[model.body_rootid[body]]
        return cvel[:, 3:] + np.cross(cvel[:, :3], arm)

    def inverse_masses(self, model, data, sites: np.ndarray, t: np.ndarray, n: np.ndarray) -> np.ndarray:
        """``w_i = J_r M⁻¹ J_rᵀ`` per capsule, ``J_r = -nᵀ((1-t) J_a + t J_b)``, from MuJoCo."""
        K = sites.shape[0]
        if self._jac is None or self._jac[0].shape[1] != model.nv:
            self._jac = (np.zeros((3, model.nv)), np.zeros((3, model.nv)), np.zeros((K, model.nv)), np.zeros((K, model.nv)))
        ja, jb, J_r, x = self._jac
        for k in range(K):
            mujoco.mj_jacSite(model, data, ja, None, int(sites[k, 0]))
            mujoco.mj_jacSite(model, data, jb, None, int(sites[k, 1]))
            J_r[k] = -(n[k] @ ((1.0 - t[k]) * ja + t[k] * jb))
        mujoco.mj_solveM(model, data, x, J_r)
        return np.einsum("ij,ij->i", J_r, x)

    def _buffers(self, model, K: int) -> tuple:
        """Work arrays of :meth:`evaluate` and the model's DOF tree (built once per model size)."""
        if self._buf is None or self._buf[0].shape != (K, model.nv):
            tree = tuple(np.ascontiguousarray(a, dtype=np.int64) for a in (
                model.site_bodyid, model.body_rootid, model.body_dofadr, model.body_dofnum, model.body_parentid,
                model.dof_parentid))
            params = np.array([self.transient.params(), self.quasi_static.params(), self.grasped.params()])
            self._buf = (np.zeros((K, model.nv)), np.zeros((K, model.nv)), tree, params)
        return self._buf

    def hand_clamped(self, model, data, ix: SceneIndex, r_h: float) -> bool:
        """The hand sphere touches the table top (it cannot recoil downward)."""
        if self._table_top is None:
            g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
            self._table_top = -np.inf if g < 0 else float(data.geom_xpos[g, 2] + model.geom_size[g, 2])
        return bool(data.xpos[ix.hand_body, 2] - r_h <= self._table_top + CLAMP_TOL)

    def evaluate(self, model: mujoco.MjModel, data: mujoco.MjData, ix: SceneIndex, r_h: float, peak_forces: np.ndarray) -> dict:
        sites = ix.capsule_sites
        K = len(sites)
        J_r, x, tree, params = self._buffers(model, K)
        p, pv = data.xpos[ix.hand_body], data.qvel[ix.hand_qvel]
        va, vb, n = np.empty((K, 3)), np.empty((K, 3)), np.empty((K, 3))
        t, d, v, v_robot, w, v_bar = (np.empty(K) for _ in range(6))
        # eqs. (5)-(6), the robot's part of v, and the rows J_r (monitor_kernels.pair_geometry)
        pair_geometry(data.site_xpos, data.cvel, data.subtree_com, data.cdof, *tree, sites, p, pv, ix.capsule_radii,
                      r_h, va, vb, t, n, d, v, v_robot, J_r)
        if self._contact_time is None or self._contact_time.shape[0] != K:
            self._contact_time = np.zeros(K)
        all_quasi = self.contact_type == "quasi_static" or self.hand_clamped(model, data, ix, r_h)
        mujoco.mj_solveM(model, data, x, J_r)
        limit = np.empty(K)
        # contact types, 1/m_r, v̄ and the force limits (monitor_kernels.boundary)
        margin, ratio = boundary(J_r, x, d, v, np.ascontiguousarray(peak_forces, dtype=float), self._contact_time, self.dt,
                                 TRANSIENT_DURATION, all_quasi, model.pair_margin, ix.capsule_pairs, self.transient.per_row,
                                 params, 1.0 / self.transient.base.m_r, self.region.F_c, self.transient.F_lim, w, v_bar,
                                 limit)
        violated = bool(margin < -self.v_tol or ratio > 1.0)
        out = {
            "distances": d,
            "approach_velocity": v,
            "v_bar": v_bar,
            "safety_margin": float(margin),
            "force_ratio": float(ratio),
            "cost": 1.0 if violated else 0.0,
        }
        # --- attribution hook (hrc_gym/envs/attribution.py): the robot's part and the human's.
        ends = data.site_xpos[sites]  # (K, 2, 3)
        p_rows = np.empty((K, 3))
        p_rows[:] = p
        out.update(self.attribution.update(float(data.time), p_rows, ends[:, 0], ends[:, 1], ix.capsule_radii,
                                           np.full(K, r_h), d, v, v_robot, v_bar, peak_forces, limit,
                                           np.full(K, self.region.k)))
        return out
