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

from hrc_gym._trusted import trusted
from hrc_gym.assets import asset_path
from hrc_gym.robot import names
from hrc_gym.robot.arm_kernel import arm_state, joint_placements, mass_points

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _bytes(x) -> bytes | None:
    """Memo key of one input: its float64 bytes (``None`` stays ``None``)."""
    if x is None:
        return None
    if type(x) is not np.ndarray or x.dtype != np.float64:
        x = np.asarray(x, dtype=np.float64)
    return x.tobytes()


_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _chain(model: pin.Model, n: int):
    """Parents, constant joint placements and unit axes of the first ``n`` (revolute) joints,
    in the form of :func:`~hrc_gym.robot.arm_kernel.joint_placements`; checked against
    Pinocchio's own forward kinematics at a random configuration."""
    axis = np.zeros((n, 3))
    for j in range(1, n + 1):
        kind = model.joints[j].shortname()
        if kind in _AXES:
            axis[j - 1] = _AXES[kind]
        elif kind == "JointModelRevoluteUnaligned":
            axis[j - 1] = model.joints[j].extract().axis
        else:
            raise ValueError(f"arm joint {model.names[j]!r} is {kind}; only revolute arm joints are supported")
    parent = np.array([model.parents[j] for j in range(1, n + 1)], dtype=np.int64)
    if np.any(parent >= np.arange(1, n + 1)):
        raise ValueError("arm joints must be ordered parent before child")
    R0 = np.array([model.jointPlacements[j].rotation for j in range(1, n + 1)])
    t0 = np.array([model.jointPlacements[j].translation for j in range(1, n + 1)])
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, model.nq)
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    R, o = np.empty((n, 3, 3)), np.empty((n, 3))
    joint_placements(q[:n], parent, R0, t0, axis, R, o)
    ref = [data.oMi[j] for j in range(1, n + 1)]
    err = max(np.abs(R - np.array([X.rotation for X in ref])).max(), np.abs(o - np.array([X.translation for X in ref])).max())
    if not err < 1e-9:
        raise ValueError(f"compiled joint placements disagree with Pinocchio by {err:.3g}")
    return parent, R0, t0, axis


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
    Minv: np.ndarray  # (n, n) M^-1
    qdd_free: np.ndarray  # (n,) -M^-1 (C q̇ + G + D q̇): joint acceleration at τ = 0, no external wrench, rad/s^2
    bias: np.ndarray  # (n,) C(q, q̇) q̇ + G(q), N m
    damping: np.ndarray  # (n,) joint viscous friction coefficients, N m s/rad (shared, read-only)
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
    cap_djac: np.ndarray  # (K, 2, 3, n) J̇ of the end points (d/dt cap_jac), m/s per rad
    q_extra: np.ndarray | None = None  # (n_extra,) finger state the state was evaluated at
    qd_extra: np.ndarray | None = None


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
        if self.model.nq != self.model.nv:
            raise ValueError(f"{path}: only 1-DOF joints are supported (nq = {self.model.nq}, nv = {self.model.nv})")
        self._zero_extra = np.zeros(self.n_extra)
        self._qf, self._vf = np.zeros(self.model.nq), np.zeros(self.model.nv)
        # Geometry and limits read from the same file through MuJoCo's compiler.
        mj = mujoco.MjModel.from_xml_path(str(path))
        self.capsule_names: tuple[str, ...] = tuple(
            c for c in names.CAPSULES if mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, names.capsule_geom(c)) >= 0
        )
        self.capsule_radii = np.array([mj.geom(names.capsule_geom(c)).size[0] for c in self.capsule_names])
        self.tau_max = np.array([mj.actuator(a).ctrlrange[1] for a in names.ARM_MOTORS])
        self.q_min = np.array([mj.joint(j).range[0] for j in names.ARM_JOINTS])
        self.q_max = np.array([mj.joint(j).range[1] for j in names.ARM_JOINTS])
        # Joint speed limits (rad/s): the custom numeric "joint_velocity_limit" (MuJoCo has none).
        vid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_NUMERIC, "joint_velocity_limit")
        self.qd_max = np.array(mj.numeric_data[mj.numeric_adr[vid]: mj.numeric_adr[vid] + self.n]) if vid >= 0 else np.full(self.n, np.inf)
        self.damping = np.array(self.model.damping[: self.n])
        self._ee_fid = self.model.getFrameId(names.EE_SITE)
        # Every point the safety layer needs (TCP, then the capsule ends) as (parent joint,
        # local position); the arm is a serial chain, so the Jacobian of a point on joint j's
        # body uses columns 0..j-1.
        K = len(self.capsule_names)
        cap_fids = [self.model.getFrameId(s) for c in self.capsule_names for s in names.capsule_sites(c)]
        ee_frame = self.model.frames[self._ee_fid]
        cap_frames = [self.model.frames[f] for f in cap_fids]
        if max(int(f.parentJoint) for f in [ee_frame, *cap_frames]) > self.n:
            raise ValueError("capsule and TCP sites must sit on arm bodies")
        self._ee_joint = int(ee_frame.parentJoint)
        self._ee_local = np.array(ee_frame.placement.translation, dtype=float)
        self._ee_local_rot = np.array(ee_frame.placement.rotation, dtype=float)
        self._cap_joint = np.array([int(f.parentJoint) for f in cap_frames], dtype=np.int64).reshape(K, 2)
        self._cap_local = np.array([f.placement.translation for f in cap_frames], dtype=float).reshape(K, 2, 3)
        # The kinematic chain for the compiled joint placements (arm_kernel docstring).
        self._parent, self._R0, self._t0, self._axis = _chain(self.model, self.n)
        self.damping.flags.writeable = False
        self._last_key: tuple | None = None  # memo of the last compute() (a pure function)
        # Payload: a point mass at the TCP added to the TCP's body (the held block).
        self._tcp_joint = int(self.model.frames[self._ee_fid].parentJoint)
        self._tcp_local = pin.SE3(np.eye(3), np.array(self.model.frames[self._ee_fid].placement.translation))
        self._bare_inertia = self.model.inertias[self._tcp_joint].copy()
        self.payload = 0.0
        self._last_state: RobotState | None = None
        self._geo = None  # buffers of inertia_geometry
        self._cdata = None  # Pinocchio data and input buffers of coriolis_matrix
        self._mdot: tuple | None = None  # memo of coriolis_matrix: (state, C)

    @property
    def n_capsules(self) -> int:
        return len(self.capsule_names)

    def _full(self, q, qd, q_extra, qd_extra) -> tuple[np.ndarray, np.ndarray]:
        """Full-model configuration (arm, then extra joints; 0 if not given), fresh arrays."""
        n = self.n
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        if q.shape != (n,) or qd.shape != (n,):
            raise ValueError(f"q and qd must have shape ({n},), got {q.shape} and {qd.shape}")
        zero = self._zero_extra
        qf = np.concatenate((q, zero if q_extra is None else np.asarray(q_extra, dtype=float).reshape(-1)))
        vf = np.concatenate((qd, zero if qd_extra is None else np.asarray(qd_extra, dtype=float).reshape(-1)))
        if qf.shape[0] != self.model.nq or vf.shape[0] != self.model.nv:
            raise ValueError(f"the extra joints need {self.n_extra} values, got {qf.shape[0] - n} and {vf.shape[0] - n}")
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
        self.forget()

    def forget(self) -> None:
        """Drop the memo of the last :meth:`compute` (the next call evaluates afresh)."""
        self._last_key = None
        self._mdot = None

    def compute(self, q, qd, q_extra=None, qd_extra=None, payload: float = 0.0) -> RobotState:
        """Evaluate every quantity at ``(q, q̇)`` (arm) and the finger state (default 0).

        Three Pinocchio passes (``crba``: M; ``nonLinearEffects``: C q̇ + G;
        ``computeJointJacobiansTimeVariation``: the world joint Jacobians and their time
        derivative), then everything else in one call of the compiled
        :func:`~hrc_gym.robot.arm_kernel.arm_state`.
        """
        if payload != self.payload:
            self.set_payload(payload)
        key = (_bytes(q), _bytes(qd), _bytes(q_extra), _bytes(qd_extra))
        if key == self._last_key:  # same state as the last call (controller, then filter)
            return self._last_state
        model, data = self.model, self.data
        n, K = self.n, self.n_capsules
        nb, ne = 8 * n, 8 * self.n_extra  # expected float64 byte counts
        if len(key[0]) != nb or len(key[1]) != nb or (key[2] is not None and len(key[2]) != ne) or (
                key[3] is not None and len(key[3]) != ne):
            self._full(q, qd, q_extra, qd_extra)  # raises the descriptive shape error
            raise ValueError(f"extra joints need {self.n_extra} values each")
        qf, vf = self._qf, self._vf  # Pinocchio's input buffers (the state gets copies)
        qf[:n], vf[:n] = q, qd
        qf[n:] = 0.0 if q_extra is None else q_extra
        vf[n:] = 0.0 if qd_extra is None else qd_extra
        pin.crba(model, data, qf)  # data.M (upper triangle at least)
        pin.nonLinearEffects(model, data, qf, vf)  # data.nle = C q̇ + G
        pin.computeJointJacobiansTimeVariation(model, data, qf, vf)  # kinematics, data.J (WORLD), data.dJ
        e = np.empty
        st = trusted(  # a RobotState without the dataclass __init__ (every field set here)
            RobotState, q=qf[:n].copy(), qd=vf[:n].copy(), M=e((n, n)), Minv=e((n, n)), qdd_free=e(n), bias=e(n),
            damping=self.damping, ee_pos=e(3), ee_rot=e((3, 3)), ee_vel=e(3), ee_omega=e(3), J_v=e((3, n)), J_w=e((3, n)),
            ee_dJdq_v=e(3), ee_dJdq_w=e(3), cap_pos=e((K, 2, 3)), cap_vel=e((K, 2, 3)), cap_jac=e((K, 2, 3, n)),
            cap_dJdq=e((K, 2, 3)), cap_djac=e((K, 2, 3, n)), q_extra=qf[n:].copy(), qd_extra=vf[n:].copy(),
        )
        arm_state(
            st.q, st.qd, data.M, data.nle, data.J, data.dJ, self.damping, self._parent, self._R0, self._t0,
            self._axis, self._ee_joint, self._ee_local, self._ee_local_rot, self._cap_joint, self._cap_local,
            st.M, st.Minv, st.bias, st.qdd_free, st.ee_pos, st.ee_rot, st.ee_vel, st.ee_omega, st.J_v, st.J_w,
            st.ee_dJdq_v, st.ee_dJdq_w, st.cap_pos, st.cap_vel, st.cap_jac, st.cap_dJdq, st.cap_djac,
        )
        self._last_key, self._last_state = key, st
        return st

    def __getstate__(self) -> dict:
        # inertia_geometry's buffers hold numpy views of Pinocchio Data; a copy of a view no
        # longer aliases the copied Data, so they are dropped and rebuilt on first use.
        return {**self.__dict__, "_geo": None, "_cdata": None, "_mdot": None}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def inertia_geometry(self, q, q_extra=None, slot: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M^-1, cap_pos, cap_jac)`` at ``q`` alone (``crba`` and the joint Jacobians on a
        second Pinocchio data, then one compiled call); does not touch :meth:`compute`'s memo.
        The arrays are this ``slot``'s buffers (0 or 1), overwritten by its next call. The
        TV-ZCBF rows difference the robot's effective mass with it (``safety/tvzcbf.py``)."""
        if self._geo is None:
            n, K = self.n, self.n_capsules
            self._geo = []
            for _ in range(2):
                data = self.model.createData()  # data.M, data.J: numpy views of Pinocchio's buffers
                qf = self._qf.copy()
                self._geo.append((data, data.M, data.J, np.empty((n, n)), np.empty((n, n)), np.empty((K, 2, 3)),
                                  np.empty((K, 2, 3, n)), qf, qf[: self.n]))
        data, M_upper, J, M, Minv, cap_pos, cap_jac, qf, q_arm = self._geo[slot]
        qf[: self.n] = q
        qf[self.n:] = 0.0 if q_extra is None else q_extra
        pin.crba(self.model, data, qf)
        pin.computeJointJacobians(self.model, data, qf)
        mass_points(q_arm, M_upper, J, self._parent, self._R0, self._t0, self._axis, self._cap_joint,
                    self._cap_local, M, Minv, cap_pos, cap_jac)
        return Minv, cap_pos, cap_jac

    def coriolis_matrix(self, state: RobotState) -> np.ndarray:
        """Pinocchio's Coriolis matrix ``C`` (nv, nv: arm, then fingers) at ``state``, with
        ``C q̇ + G = bias`` and ``Ṁ = C + Cᵀ``. One ``computeCoriolisMatrix`` pass on a separate
        Pinocchio data, memoised per state; a view of that data, overwritten by the next state."""
        memo = self._mdot
        if memo is not None and memo[0] is state:
            return memo[1]
        if self._cdata is None:
            self._cdata = (self.model.createData(), np.zeros(self.model.nq), np.zeros(self.model.nv))
        data, qf, vf = self._cdata
        n = self.n
        qf[:n], vf[:n] = state.q, state.qd
        qf[n:] = 0.0 if state.q_extra is None else state.q_extra
        vf[n:] = 0.0 if state.qd_extra is None else state.qd_extra
        pin.computeCoriolisMatrix(self.model, data, qf, vf)
        C = data.C
        self._mdot = (state, C)
        return C

    def mass_matrix_rate(self, state: RobotState) -> np.ndarray:
        """``Ṁ`` (n, n) of the arm block at ``state``: ``C + Cᵀ`` (skew-symmetry of ``Ṁ - 2C``),
        the fingers moving at ``qd_extra`` (the TV-ZCBF rows' ``ẇ``, :mod:`hrc_gym.safety.tvzcbf`)."""
        C = self.coriolis_matrix(state)[: self.n, : self.n]
        return C + C.T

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
