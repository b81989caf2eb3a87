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
        self.r = float(r)
        self.reset()

    def reset(self, F0=None) -> None:
        self.x = np.zeros((2, 3))  # rows: F, Ḟ; columns: axes
        if F0 is not None:
            self.x[0] = np.asarray(F0, dtype=float)
        self.P = np.diag([self.r, 1e4])

    def update(self, z) -> tuple[np.ndarray, np.ndarray]:
        """Feed one measurement (3,) N; return the estimates ``(F_h, Ḟ_h)``."""
        z = np.asarray(z, dtype=float)
        x = self.F @ self.x
        P = self.F @ self.P @ self.F.T + self.Q
        S = P[0, 0] + self.r
        K = P[:, 0] / S
        x = x + np.outer(K, z - x[0])
        self.P = P - np.outer(K, P[0, :])
        self.x = x
        return x[0].copy(), x[1].copy()
