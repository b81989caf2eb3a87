"""UnifiedTaskController: the paper's nominal robot controller (Sec. III.C-E).

Every control step:

1. HRC mode (eq. 27): ``φ = 1`` if ``‖F_h‖ >= ε_F`` else 0. Optional hysteresis
   ``eps_F_exit < ε_F`` (default: none, as in the paper): once physical, stay until
   ``‖F_h‖ < eps_F_exit``. With the paper's single threshold, ``p_d`` freezes when the
   guiding force drops below ``ε_F``, i.e. ``ε_F (1/K_p + 1/K_hp)`` short of the human's
   goal (4.5 cm for ``K_hp = 200`` N/m); a lower exit threshold removes that dead zone.
2. Desired trajectory: contactless, ``p_d`` is the task's reference (shifted by the
   re-plan offset, below); physical, ``ṗ_d = K_F F_h`` (eq. 28) integrated from where
   ``p_d`` was, with ``p̈_d = K_F Ḟ_h`` from a :class:`ForceKalman` (Sec. III.C).
3. When the human lets go (``φ: 1 -> 0``) the task is re-planned from where the guided
   trajectory ended: ``replan="offset"`` (default) keeps the offset
   ``p_d,mod - p_d,task`` for the rest of the current task segment (e.g. place the block
   where the human guided it) and blends it out (min-jerk, ``return_time``) when the
   segment ends, i.e. when the gripper command ``u_d`` next changes; ``replan="return"``
   blends it out right away.
4. Recovery (beyond the paper; ``recover_error=``): after a step the safety filter could
   not solve as asked (``info["filter_status"]`` ``"relaxed"`` or ``"fallback"``), during a
   protective stop, and, until such a recovery has ended, whenever ``‖p_e - p_d‖ >
   recover_error`` (default 0.1 m), the
   reference is re-planned from where the EE is and how it moves: the offset
   ``x0 = p_e - p_d,task``, moving at ``v0 = ṗ_e - ṗ_d,task``, is brought to rest at zero by a
   quintic (:func:`~hrc_gym.motion.quintic_to_rest`: the EE first slows, then returns) over
   ``max(return_time, 1.875 ‖x0‖ / recover_speed, 3.94 ‖v0‖ / recover_accel)`` s: a return
   at about ``recover_speed`` (default 0.25 m/s) and a deceleration of at most
   ``recover_accel`` (default 5 m/s²). Without it, a robot pushed 0.4 m off its path by a
   relaxed stretch snapped back to ``p_d`` at up to 13 rad/s. While the filter is in control
   (``optimal``) and no recovery runs, the reference is the paper's: a TV-ZCBF that moves the
   EE aside (Approach) returns to ``p_d`` as in the paper.
5. The unified task set ``T_t`` (eqs. 25-26) and the orientation set ``T_c`` (eq. 32)
   give the QP of comparative method I (eq. 33): ``min ‖A_t τ + a_t‖² s.t. τ ∈ T_c``,
   within the torque box. A safety filter wrapped around the env re-solves eq. (30)
   with its safety rows added, from :attr:`last` (same state, same rows).

The gripper command ``u`` (``u_d``, opened by ``‖T_h‖ >= ε_T``) is executed by the env's
robot-side :class:`~hrc_gym.control.gripper.GripperLogic`, since actions are torques.
Gains default to the paper's Table I. Reads only ``info`` (the robot's measurements).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hrc_gym._trusted import trusted
from hrc_gym.control import orientation_set, task_set
from hrc_gym.control.kalman import ForceKalman
from hrc_gym.control.kernels import eq33
from hrc_gym.control.orientation_set import OrientationSet
from hrc_gym.control.task_set import TaskSet, _gain, _vec3
from hrc_gym.motion import quintic_to_rest
from hrc_gym.errors import UnknownNameError
from hrc_gym.robot import RobotModel
from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.qp import QPProblem, QPResult, QPSolver

REPLAN_MODES = ("offset", "return")


@dataclass(frozen=True)
class ControllerStep:
    """What the controller computed in one step (read by safety filters and plots)."""

    tau: np.ndarray
    ctx: SafetyContext
    task: Rows
    orientation: Rows
    p_d: np.ndarray
    v_d: np.ndarray
    a_d: np.ndarray
    mode: int
    problem: QPProblem  # eq. (33): the objective of eq. (30) and T_c, without safety rows
    result: QPResult


class UnifiedTaskController:
    def __init__(
        self,
        robot: RobotModel | None = None,
        *,
        dt: float = 0.01,
        K_m=30.0,
        K_d=20.0,
        K_p=100.0,
        K_F=0.0167,
        K_od=20.0,
        K_op=100.0,
        eps_F: float = 3.0,
        eps_F_exit: float | None = None,
        replan: str = "offset",
        return_time: float = 1.0,
        recover_error: float | None = 0.10,
        recover_speed: float = 0.25,
        recover_accel: float = 5.0,
        solver: str | None = None,
    ):
        if replan not in REPLAN_MODES:
            raise UnknownNameError("replan mode", replan, REPLAN_MODES)
        self.robot = robot if robot is not None else RobotModel()
        self.dt = float(dt)
        self.task = TaskSet(K_m, K_d, K_p)
        self.orientation = OrientationSet(K_od, K_op)
        self.K_F = _gain(K_F, "K_F")
        self.eps_F = float(eps_F)
        self.eps_F_exit = self.eps_F if eps_F_exit is None else float(eps_F_exit)
        if not 0 <= self.eps_F_exit <= self.eps_F:
            raise ValueError(f"eps_F_exit must be in [0, eps_F={self.eps_F}], got {eps_F_exit}")
        self.replan, self.return_time = replan, float(return_time)
        if recover_error is not None and not recover_error > 0:
            raise ValueError(f"recover_error must be > 0 m or None, got {recover_error}")
        if not recover_speed > 0:
            raise ValueError(f"recover_speed must be > 0 m/s, got {recover_speed}")
        if not recover_accel > 0:
            raise ValueError(f"recover_accel must be > 0 m/s², got {recover_accel}")
        self.recover_accel = float(recover_accel)
        self.recover_error = None if recover_error is None else float(recover_error)
        self.recover_speed = float(recover_speed)
        self.qp = QPSolver() if solver is None else QPSolver(solver)
        self.kalman = ForceKalman(dt)
        self.reset()

    def reset(self) -> None:
        self.mode = 0
        self.offset = np.zeros(3)
        self._offset_start: np.ndarray | None = None
        self._t_release = 0.0
        self._returning = False
        self._blend = self.return_time
        self._v0 = np.zeros(3)  # offset velocity at the start of the blend (recovery only)
        self.replans = 0  # recoveries started this episode
        self._recovering = False
        self.p_mod: np.ndarray | None = None
        self._u_prev: float | None = None
        self.kalman.reset()
        self.qp.reset()
        self.last: ControllerStep | None = None

    def _reference(self, info: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        p0, v0, a0 = (np.asarray(info[k], dtype=float) for k in ("p_d", "v_d", "a_d"))
        F_h = np.asarray(info["F_h"], dtype=float)
        _, F_dot = self.kalman.update(F_h)
        f = math.sqrt(float(F_h @ F_h))
        physical = f >= (self.eps_F_exit if self.mode == 1 else self.eps_F)  # eq. (27), optional hysteresis
        t = float(info["time"])
        if physical:
            if self.mode == 0 or self.p_mod is None:
                self.p_mod = p0 + self._current_offset(t)[0]
                self._returning = False
            v = self.K_F @ F_h  # eq. (28)
            self.p_mod = self.p_mod + v * self.dt
            self.mode = 1
            return self.p_mod.copy(), v, self.K_F @ F_dot
        if self.mode == 1:  # the human let go: re-plan from where the guided trajectory ended
            self.offset = self.p_mod - p0
            self._offset_start, self._t_release, self._blend, self._v0 = self.offset.copy(), t, self.return_time, np.zeros(3)
        u_d = float(info.get("u_d", 0.0))
        if self.replan == "offset" and self._u_prev is not None and u_d != self._u_prev and np.any(self.offset):
            self._offset_start, self._t_release, self._returning = self.offset.copy(), t, True  # segment ended
            self._blend, self._v0 = self.return_time, np.zeros(3)
        self._u_prev = u_d
        self.mode = 0
        off, doff, ddoff = self._current_offset(t)
        if self.recover_error is not None and "ee_pos" in info:
            p_e = np.asarray(info["ee_pos"], dtype=float)
            failed = info.get("filter_status", "optimal") in ("relaxed", "fallback") or info.get("protective_stop_active", False)
            recovering = self._recovering and t - self._t_release < self._blend
            self._recovering = recovering
            dev = p_e - p0 - off
            if failed or (recovering and math.sqrt(float(dev @ dev)) > self.recover_error):  # step 4
                self.offset = p_e - p0
                v_e = np.asarray(info.get("ee_vel", v0), dtype=float)
                self._offset_start, self._t_release, self._returning = self.offset.copy(), t, True
                self._v0 = v_e - v0
                self._blend = max(self.return_time, 1.875 * float(np.linalg.norm(self.offset)) / self.recover_speed,
                                  3.94 * float(np.linalg.norm(self._v0)) / self.recover_accel)
                self.replans += 1
                self._recovering = True
                off, doff, ddoff = self._current_offset(t)
        return p0 + off, v0 + doff, a0 + ddoff

    def _current_offset(self, t: float):
        returning = self.replan == "return" or getattr(self, "_returning", False)
        if not returning or self._offset_start is None:
            return self.offset, np.zeros(3), np.zeros(3)
        p, v, a = quintic_to_rest(self._offset_start, self._v0, t - self._t_release, self._blend)
        self.offset = p
        return p, v, a

    def __call__(self, info: dict) -> np.ndarray:
        r = self.robot
        s = r.compute(info["q"], info["qd"], info.get("q_fingers"), info.get("qd_fingers"), info.get("payload", 0.0))
        ctx = SafetyContext.build(s, info["F_h"], info["T_h"])
        p_d, v_d, a_d = self._reference(info)
        R_d = np.asarray(info["R_d"], dtype=np.float64)
        if R_d.shape != (3, 3):
            raise ValueError(f"info['R_d'] must be a (3, 3) rotation matrix, got shape {R_d.shape}")
        # T_t (eq. 26), T_c (eq. 32) and eq. (33)'s objective in one compiled call (control/kernels.py)
        n, e, ts, os_ = r.n, np.empty, self.task, self.orientation
        A_t, a_t, err, err_dot, A_c, a_c, e_o, e_o_dot = e((3, n)), e(3), e(3), e(3), e((3, n)), e(3), e(3), e(3)
        P, q, b = e((n, n)), e(n), e(3)
        eq33(s.J_v, s.J_w, ctx.Minv, ctx.qdd0, s.ee_pos, s.ee_vel, s.ee_rot, s.ee_omega, s.ee_dJdq_v, s.ee_dJdq_w,
             _vec3(p_d), _vec3(v_d), _vec3(a_d), ctx.F_h, R_d, _vec3(info["w_d"]), _vec3(info["dw_d"]), ts.K_m_inv,
             ts.K_d, ts.K_p, os_.K_od, os_.K_op, A_t, a_t, err, err_dot, A_c, a_c, e_o, e_o_dot, P, q, b)
        task = trusted(Rows, A=A_t, a=a_t, labels=task_set.LABELS, equality=True, info={"e": err, "e_dot": err_dot})
        orient = trusted(Rows, A=A_c, a=a_c, labels=orientation_set.LABELS, equality=True,
                         info={"e_o": e_o, "e_o_dot": e_o_dot})
        prob = QPProblem.trusted(P, q, e((0, n)), e(0), A_c, b, -r.tau_max, r.tau_max)
        res = self.qp.solve(prob, fallback=lambda: s.bias + s.damping * s.qd)  # hold still if even the QP fails
        self.last = ControllerStep(res.x, ctx, task, orient, p_d, v_d, a_d, self.mode, prob, res)
        return res.x.copy()
