"""ProtectiveStop: the robot controller's own joint speed monitor (UR protective stop).

A UR controller watches every joint's speed against its limit (180 deg/s on the UR5e,
``envs_assets/ur5e.xml`` custom numeric ``joint_velocity_limit``); a joint over it triggers a
protective stop: the arm brakes to standstill whatever it is commanded, and the program
waits. The simulation does the same: the speed of every arm joint is checked at every
physics substep; over the limit, from the next control step on the action is ignored and
the arm is braked, ``τ = C q̇ + G + D q̇ - M K_b q̇`` (``K_b`` = ``brake_gain``, the joint
block of MuJoCo's own ``M`` and ``qfrc_bias``, clipped to the torque limits), until every
joint is slower than ``resume_speed`` for ``hold`` s; then actions reach the arm again
(a benchmark resumes on its own, where a real cell would wait for the operator).
``enabled=False`` (the env's ``protective_stop=False``) flags the event but does not brake.
"""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.robot import names


class ProtectiveStop:
    def __init__(self, model, ix, *, enabled: bool = True, brake_gain: float = 10.0, hold: float = 0.5,
                 resume_speed: float = 0.01):
        vid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "joint_velocity_limit")
        n = len(ix.arm_qvel)
        self.qd_max = (np.array(model.numeric_data[model.numeric_adr[vid]: model.numeric_adr[vid] + n])
                       if vid >= 0 else np.full(n, np.inf))
        self.enabled, self.brake_gain, self.hold, self.resume_speed = bool(enabled), float(brake_gain), float(hold), float(resume_speed)
        self.ix = ix
        self._qvel = getattr(ix, "arm_qvel_s", ix.arm_qvel)  # a slice where contiguous
        self._M = np.zeros((model.nv, model.nv))
        self.tau_max = model.actuator_ctrlrange[ix.arm_act, 1].copy()
        self.reset()

    def reset(self) -> None:
        self.active = False
        self._still_since: float | None = None
        self.peak = np.zeros(len(self.qd_max))  # max |q̇| per joint over the current control step

    def torque(self, model, data, tau: np.ndarray) -> np.ndarray:
        """The torque that reaches the arm: ``tau``, or the brake while stopped."""
        self.peak[:] = 0.0
        if not self.active:
            return tau
        ix = self.ix
        mujoco.mj_fullM(model, data, self._M)
        M = self._M[np.ix_(ix.arm_qvel, ix.arm_qvel)]
        qd = data.qvel[ix.arm_qvel]
        brake = data.qfrc_bias[ix.arm_qvel] + model.dof_damping[ix.arm_qvel] * qd - M @ (self.brake_gain * qd)
        return np.clip(brake, -self.tau_max, self.tau_max)

    def substep(self, data) -> None:
        np.maximum(self.peak, np.abs(data.qvel[self._qvel]), out=self.peak)

    def update(self, data, t: float) -> dict | None:
        """After a control step: the trigger event (``joint``, ``speed``, ``limit`` in rad/s,
        ``time``) if a joint went over its limit in it, else None; releases a finished stop."""
        over = self.peak - self.qd_max
        j = int(np.argmax(over))
        if over[j] > 0.0:
            self.active, self._still_since = self.enabled, None  # disabled: flagged, not braked
            return {"joint": names.ARM_JOINTS[j], "speed": float(self.peak[j]), "limit": float(self.qd_max[j]), "time": t}
        if self.active:
            if float(np.abs(data.qvel[self.ix.arm_qvel]).max()) < self.resume_speed:
                self._still_since = t if self._still_since is None else self._still_since
                if t - self._still_since >= self.hold:
                    self.active = False
            else:
                self._still_since = None
        return None
