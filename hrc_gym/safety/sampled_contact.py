"""The in-contact boundary in sampled-data form: bound the state at the END of the control step.

Why
---
The TV-ZCBF rows (eq. 19) enforce ``ḣ >= -λ h`` at the sampling instant, and the torque is then
held for the whole control step ``Δt`` (10 ms, zero-order hold). Inside contact the boundary
(:mod:`hrc_gym.safety.contact_boundary`) falls from ``v̄_c`` (~ -0.25 m/s) at ``d = 0`` to ``0`` at
``δ_max = 0.8 F_c / k`` (1.49 mm for the paper's hand): a link at ``|v̄_c|`` crosses that whole
band in ~6 ms, less than one step. At ``d = 0`` the boundary's slope is ~0 (C¹ with the free
space), so the continuous-time row asks for almost no braking there, and the link coasts past
``δ_max`` before the next sample (measured: 6 upper-arm steps called ``optimal`` ended 1.6-1.7 mm
deep, 0.017-0.037 m/s beyond ``v̄``). No C¹ boundary that joins ``v̄_c`` at ``d = 0`` to ``0`` at
``δ_max`` can be tracked by a 100 Hz hold: the band is shorter than one step's travel.

The bound
---------
For a row whose step can end in contact, the relative acceleration along the row's normal under
the held torque is ``α(τ) = A_i τ + b_i`` (``A_i = J_r M⁻¹`` of eq. 20, ``b_i = d̈|_{τ=0}``: the
drift before the boundary terms, the hand's acceleration *away* from the link dropped), linear
in ``τ``. Holding ``α`` over the step predicts the end state exactly to first order:

    v⁺ = v + α Δt,   d⁺ = d + v Δt + ½ α Δt²,   w⁺ = w + ẇ Δt

and the sampled-data condition is the discrete image of ``ḣ >= -λ h`` over one step,

    h⁺ = v⁺ - v̄(d⁺, w⁺) >= e^{-λ Δt} h                                                (E)

plus the penetration inside the step: ``d(t) >= -δ_max`` for ``t ∈ [0, Δt]``               (P)

Both are *one* lower bound on the scalar ``α``: ``∂h⁺/∂α = Δt (1 - ½ Δt ∂v̄/∂d) > 0`` because
``∂v̄/∂d <= 1.3`` 1/s everywhere (the boundary only rises where eq. 13's tanh blends, by at most
``(v_b - v_c)/(2ε)``) while ``2/Δt = 200`` 1/s, so (E) holds iff ``α >= α_E``, the unique root
(safeguarded Newton); (P) is ``α >= max_t 2(-δ_max - d - v t)/t²``, in closed form. So the row
stays linear: with the continuous-time row ``α >= α_ct``, the sampled row is
``A_i τ + b_i - max(α_ct, α_E, α_P) >= 0``, i.e. its constant becomes
``a_i + min(0, α_ct - max(α_E, α_P))`` — same ``A_i``, never looser, one row per pair.

Which rows: the penetration-bounded pairs (``δ_max < ∞``) whose continuous-time row admits a
torque that ends the step in contact, ``d + v Δt + ½ α_ct Δt² < 0``. Every other row — free
space, the paper's unbounded boundary (``contact_margin=None``), the gripper while the hand holds
it — keeps eq. (19) exactly (every torque it admits ends the step outside contact: ``d⁺`` grows
with ``α``).

Condition under which it holds
------------------------------
(E) and (P) hold at the end of (and during) the step if the true relative acceleration along
``n`` is at least the predicted ``α`` over the step. What is neglected, and its sign:

* the contact's own spring and damper force, which only push the pair apart (``d̈`` up): the
  prediction has *more* penetration and a *faster* approach than the physics — conservative
  (``h⁺`` grows with ``v⁺`` and, since ``∂v̄/∂d <= 1.3 ≪ 1/Δt``, with ``d⁺``);
* the hand's acceleration away from the link (dropped: it may end within the step) — conservative;
* the change of ``M(q)``, ``J_r``, ``J̇ q̇`` and of the hand's acceleration toward the link within the
  step: second order, ``O(|q̇| Δt · |α|)`` in ``α`` (~0.1 m/s² at 20 m/s² and 0.6 rad/s: ~1 mm/s in
  ``v⁺``, 6 µm in ``d⁺``), and the hand's jerk, which no model of the human bounds here.

The continuous-time condition is kept as well (the FD-tested eq. 19 row), so the row certifies
both. ``Δt`` is the env's control period (``TVZCBFSet(sample_time=...)``; ``None`` = the
continuous-time rows only).
"""
from __future__ import annotations

import numba
import numpy as np

from hrc_gym.safety.contact_boundary import row_boundary, row_v_c

__all__ = ["sampled_bounds", "end_state_root"]

_NEWTON_ITERS = 60


@numba.njit(cache=True, inline="always")
def _h_end(alpha, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret):
    """``(h⁺(α) = v⁺ - v̄(d⁺), ∂h⁺/∂α)`` of the constant-acceleration prediction (module docstring)."""
    dp = d + v * dt + 0.5 * alpha * dt * dt
    vb, vbd, _ = row_boundary(dp, v_c, a_b, eps, delta, delta_max, v_ret)
    return v + alpha * dt - vb, dt - 0.5 * dt * dt * vbd


@numba.njit(cache=True)
def end_state_root(alpha0, target, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret):
    """The ``α`` with ``h⁺(α) = target`` (``h⁺`` is strictly increasing in ``α``), bracketed by
    doubling steps from ``alpha0`` and refined by Newton steps kept inside the bracket (bisection
    where Newton leaves it); the upper end of the final bracket (``h⁺ >= target``) is returned."""
    f = _h_end(alpha0, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret)[0] - target
    lo = hi = alpha0
    step = 1.0
    for _ in range(200):  # bracket: h⁺(lo) < target <= h⁺(hi)
        if f < 0.0:
            lo, hi = hi, hi + step
            if _h_end(hi, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret)[0] >= target:
                break
        else:
            hi, lo = lo, lo - step
            if _h_end(lo, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret)[0] < target:
                break
        step *= 2.0
    x = 0.5 * (lo + hi)
    for _ in range(_NEWTON_ITERS):
        g, gp = _h_end(x, d, v, dt, v_c, a_b, eps, delta, delta_max, v_ret)
        g -= target
        if g < 0.0:
            lo = x
        else:
            hi = x
        if hi - lo <= 1e-12 * (1.0 + abs(hi)):
            break
        xn = x - g / gp
        x = xn if lo < xn < hi else 0.5 * (lo + hi)
    return hi


@numba.njit(cache=True, inline="always")
def _peak_bound(d, v, dt, delta_max):
    """Smallest ``α`` with ``d + v t + ½ α t² >= -δ_max`` on ``[0, Δt]`` (``-inf`` if unbounded)."""
    c = d + delta_max
    if not c > 0.0:  # already beyond δ_max (or unbounded): (E) alone asks for the retreat
        return -np.inf
    if v < 0.0 and 2.0 * c <= -v * dt:  # the deepest point lies inside the step
        return v * v / (2.0 * c)
    return -2.0 * (c + v * dt) / (dt * dt)


@numba.njit(cache=True)
def sampled_bounds(d, v, h, w, w_dot, n, ha, delta_max, A, a, Minv, damping, qdd0, lam, dt, inv_m_h, F_lim, k, m_floor,
                   a_b, eps, delta, v_ret, sampled):
    """Replace, in place, the rows ``(A, a)`` that can end the step in contact by their sampled-data
    form (module docstring); ``sampled[i]`` marks them. ``n``: the rows' normals, ``ha`` the hand
    spheres' accelerations (row ``k S + s`` for sphere ``s``); ``damping``: the joint viscous
    friction ``D`` (diagonal); ``qdd0``: ``q̈`` at ``τ = 0``."""
    decay = np.exp(-lam * dt)
    nq, S = A.shape[1], ha.shape[0]
    r = np.empty(nq)
    for i in range(d.shape[0]):
        sampled[i] = False
        dm = delta_max[i]
        if not dm < np.inf:
            continue
        s = i % S
        a_n = n[i, 0] * ha[s, 0] + n[i, 1] * ha[s, 1] + n[i, 2] * ha[s, 2]
        v_c, dvc = row_v_c(w[i], inv_m_h, F_lim, k, m_floor)
        _, vbd, vbc = row_boundary(d[i], v_c, a_b, eps, delta, dm, v_ret)
        # α_ct: the continuous-time row's lower bound on α = A τ + b, α counted without the
        # hand's acceleration away from the link (the row drops that credit itself inside contact)
        alpha_ct = vbd * v[i] + vbc * dvc * w_dot[i] - lam * h[i]
        if d[i] >= 0.0 and a_n > 0.0:
            alpha_ct -= a_n
        if d[i] + v[i] * dt + 0.5 * alpha_ct * dt * dt >= 0.0:
            continue  # every torque the row admits ends the step outside contact: eq. (19) as is
        b = a[i] + alpha_ct  # α at τ = 0
        # the step's mean acceleration: the joint friction takes back ½ Δt M⁻¹ D q̈ of it
        for c in range(nq):
            r[c] = 0.5 * dt * A[i, c] * damping[c]
        for c in range(nq):
            b -= r[c] * qdd0[c]
        for c in range(nq):
            acc = 0.0
            for e in range(nq):
                acc += r[e] * Minv[e, c]
            A[i, c] -= acc
        v_c1 = row_v_c(w[i] + w_dot[i] * dt, inv_m_h, F_lim, k, m_floor)[0]
        alpha = end_state_root(alpha_ct, decay * h[i], d[i], v[i], dt, v_c1, a_b, eps, delta, dm, v_ret)
        alpha = max(alpha, _peak_bound(d[i], v[i], dt, dm))
        a[i] = b - alpha
        sampled[i] = True
