"""TVZCBFSet: the safety control set ``T_s`` of the proposed method (eqs. 18-24).

One time-varying zeroing barrier per (link capsule i × human sphere j):

    h_ij = v_ij - v̄(d_ij)                                                    (18)

with ``d_ij`` the sphere-capsule surface distance (eq. 5), ``v_ij = ḋ_ij`` (eq. 6) and
``v̄`` the ISO/TS 15066 boundary (eq. 13, :class:`~hrc_gym.safety.iso15066.Boundary`).
Differentiating (NOTES.md, "TV-ZCBF row", with the corrected signs of eq. 21):

    ḣ = d̈ - v̄'(d) v,   d̈ = J_r q̈ + d̈|_{q̈=0},   J_r = -nᵀ((1-t) J_a + t J_b)
    A_ij = J_r M^-1                                                           (20)
    a_ij = d̈|_{τ=0} - v̄'(d) v + λ h,   d̈|_{τ=0} = J_r q̈_0 + d̈|_{q̈=0}      (21), (22)

where ``d̈|_{τ=0}`` is evaluated with the end-point accelerations the robot would have at
``τ = 0`` (``J q̈_0 + J̇ q̇``) and the hand's (tracked) acceleration. Rows: ``A τ + a >= 0``.
"""
from __future__ import annotations

import numpy as np

from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.kernels import capsule_sphere_kinematics
from hrc_gym.safety.iso15066 import Boundary


class TVZCBFSet(ZeroingBarrier):
    """Args:
    boundary: the velocity boundary ``v̄(d)`` (body region, ``a_b``, ``ε``).
    capsule_names, capsule_radii: the robot's link capsules (from :class:`RobotModel`).
    lam: ``λ`` of eq. (19) (paper: 10 1/s).
    """

    def __init__(self, boundary: Boundary, capsule_names, capsule_radii, lam: float = 10.0):
        super().__init__(lam)
        self.boundary = boundary
        self.capsule_names = tuple(capsule_names)
        self.capsule_radii = np.asarray(capsule_radii, dtype=float)
        if self.capsule_radii.shape != (len(self.capsule_names),):
            raise ValueError("one radius per capsule is required")
        self._labels_for: dict[int, tuple[str, ...]] = {}

    def _labels(self, S: int) -> tuple[str, ...]:
        """Row labels, row ``k * S + s`` for capsule ``k`` and sphere ``s``."""
        if S not in self._labels_for:
            self._labels_for[S] = tuple(c if S == 1 else f"{c}@{s}" for c in self.capsule_names for s in range(S))
        return self._labels_for[S]

    def terms(self, ctx: SafetyContext):
        rs, hands = ctx.robot, ctx.hands
        labels = self._labels(hands.n)
        N = len(labels)
        # End-point accelerations at τ = 0: J q̈_0 + J̇ q̇, shape (K, 2, 3).
        acc0 = rs.cap_jac @ ctx.qdd0 + rs.cap_dJdq
        t, d, v, ddot0 = np.empty(N), np.empty(N), np.empty(N), np.empty(N)
        n, J_r = np.empty((N, 3)), np.empty((N, rs.cap_jac.shape[3]))
        capsule_sphere_kinematics(
            rs.cap_pos, rs.cap_vel, acc0, rs.cap_jac, hands.p, hands.v, hands.a, self.capsule_radii, hands.r, t, n, d, v, ddot0, J_r
        )
        v_bar, v_bar_prime = self.boundary.v_bar_and_prime(d)
        h = v - v_bar
        drift = ddot0 - v_bar_prime * v
        info = {"d": d, "v": v, "v_bar": v_bar, "t": t, "n": n, "J_r": J_r}
        return h, J_r @ ctx.Minv, drift, labels, info
