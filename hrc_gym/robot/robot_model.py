"""RobotModel: rigid-body quantities of the UR5e from Pinocchio, built from the MJCF.

One state ``(q, q̇)`` in, everything the safety layer and the task controller need
out (paper eq. (1)): ``M``, ``C q̇ + G``, ``G``, the end-effector Jacobians
``J_v``, ``J_ω`` and their drift ``J̇ q̇``, and for every link capsule the positions,
Jacobians, velocities and ``J̇ q̇`` of its two end points ``p_r,i``, ``p_r,i+1``.

The model is built from ``envs_assets/ur5e.xml`` — the same file MuJoCo
simulates — so the two engines share every number (checked in
``tests/robot/test_robot_model.py``). The gripper fingers are joints of that file;
the arm quantities are the 6x6 / 6-vector arm blocks of the full model evaluated
at the given finger state (the finger-arm inertial coupling ``M_af q̈_f`` is the
only term left out, and it vanishes when the fingers are at rest).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from hrc_gym.assets import asset_path
from hrc_gym.robot import names
from hrc_gym.robot.point_kernel import empty_outputs, point_kinematics

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class RobotState:
    """Quantities of one robot state; arrays are owned by the state and must not be
    modified (RobotModel.compute returns the same object for a repeated state).

    Shapes: ``n = 6`` arm joints, ``K`` capsules, end points indexed ``[k, 0]``
    (``p_r,i``) and ``[k, 1]`` (``p_r,i+1``). World frame, SI units.
    """

    q: np.ndarray  # (n,) rad
    qd: np.ndarray  # (n,) rad/s
    M: np.ndarray  # (n, n) inertia matrix incl. armature, kg m^2
    bias: np.ndarray  # (n,) C(q, q̇) q̇ + G(q), N m
    damping: np.ndarray  # (n,) joint viscous friction coefficients, N m s/rad
    ee_pos: np.ndarray  # (3,) p_e, m
    ee_rot: np.ndarray  # (3, 3) R_e
    ee_vel: np.ndarray  # (3,) ṗ_e, m/s
    ee_omega: np.ndarray  # (3,) ω_e, rad/s
    J_v: np.ndarray  # (3, n)
    J_w: np.ndarray  # (3, n)
    ee_dJdq_v: np.ndarray  # (3,) J̇_v q̇ (classical), m/s^2
    ee_dJdq_w: np.ndarray  # (3,) J̇_ω q̇, rad/s^2
    cap_pos: np.ndarray  # (K, 2, 3) capsule end points, m
    cap_vel: np.ndarray  # (K, 2, 3) m/s
    cap_jac: np.ndarray  # (K, 2, 3, n)
    cap_dJdq: np.ndarray  # (K, 2, 3) classical acceleration at q̈ = 0, m/s^2


class RobotModel:
    """Pinocchio dynamics of the arm described by an MJCF file.

    Args:
        mjcf_path: robot-only MJCF; defaults to the packaged ``ur5e.xml``.
    """

    def __init__(self, mjcf_path: str | Path | None = None):
        path = Path(mjcf_path) if mjcf_path is not None else asset_path("ur5e.xml")
        self.mjcf_path = path
        self.model = pin.buildModelFromMJCF(str(path))
        self.data = self.model.createData()
        joint_names = list(self.model.names)
        missing = [j for j in names.ARM_JOINTS if j not in joint_names]
        if missing:
            raise ValueError(f"{path}: arm joints {missing} not found; model has {joint_names[1:]}")
        self.n = len(names.ARM_JOINTS)
        self._arm_idx = np.array([self.model.idx_vs[self.model.getJointId(j)] for j in names.ARM_JOINTS])
        if not np.array_equal(self._arm_idx, np.arange(self.n)):
            raise ValueError("the arm joints must be the first joints of the model")
        self.n_extra = self.model.nv - self.n
        # Geometry and limits read from the same file through MuJoCo's compiler.
        mj = mujoco.MjModel.from_xml_path(str(path))
        self.capsule_names: tuple[str, ...] = tuple(
            c for c in names.CAPSULES if mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, names.capsule_geom(c)) >= 0
        )
        self.capsule_radii = np.array([mj.geom(names.capsule_geom(c)).size[0] for c in self.capsule_names])
        self.tau_max = np.array([mj.actuator(a).ctrlrange[1] for a in names.ARM_MOTORS])
        self.q_min = np.array([mj.joint(j).range[0] for j in names.ARM_JOINTS])
        self.q_max = np.array([mj.joint(j).range[1] for j in names.ARM_JOINTS])
        self.damping = np.array(self.model.damping[: self.n])
        self._ee_fid = self.model.getFrameId(names.EE_SITE)
        # Every point the safety layer needs (TCP first, then the capsule ends) as
        # (parent joint, local position); the arm is a serial chain, so the Jacobian of a
        # point on joint j's body uses columns 0..j-1.
        fids = [self._ee_fid] + [
            self.model.getFrameId(s) for c in self.capsule_names for s in names.capsule_sites(c)
        ]
        frames = [self.model.frames[f] for f in fids]
        self._pt_joint = np.array([f.parentJoint for f in frames])
        if self._pt_joint.max() > self.n:
            raise ValueError("capsule and TCP sites must sit on arm bodies")
        self._pt_local = np.ascontiguousarray([f.placement.translation for f in frames], dtype=float)
        self._ee_local_rot = np.array(frames[0].placement.rotation)
        self._pt_mask = (np.arange(self.n)[None, :] < self._pt_joint[:, None]).astype(float)[:, None, :]
        self._joints_used = sorted(set(int(j) for j in self._pt_joint))
        self._pt_slot = np.array([self._joints_used.index(int(j)) for j in self._pt_joint], dtype=np.int64)
        self._pt_joint = self._pt_joint.astype(np.int64)
        self._tril = np.tril_indices(self.n, -1)
        self._last_key: bytes | None = None  # memo of the last compute() (a pure function)
        # Payload: a point mass at the TCP added to the TCP's body (the held block).
        self._tcp_joint = int(self.model.frames[self._ee_fid].parentJoint)
        self._tcp_local = pin.SE3(np.eye(3), np.array(self.model.frames[self._ee_fid].placement.translation))
        self._bare_inertia = self.model.inertias[self._tcp_joint].copy()
        self.payload = 0.0
        self._last_state: RobotState | None = None

    @property
    def n_capsules(self) -> int:
        return len(self.capsule_names)

    def _full(self, q, qd, q_extra, qd_extra) -> tuple[np.ndarray, np.ndarray]:
        """Full-model configuration (arm, then extra joints; 0 if not given), fresh arrays."""
        n = self.n
        if np.shape(q) != (n,) or np.shape(qd) != (n,):
            raise ValueError(f"q and qd must have shape ({n},), got {np.shape(q)} and {np.shape(qd)}")
        qf = np.zeros(self.model.nq)
        vf = np.zeros(self.model.nv)
        qf[:n] = q
        vf[:n] = qd
        if q_extra is not None:
            qf[n:] = q_extra
        if qd_extra is not None:
            vf[n:] = qd_extra
        return qf, vf

    def set_payload(self, mass: float) -> None:
        """Model a payload of ``mass`` kg held at the TCP (0 removes it). Real arms are told
        their payload; without it the paper's task impedance (``K_m = 30``) turns a 0.1 kg
        block into ~7 cm of steady-state sag (K_m / Λ amplifies unmodelled EE forces)."""
        mass = float(mass)
        if not (np.isfinite(mass) and mass >= 0):
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {mass}")
        if mass == self.payload:
            return
        extra = pin.Inertia(mass, np.zeros(3), np.zeros((3, 3)))
        self.model.inertias[self._tcp_joint] = self._bare_inertia + extra.se3Action(self._tcp_local)
        self.payload = mass
        self._last_key = None

    def compute(self, q, qd, q_extra=None, qd_extra=None, payload: float = 0.0) -> RobotState:
        """Evaluate every quantity at ``(q, q̇)`` (arm) and the finger state (default 0).

        Two Pinocchio passes (``computeAllTerms``: M, C q̇ + G, world joint Jacobians;
        ``computeJointJacobiansTimeVariation``: their derivative), then every point at
        once in the compiled :func:`~hrc_gym.robot.point_kernel.point_kinematics`.
        """
        if payload != self.payload:
            self.set_payload(payload)
        model, data = self.model, self.data
        qf, vf = self._full(q, qd, q_extra, qd_extra)
        key = qf.tobytes() + vf.tobytes()
        if key == self._last_key:  # same state as the last call (controller, then filter)
            return self._last_state
        n = self.n
        pin.computeAllTerms(model, data, qf, vf)  # M (upper), nle, data.J (WORLD), kinematics
        M = np.array(data.M[:n, :n])
        M[self._tril] = M.T[self._tril]
        bias = np.array(data.nle[:n])
        dJ = pin.computeJointJacobiansTimeVariation(model, data, qf, vf)
        placements = [data.oMi[j] for j in self._joints_used]
        o = np.array([X.translation for X in placements])
        R_j = np.array([X.rotation for X in placements])
        p, Jp, vel, omega, acc, dJa_q = empty_outputs(len(self._pt_joint), n)
        qd_arm = np.ascontiguousarray(vf[:n])
        point_kinematics(np.asarray(data.J), np.asarray(dJ), o, R_j, self._pt_slot, self._pt_local, self._pt_joint, qd_arm, p, Jp, vel, omega, acc, dJa_q)
        R_ee = R_j[self._pt_slot[0]]
        K = self.n_capsules
        state = RobotState(
            q=qf[:n].copy(),
            qd=qd_arm.copy(),
            M=M,
            bias=bias,
            damping=self.damping.copy(),
            ee_pos=p[0],
            ee_rot=R_ee @ self._ee_local_rot,
            ee_vel=vel[0],
            ee_omega=omega[0],
            J_v=Jp[0],
            J_w=data.J[3:, :n] * self._pt_mask[0],
            ee_dJdq_v=acc[0],
            ee_dJdq_w=dJa_q[0],
            cap_pos=p[1:].reshape(K, 2, 3),
            cap_vel=vel[1:].reshape(K, 2, 3),
            cap_jac=Jp[1:].reshape(K, 2, 3, n),
            cap_dJdq=acc[1:].reshape(K, 2, 3),
        )
        self._last_key, self._last_state = key, state
        return state

    def gravity(self, q, q_extra=None) -> np.ndarray:
        """``G(q)`` of eq. (1) for the arm joints (N m)."""
        qf, _ = self._full(q, np.zeros(self.n), q_extra, None)
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, qf)[: self.n])

    def ee_pose(self, q, q_extra=None) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics of the TCP: ``(p_e, R_e)``."""
        qf, _ = self._full(q, np.zeros(self.n), q_extra, None)
        pin.framesForwardKinematics(self.model, self.data, qf)
        T = self.data.oMf[self._ee_fid]
        return np.array(T.translation), np.array(T.rotation)

    def ee_jacobian(self, q, q_extra=None) -> np.ndarray:
        """(6, n) TCP Jacobian ``[J_v; J_ω]`` in the world frame."""
        qf, _ = self._full(q, np.zeros(self.n), q_extra, None)
        J = pin.computeFrameJacobian(self.model, self.data, qf, self._ee_fid, _LWA)
        return np.array(J[:, : self.n])

    def effective_mass(self, state: RobotState, J_point: np.ndarray, direction: np.ndarray) -> float:
        """Robot effective mass ``m_r = (u^T J M^-1 J^T u)^-1`` along ``direction`` at a point
        with (3, n) Jacobian ``J_point`` (ISO/TS 15066 eq. A.4)."""
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        Ju = J_point.T @ u
        return float(1.0 / (Ju @ np.linalg.solve(state.M, Ju)))
