"""Assembly of eq. (30): objectives as (P, q)."""
import numpy as np

from hrc_gym.safety.assemble import distance_to, task_distance


def test_task_distance_is_the_weighted_distance_in_ee_acceleration():
    rng = np.random.default_rng(0)
    for _ in range(10):
        J_v, J_w = rng.normal(size=(3, 6)), rng.normal(size=(3, 6))
        L = rng.normal(size=(6, 6))
        Minv = L @ L.T + np.eye(6)
        tau_nom = rng.normal(size=6) * 10
        P, q = task_distance(J_v, J_w, Minv, tau_nom, 1e-6)
        B = np.vstack([J_v, J_w]) @ Minv
        P_ref, q_ref = distance_to(tau_nom, B.T @ B + 1e-6 * np.eye(6))
        np.testing.assert_allclose(P, P_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(q, q_ref, rtol=1e-12, atol=1e-10)
        # the objective value is ‖B (τ - τ_nom)‖² + ρ‖τ - τ_nom‖² up to a constant
        tau = rng.normal(size=6)
        e = tau - tau_nom
        val = 0.5 * tau @ P @ tau + q @ tau + 0.5 * tau_nom @ P @ tau_nom
        assert np.isclose(val, e @ B.T @ B @ e + 1e-6 * e @ e, rtol=1e-10)
