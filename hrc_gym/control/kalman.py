"""ForceKalman: estimates ``F_h`` and its rate ``Ḟ_h`` from the force sensor (Sec. III.C).

The paper feeds the measured force through a Kalman filter to get ``Ḟ_h`` for
``p̈_d = K_F Ḟ_h`` (eq. 28). Model, per axis, discrete at the control period ``dt``:
state ``x = [F, Ḟ]``, constant-rate dynamics driven by white force jerk of spectral
density ``q`` (N²/s³), measurement ``z = F + noise`` of variance ``r`` (N²):

    x⁺ = [[1, dt], [0, 1]] x,  Q = q [[dt³/3, dt²/2], [dt²/2, dt]],  H = [1, 0].

Defaults: ``r = 0.25`` N² (0.5 N sensor noise, the UR5e F/T sensor's order), ``q = 1e3``
N²/s³: unbiased rate, ±3.7 N/s noise on a 0.5 N-noise ramp, 90% of a force step
in 3 steps (tests/control/test_kalman.py). The three axes are independent
and share one covariance, so the gain is computed once per step.
"""
from __future__ import annotations

import numpy as np


class ForceKalman:
    def __init__(self, dt: float, q: float = 1e3, r: float = 0.25):
        if not (dt > 0 and q > 0 and r > 0):
            raise ValueError(f"ForceKalman needs dt, q, r > 0, got {dt}, {q}, {r}")
        self.dt = float(dt)
        self.F = np.array([[1.0, dt], [0.0, 1.0]])
        self.Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        self._q = (float(self.Q[0, 0]), float(self.Q[0, 1]), float(self.Q[1, 1]))
        self.r = float(r)
        self.reset()

    def reset(self, F0=None) -> None:
        self.x = np.zeros((2, 3))  # rows: F, Ḟ; columns: axes
        if F0 is not None:
            self.x[0] = np.asarray(F0, dtype=float)
        self._p = (self.r, 0.0, 1e4)  # the shared covariance (P00, P01, P11)

    @property
    def P(self) -> np.ndarray:
        """The shared 2x2 state covariance."""
        p00, p01, p11 = self._p
        return np.array([[p00, p01], [p01, p11]])

    def update(self, z) -> tuple[np.ndarray, np.ndarray]:
        """Feed one measurement (3,) N; return the estimates ``(F_h, Ḟ_h)``. The 2x2
        covariance algebra (predict ``F P Fᵀ + Q``, gain ``K = P Hᵀ / S``, ``P - K H P``) is
        written out in scalars."""
        z = np.asarray(z, dtype=float)
        dt, (q00, q01, q11), (p00, p01, p11) = self.dt, self._q, self._p
        f0 = self.x[0] + dt * self.x[1]  # x⁻ = F x
        f1 = self.x[1]
        m00 = p00 + 2.0 * dt * p01 + dt * dt * p11 + q00  # P⁻ = F P Fᵀ + Q
        m01 = p01 + dt * p11 + q01
        m11 = p11 + q11
        S = m00 + self.r
        k0, k1 = m00 / S, m01 / S
        innov = z - f0
        x = np.empty((2, 3))
        x[0] = f0 + k0 * innov
        x[1] = f1 + k1 * innov
        self._p = (m00 - k0 * m00, m01 - k0 * m01, m11 - k1 * m01)
        self.x = x
        return x[0].copy(), x[1].copy()
