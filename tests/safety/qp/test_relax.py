"""Stage 2 with hard rows (qp/relax.py): only the soft rows get slack unless the hard rows and
the box themselves conflict."""
import numpy as np
import pytest

from hrc_gym.safety.qp import QPProblem, QPSolver


def _pb(h, hard):
    # x_0 <= h0 (soft), -x_0 <= h1 (hard: x_0 >= -h1), in the box [-5, 5]^6
    n = 6
    e0 = np.eye(n)[:1]
    return QPProblem(np.eye(n), -np.ones(n), np.vstack([e0, -e0]), np.asarray(h, float),
                     np.zeros((0, n)), np.zeros(0), -5 * np.ones(n), 5 * np.ones(n), np.asarray(hard))


def test_soft_row_takes_the_slack():
    r = QPSolver("daqp").solve(_pb([-2.0, -1.0], [False, True]), np.zeros(6))  # x0 <= -2 and x0 >= 1
    assert r.status == "relaxed"
    assert r.x[0] >= 1.0 - 1e-6 and r.slack[1] <= 1e-9 and r.slack[0] > 2.9


def test_without_hard_rows_both_share_the_slack():
    r = QPSolver("daqp").solve(_pb([-2.0, -1.0], [False, False]), np.zeros(6))
    assert r.status == "relaxed" and r.slack[1] > 0.5 and r.slack[0] > 0.5


def test_hard_rows_against_the_box_are_softened_last():
    r = QPSolver("daqp").solve(_pb([7.0, -6.0], [False, True]), np.zeros(6))  # x0 >= 6 outside the box
    assert r.status == "relaxed" and "hard rows" in r.message and r.x[0] == 5.0


def test_hard_mask_shape_is_checked():
    with pytest.raises(ValueError, match="hard"):
        _pb([1.0, 1.0], [True])
