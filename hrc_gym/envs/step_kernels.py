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


@numba.njit(cache=True)
def normal_row(cdof, body_dofadr, body_dofnum, body_parent, dof_parent, body, n0, n1, n2, c0, c1, c2, sign, out):
    """``out[i] = sign · nᵀ J_p`` along ``body``'s DOF chain (``c = (point - com) x n``, as
    ``mj_jac`` builds ``J_p`` from ``cdof``); DOFs off the chain are left as they are."""
    while body > 0 and body_dofnum[body] == 0:
        body = body_parent[body]
    if body == 0:
        return
    i = body_dofadr[body] + body_dofnum[body] - 1
    while i >= 0:
        cd = cdof[i]
        out[i] = sign * (n0 * cd[3] + n1 * cd[4] + n2 * cd[5] + cd[0] * c0 + cd[1] * c1 + cd[2] * c2)
        i = dof_parent[i]


@numba.njit(cache=True)
def normal_jacobian_rows(cdof, subtree_com, body_root, body_dofadr, body_dofnum, body_parent, dof_parent, bodies, points,
                         normals, idx, rows):
    """``rows[j] = normals[k]ᵀ J_p(points[k])`` for ``k = idx[j]``: the translational Jacobian of
    the point ``points[k]`` fixed to body ``bodies[k]`` (what ``mj_jac`` computes from ``cdof``
    along the body's DOF chain) along the normal."""
    for j in range(idx.shape[0]):
        k = idx[j]
        rows[j, :] = 0.0
        body = bodies[k]
        root = body_root[body]
        o0 = points[k, 0] - subtree_com[root, 0]
        o1 = points[k, 1] - subtree_com[root, 1]
        o2 = points[k, 2] - subtree_com[root, 2]
        n0, n1, n2 = normals[k, 0], normals[k, 1], normals[k, 2]
        c0, c1, c2 = o1 * n2 - o2 * n1, o2 * n0 - o0 * n2, o0 * n1 - o1 * n0  # (point - com) x n
        normal_row(cdof, body_dofadr, body_dofnum, body_parent, dof_parent, body, n0, n1, n2, c0, c1, c2, 1.0, rows[j])


@numba.njit(cache=True)
def pair_stiffness(rows, x, idx, m_h, k, zeta, impedance, D, pairs, m_r, solref):
    """For ``k_ = idx[j]``: the robot's effective mass ``m_r[k_] = 1 / (rows[j] . x[j])``
    (``x = M⁻¹ rowsᵀ``) and the pair's ``solref = (-k_mj, -b_mj)`` of
    :class:`hrc_gym.envs.contact_model.HandContactModel` (module docstring there)."""
    for j in range(idx.shape[0]):
        q = idx[j]
        acc = 0.0
        for c in range(rows.shape[1]):
            acc += rows[j, c] * x[j, c]
        mr = 1.0 / acc if acc > 0.0 else np.inf  # a link that cannot move along n (e.g. on its joint axis)
        m_r[q] = mr
        A = 1.0 / m_h + (1.0 / mr if np.isfinite(mr) else 0.0)
        d = impedance[q]
        Ae = d * A + (1.0 - d) * D[q]
        solref[pairs[q], 0] = -(k * Ae)
        solref[pairs[q], 1] = -(2.0 * zeta * np.sqrt(k / A) * Ae)
