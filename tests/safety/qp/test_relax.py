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


def _conflict(n=6):
    """The task's equality row asks x_0 = 1, a soft (human) row x_0 <= -1, a hard row x_1 <= 0."""
    e0, e1 = np.eye(n)[:1], np.eye(n)[1:2]
    return QPProblem(np.eye(n), np.zeros(n), np.vstack([e0, e1]), np.array([-1.0, 0.0]), e0, np.array([1.0]),
                     -5 * np.ones(n), 5 * np.ones(n), np.array([False, True]))


@pytest.mark.parametrize("solver", ["daqp", "clarabel"])
def test_equality_rows_yield_before_the_human_rows(solver):
    """A relaxed step gives up the task's equality rows (the orientation T_c) first: the soft row
    holds to ~EQ_WEIGHT, the equality takes the violation (with a 10x weight on the equality row,
    as before, the soft row was violated by 1.82 and the equality by 0.18)."""
    r = QPSolver(solver).solve(_conflict(), np.zeros(6))
    assert r.status == "relaxed" and "equality rows [0]" in r.message
    assert r.slack[0] < 5e-3 and r.slack[1] <= 1e-9
    assert r.eq_residual > 1.99


def test_equality_rows_kept_where_they_cost_no_human_slack():
    """A soft row that no torque moves (a zero row, like the base-fixed shoulder's) makes the QP
    infeasible but takes nothing from the equality rows: they hold up to the objective's pull
    on them, 1/(2·relax_weight·EQ_WEIGHT) = 5e-4 of it (here P = I pulls x_0 to 0)."""
    n = 6
    e0 = np.eye(n)[:1]
    pb = QPProblem(np.eye(n), np.zeros(n), np.zeros((1, n)), np.array([-1.0]), e0, np.array([1.0]),
                   -5 * np.ones(n), 5 * np.ones(n), np.array([False]))
    r = QPSolver("daqp").solve(pb, np.zeros(6))
    assert r.status == "relaxed" and abs(r.slack[0] - 1.0) < 1e-9
    assert r.eq_residual < 1e-3
