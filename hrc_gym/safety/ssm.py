"""SSMSet: speed-and-separation monitoring, the paper's comparative method II (Sec. IV.C).

The EE speed stays under a separation-dependent limit (NOTES.md erratum of ``h'``):

    v̄_e(d) = v_max                                   d >= d_full
           = v_max (d - d_stop) / (d_full - d_stop)   d_stop < d < d_full
           = 0                                       d <= d_stop
    h' = (v̄_e(d)² - ‖ṗ_e‖²) / 2

with ``d`` the minimum human-robot surface distance over every (capsule, sphere) pair.
Paper: ``v_max = 0.5`` m/s, ``d_full = 0.7`` m, ``d_stop = 0.2`` m. As a zeroing barrier
(eq. 19): ``ḣ' = v̄_e v̄_e'(d) ḋ - ṗ_eᵀ p̈_e`` with ``p̈_e = J_v M^-1 τ + J_v q̈_0 + J̇_v q̇``.
"""
from __future__ import annotations

import numpy as np

from hrc_gym.safety.barrier import ZeroingBarrier
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.geometry import distance_rate, segment_distance_batch


class SSMSet(ZeroingBarrier):
    def __init__(
        self,
        capsule_radii,
        v_max: float = 0.5,
        d_full: float = 0.7,
        d_stop: float = 0.2,
        lam: float = 10.0,
    ):
        super().__init__(lam)
        if not (v_max > 0 and d_full > d_stop >= 0):
            raise ValueError(f"SSM ramp needs v_max > 0 and d_full > d_stop >= 0, got {v_max}, {d_full}, {d_stop}")
        self.capsule_radii = np.asarray(capsule_radii, dtype=float)
        self.v_max, self.d_full, self.d_stop = float(v_max), float(d_full), float(d_stop)

    def speed_limit(self, d):
        """``v̄_e(d)`` (m/s) and its slope ``v̄_e'(d)`` (1/s)."""
        d = np.asarray(d, dtype=float)
        slope = self.v_max / (self.d_full - self.d_stop)
        inside = (d > self.d_stop) & (d < self.d_full)
        v = np.clip(slope * (d - self.d_stop), 0.0, self.v_max)
        return v, np.where(inside, slope, 0.0)

    def min_distance(self, ctx: SafetyContext) -> tuple[float, float]:
        """Minimum surface distance ``d`` (m) over all pairs and its rate ``ḋ`` (m/s)."""
        rs, hands = ctx.robot, ctx.hands
        K, S = len(self.capsule_radii), hands.n
        k, s = np.repeat(np.arange(K), S), np.tile(np.arange(S), K)
        sd = segment_distance_batch(hands.p[s], rs.cap_pos[k, 0], rs.cap_pos[k, 1], self.capsule_radii[k], hands.r[s])
        v = distance_rate(sd, hands.v[s], rs.cap_vel[k, 0], rs.cap_vel[k, 1])
        i = int(np.argmin(sd.d))
        return float(sd.d[i]), float(v[i])

    def terms(self, ctx: SafetyContext):
        rs = ctx.robot
        d, d_dot = self.min_distance(ctx)
        v_lim, slope = self.speed_limit(d)
        pe_dot = rs.ee_vel
        speed2 = float(pe_dot @ pe_dot)
        h = np.array([0.5 * (float(v_lim) ** 2 - speed2)])
        Lg = -(pe_dot @ rs.J_v @ ctx.Minv)[None, :]
        drift = np.array([float(v_lim * slope * d_dot) - float(pe_dot @ (rs.J_v @ ctx.qdd0 + rs.ee_dJdq_v))])
        info = {"d": np.array([d]), "v_limit": np.array([float(v_lim)]), "ee_speed": np.array([np.sqrt(speed2)])}
        return h, Lg, drift, ("ssm",), info
