"""Muscle-like bounded PD drive that pushes the simulated hand sphere toward a command."""

from __future__ import annotations

import numpy as np

from hrc_gym.validate import as_float
from hrc_gym.human.context import HandCommand, as_vec3

__all__ = ["HandDrive"]


class HandDrive:
    """Force on the hand sphere (N, world frame) that tracks a :class:`HandCommand`.

    The hand is a free dynamic sphere of mass ``m_h`` whose weight the simulator
    compensates; this drive adds the "arm muscle" force::

        a_cmd = a_d + kp (p_d - p) + kd (v_d - v),    F = m_h a_cmd

    then two limits:

    * speed: the component of F along v is capped at ``m_h k_v (v_max - |v|)``.
      It only bites above ``v_max - f_max / (m_h k_v)`` (1.33 m/s with the
      defaults) and only on a speed-increasing force; at or above ``v_max`` it removes any
      speed-increasing component and adds a restoring deceleration, so the speed
      converges to ``<= v_max`` without overshoot (for ``k_v dt <= 1``);
    * force: ``|F| <= f_max`` (scaled down along its direction).

    Defaults and sources:

    * ``m_h = 5.6`` kg: the whole arm, i.e. the sum of the ISO/TS 15066 (Table A.3)
      effective masses of hand/fingers (0.6 kg), lower arm (2 kg) and upper arm (3 kg).
    * ``kp = 400`` 1/s^2, ``kd = 40`` 1/s: critically damped, natural frequency
      20 rad/s (~3 Hz), the order of the bandwidth of voluntary arm movements.
      The gains are per unit mass on purpose: the force is ``m_h a_cmd``, so the env
      (which passes the body region's ``m_h``, the mass it also gives the simulated
      sphere) keeps the same natural frequency ``sqrt(kp)`` and damping ratio
      ``kd / (2 sqrt(kp))`` for every region; the stiffness with which the drive holds
      the body part, ``m_h kp`` N/m, scales with its mass (0.24 kN/m for ``hand_finger``,
      2.2 kN/m for the paper's 5.6 kg, 30 kN/m for a 75 kg leg).
    * ``f_max = 150`` N: a sustained arm push, of the order of the ISO/TS 15066
      quasi-static force limits for hand and arm (140-160 N, Table A.2).
    * ``v_max = 2.0`` m/s: hand approach speed of ISO 13855 (K = 2000 mm/s).
    * ``k_v = 40`` 1/s: speed-limit gain (= kd).
    """

    def __init__(
        self,
        *,
        m_h: float = 5.6,
        kp: float = 400.0,
        kd: float = 40.0,
        f_max: float = 150.0,
        v_max: float = 2.0,
        k_v: float = 40.0,
    ) -> None:
        self.m_h = as_float(m_h, "m_h", low=0.0, strict=True)
        self.kp = as_float(kp, "kp", low=0.0)
        self.kd = as_float(kd, "kd", low=0.0)
        self.f_max = as_float(f_max, "f_max", low=0.0, strict=True)
        self.v_max = as_float(v_max, "v_max", low=0.0, strict=True)
        self.k_v = as_float(k_v, "k_v", low=0.0, strict=True)

    def force(self, p: np.ndarray, v: np.ndarray, cmd: HandCommand) -> np.ndarray:
        """Drive force (N, shape (3,)) for hand position ``p`` (m) and velocity ``v`` (m/s)."""
        return self.force_raw(as_vec3(p, "p"), as_vec3(v, "v"), cmd.p, cmd.v, cmd.a)

    def force_raw(self, p: np.ndarray, v: np.ndarray, p_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> np.ndarray:
        """:meth:`force` without input validation (the env's physics loop; arrays (3,))."""
        a_cmd = a_d + self.kp * (p_d - p) + self.kd * (v_d - v)
        f = self.m_h * a_cmd
        speed = float(np.linalg.norm(v))
        if speed > 1e-12:
            u = v / speed
            f_par = float(f @ u)
            cap = self.m_h * self.k_v * (self.v_max - speed)
            if f_par > cap:
                f = f + (cap - f_par) * u
        norm = float(np.linalg.norm(f))
        if norm > self.f_max:
            f = f * (self.f_max / norm)
        return f

    def __repr__(self) -> str:
        return (
            f"HandDrive(m_h={self.m_h}, kp={self.kp}, kd={self.kd}, "
            f"f_max={self.f_max}, v_max={self.v_max}, k_v={self.k_v})"
        )
