"""The relaxed problems of stage 2 (:mod:`hrc_gym.safety.qp.solver`).

Rows of a :class:`~hrc_gym.safety.qp.QPProblem` are *soft* (human safety: the rows Remark 1
and 2 of the paper allow to be infeasible) or *hard* (``problem.hard``: the robot's joint
limits and the static scene, which no human behaviour can make unnecessary). Two tiers:

a. ``soften_hard=False``: slack ``s >= 0`` on the soft rows only, ``G_soft τ - s <= h_soft``;
   the hard rows stay ``G_hard τ <= h_hard``. Infeasible only if the hard rows and the box
   are (a joint already beyond what its torque can recover in one step).
b. ``soften_hard=True``: slack on every row, the hard rows weighted ``HARD_WEIGHT`` (100) times
   more, so they are violated only where (a) has no solution.

Objective + ``w (‖s_soft‖² + HARD_WEIGHT ‖s_hard‖² + 10 ‖e‖²)`` with
``w = relax_weight · max(1, max|P|)``; the equality slack ``e = Aτ - b`` is eliminated
exactly (``+20w AᵀA``, ``-20w Aᵀb``), and every ``s`` gets the finite bound
``s <= |G|·max(|lb|,|ub|) + |h| + 1`` that no optimal slack reaches.
"""
from __future__ import annotations

import numpy as np

HARD_WEIGHT = 1e2


def relaxed_problem(pb, relax_weight: float, soften_hard: bool):
    """Backend arguments ``(P, q, G, h, A, b, lb, ub)`` of the relaxed QP in ``z = [τ; s]``."""
    n = pb.n
    hard = np.zeros(pb.m, dtype=bool) if pb.hard is None else pb.hard
    slack = np.ones(pb.m, dtype=bool) if soften_hard else ~hard
    k = int(np.count_nonzero(slack))
    w = relax_weight * max(1.0, float(np.max(np.abs(pb.P))))
    P = np.zeros((n + k, n + k))
    P[:n, :n] = pb.P
    q = np.zeros(n + k)
    q[:n] = pb.q
    if pb.p:
        P[:n, :n] += (20.0 * w) * (pb.A.T @ pb.A)
        q[:n] -= (20.0 * w) * (pb.A.T @ pb.b)
    P[n:, n:] = np.diag(2.0 * w * np.where(hard[slack], HARD_WEIGHT, 1.0))
    S = np.zeros((pb.m, k))
    S[np.flatnonzero(slack), np.arange(k)] = -1.0
    G = np.hstack([pb.G, S])
    s_ub = (np.abs(pb.G) @ np.maximum(np.abs(pb.lb), np.abs(pb.ub)) + np.abs(pb.h) + 1.0)[slack]
    return (P, q, G, pb.h, np.zeros((0, n + k)), np.zeros(0),
            np.concatenate([pb.lb, np.zeros(k)]), np.concatenate([pb.ub, s_ub]))
