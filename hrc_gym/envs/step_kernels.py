"""Compiled (numba) kernels of the env's physics substep: the small 3-vector math that numpy
would spend microseconds per call on.

* :func:`drive_force`: :meth:`hrc_gym.human.HandDrive.force_raw` (the bounded PD drive and its
  speed and force limits, same operations in the same order) at substep time ``ts`` of a control
  step, with the command's target ``p + v ts + ½ a ts²``, ``v + a ts``, written into the hand
  body's row of ``xfrc_applied`` (minus the wrench the hand applies at the EE while holding it).
* :func:`hand_capsule_points`: the distance (eq. 5), unit normal (hand -> link) and the
  capsule-surface point nearest to the hand, for every capsule, through the same pair function
  as :func:`hrc_gym.safety.kernels.pair_kinematics` (identical numbers).
"""
from __future__ import annotations

import numba
import numpy as np

from hrc_gym.safety.kernels import _one_pair


@numba.njit(cache=True)
def drive_force(qpos, qvel, iq, iv, cmd, ts, par, f_ee, xfrc, body):
    """Drive force on the hand (N) into ``xfrc[body, :3]``; ``cmd`` rows ``p, v, a`` of the
    command, ``par = (m_h, kp, kd, f_max, v_max, k_v)``, ``f_ee`` subtracted (zeros if the hand
    does not hold the EE), hand position ``qpos[iq:iq+3]``, velocity ``qvel[iv:iv+3]``."""
    m_h, kp, kd, f_max, v_max, k_v = par[0], par[1], par[2], par[3], par[4], par[5]
    f = np.empty(3)
    vv = 0.0
    for i in range(3):
        p_d = cmd[0, i] + cmd[1, i] * ts + 0.5 * cmd[2, i] * ts * ts
        v_d = cmd[1, i] + cmd[2, i] * ts
        v = qvel[iv + i]
        f[i] = m_h * (cmd[2, i] + kp * (p_d - qpos[iq + i]) + kd * (v_d - v))
        vv += v * v
    speed = np.sqrt(vv)
    if speed > 1e-12:
        u0, u1, u2 = qvel[iv] / speed, qvel[iv + 1] / speed, qvel[iv + 2] / speed
        f_par = f[0] * u0 + f[1] * u1 + f[2] * u2
        cap = m_h * k_v * (v_max - speed)
        if f_par > cap:
            f[0] += (cap - f_par) * u0
            f[1] += (cap - f_par) * u1
            f[2] += (cap - f_par) * u2
    norm = np.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
    if norm > f_max:
        s = f_max / norm
        f[0], f[1], f[2] = f[0] * s, f[1] * s, f[2] * s
    for i in range(3):
        xfrc[body, i] = f[i] - f_ee[i]


@numba.njit(cache=True)
def hand_capsule_points(site_xpos, sites, hand, radii, r_h, dist, normal, surface):
    """For every capsule ``k`` (end sites ``sites[k]``, radius ``radii[k]``) and the hand sphere
    at ``hand`` (radius ``r_h``): ``dist[k]`` (m), ``normal[k]`` (unit, hand -> link) and
    ``surface[k]`` (the capsule-surface point facing the hand)."""
    zero = np.zeros(3)
    for k in range(sites.shape[0]):
        a, b = site_xpos[sites[k, 0]], site_xpos[sites[k, 1]]
        t, _, n0, n1, n2, d, _, _, _, _ = _one_pair(hand, zero, zero, a, zero, zero, b, zero, zero, radii[k], r_h)
        dist[k] = d
        normal[k, 0], normal[k, 1], normal[k, 2] = -n0, -n1, -n2
        surface[k, 0] = a[0] + t * (b[0] - a[0]) + radii[k] * n0
        surface[k, 1] = a[1] + t * (b[1] - a[1]) + radii[k] * n1
        surface[k, 2] = a[2] + t * (b[2] - a[2]) + radii[k] * n2
