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

import numba
import numpy as np

from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.kernels import capsule_sphere_kinematics
from hrc_gym.safety.iso15066 import Boundary, v_bar_one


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
        N, nq = len(labels), rs.cap_jac.shape[3]
        e, b = np.empty, self.boundary
        t, d, v, v_bar, h, drift = e(N), e(N), e(N), e(N), e(N), e(N)
        n, J_r, A = e((N, 3)), e((N, nq)), e((N, nq))
        _terms(rs.cap_pos, rs.cap_vel, rs.cap_jac, rs.cap_dJdq, ctx.qdd0, ctx.Minv, hands.p, hands.v, hands.a,
               self.capsule_radii, hands.r, b.v_c, b.a_b, b.eps, b.delta, t, n, d, v, v_bar, h, J_r, A, drift)
        info = {"d": d, "v": v, "v_bar": v_bar, "t": t, "n": n, "J_r": J_r}
        return h, A, drift, labels, info


@numba.njit(cache=True)
def _terms(cap_pos, cap_vel, cap_jac, cap_dJdq, qdd0, Minv, hp, hv, ha, r_r, r_h, v_c, a_b, eps, delta,
           t, n, d, v, v_bar, h, J_r, A, drift):
    """Eqs. (18), (20), (21) for every pair in one compiled pass: the pair kinematics
    (``drift`` first receives ``d̈|_{τ=0}``), then ``h = v - v̄(d)`` and
    ``drift = d̈|_{τ=0} - v̄'(d) v``."""
    capsule_sphere_kinematics(cap_pos, cap_vel, cap_jac, cap_dJdq, qdd0, Minv, hp, hv, ha, r_r, r_h, t, n, d, v, drift, J_r, A)
    for i in range(d.shape[0]):
        vb, vbp = v_bar_one(d[i], v_c, a_b, eps, delta)
        v_bar[i] = vb
        h[i] = v[i] - vb
        drift[i] -= vbp * v[i]
