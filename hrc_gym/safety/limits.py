"""The robot's own joint limits as hard zeroing-barrier rows (beyond the paper).

The paper's QP (eq. 30) bounds only the torque. Where the human-safety rows push the arm
(a hand faster than the robot can escape, Remark 1) nothing stopped it from being thrown
to 35-52 rad/s; the UR5e's joints are limited to 180 deg/s (π rad/s) and to their position
ranges (``envs_assets/README.md``). Both limits are added to every filter's QP as rows
``A τ + a >= 0`` of the form of eq. (19), with ``q̈ = M^-1 τ + q̈_0`` (:class:`SafetyContext`):

* :class:`JointVelocityLimit`, relative degree one, two linear rows per joint

      h_j^± = q̇_max,j ∓ q̇_j,   ḣ_j^± = ∓q̈_j = ∓(M^-1 τ + q̈_0)_j
      A = ∓(M^-1)_j,           a = ∓q̈_0,j + λ h_j^±

* :class:`JointPositionLimit`, relative degree two, an exponential CBF: with the distance to
  the limit ``h1^+ = q_max - m - q`` (``h1^- = q - q_min - m``, margin ``m``),

      h^± = ḣ1^± + γ h1^± = ∓q̇_j + γ h1^±,   ḣ^± = ∓q̈_j - γ q̇_j (resp. + γ q̇_j)

  ``h^± >= 0`` is the velocity damper ``q̇_j <= γ (q_max - m - q_j)`` of mink's
  ``ConfigurationLimit`` (kevinzakka/mink, ``mink/limits/configuration_limit.py``:
  ``Δq <= gain (q_max - q)``, i.e. ``γ = gain/dt``) lifted to the torque level: the ZCBF
  condition ``ḣ >= -λ h`` on it keeps ``h1 >= 0`` (two real poles ``-λ``, ``-γ``), so the
  joint never reaches its limit while the rows hold.

Both are boxes in ``q̈`` per joint (:meth:`accel_bounds`), which the fallback brake uses.
"""
from __future__ import annotations

import numpy as np

from hrc_gym.robot import names
from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.context import SafetyContext


def _check_limits(lo: np.ndarray, hi: np.ndarray, what: str) -> None:
    if lo.shape != hi.shape or lo.ndim != 1 or not np.all(lo < hi):
        raise ValueError(f"{what}: need 1-D lower < upper limits, got {lo} and {hi}")


def _labels(kind: str, n: int) -> tuple[str, ...]:
    joints = names.ARM_JOINTS[:n] if n <= len(names.ARM_JOINTS) else tuple(f"joint{i + 1}" for i in range(n))
    return tuple(f"{kind}:{j}{s}" for j in joints for s in "+-")


class _JointBox(ZeroingBarrier):
    """Rows ``s_r q̈_j + c_r >= 0`` with ``s = +1, -1`` alternating (rows ``2j``, ``2j+1``)."""

    _sign = np.array([-1.0, 1.0])  # row +: ḣ = -q̈ + ...; row -: ḣ = +q̈ + ...

    def _accel_rows(self, ctx: SafetyContext) -> tuple[np.ndarray, np.ndarray]:
        """``(h (2n,), c (2n,))``: ``ḣ_r = s_r q̈_j + (c_r - λ h_r)`` (subclasses)."""
        raise NotImplementedError

    def terms(self, ctx: SafetyContext):
        h, c = self._accel_rows(ctx)
        n = ctx.Minv.shape[0]
        s = np.tile(self._sign, n)
        idx = np.repeat(np.arange(n), 2)
        Lg = s[:, None] * ctx.Minv[idx]  # s_r e_jᵀ M^-1
        drift = s * ctx.qdd0[idx] + c - self.lam * h
        return h, Lg, drift, self.labels[: 2 * n], {}

    def accel_bounds(self, ctx: SafetyContext) -> tuple[np.ndarray, np.ndarray]:
        """The joint accelerations these rows allow: ``lo <= q̈ <= hi`` (rad/s²)."""
        _, c = self._accel_rows(ctx)
        return -c[1::2], c[0::2]  # row +: -q̈ + c >= 0; row -: q̈ + c >= 0


class JointVelocityLimit(_JointBox):
    """``|q̇_j| <= qd_max,j`` (module docstring). Args: ``qd_max`` (n,) rad/s; ``lam`` 1/s."""

    def __init__(self, qd_max, lam: float = 10.0):
        super().__init__(lam)
        self.qd_max = np.asarray(qd_max, dtype=float).reshape(-1)
        _check_limits(-self.qd_max, self.qd_max, "JointVelocityLimit qd_max")
        self.labels = _labels("qd_lim", self.qd_max.shape[0])

    def _accel_rows(self, ctx: SafetyContext):
        qd = ctx.robot.qd
        h = np.empty(2 * qd.shape[0])
        h[0::2], h[1::2] = self.qd_max - qd, self.qd_max + qd
        return h, self.lam * h


class JointPositionLimit(_JointBox):
    """``q_min + margin <= q <= q_max - margin`` as an exponential CBF (module docstring).

    Args: ``q_min``, ``q_max`` (n,) rad; ``margin`` rad; ``gamma`` (1/s) the velocity-damper
    gain of ``h = ḣ1 + γ h1``; ``lam`` (1/s) the ZCBF gain on ``h``.
    """

    def __init__(self, q_min, q_max, margin: float = 0.05, gamma: float = 5.0, lam: float = 10.0):
        super().__init__(lam)
        if not (np.isfinite(gamma) and gamma > 0):
            raise ValueError(f"JointPositionLimit gamma must be positive, got {gamma}")
        self.gamma = float(gamma)
        self.q_min = np.asarray(q_min, dtype=float).reshape(-1) + float(margin)
        self.q_max = np.asarray(q_max, dtype=float).reshape(-1) - float(margin)
        _check_limits(self.q_min, self.q_max, "JointPositionLimit (q_min + margin, q_max - margin)")
        self.labels = _labels("q_lim", self.q_max.shape[0])

    def _accel_rows(self, ctx: SafetyContext):
        q, qd, g, lam = ctx.robot.q, ctx.robot.qd, self.gamma, self.lam
        h1p, h1m = self.q_max - q, q - self.q_min
        h = np.empty(2 * q.shape[0])
        c = np.empty_like(h)
        h[0::2], h[1::2] = -qd + g * h1p, qd + g * h1m
        c[0::2], c[1::2] = -g * qd + lam * h[0::2], g * qd + lam * h[1::2]
        return h, c
