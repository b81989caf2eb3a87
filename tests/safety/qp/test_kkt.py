"""Stage 0 of the QP layer: the KKT point of an active-set guess and its certificate."""
from __future__ import annotations

import numpy as np
import pytest

from hrc_gym.safety.qp import QPProblem, QPSolver
from hrc_gym.safety.qp.check import BAD_INEQUALITY, BOX_FAILED, DUAL_INFEASIBLE
from hrc_gym.safety.qp.kkt import SINGULAR, active_set, certify, search
from tests.safety.qp.test_solver import N, PROBLEMS, random_problem, reference

VERIFIED_BAD = BAD_INEQUALITY | DUAL_INFEASIBLE | SINGULAR


def _certify(pb, rows, box, tol=1e-6):
    x, xc, r_in, slack = np.empty(N), np.empty(N), np.empty(pb.m), np.empty(pb.m)
    code, _ = certify(pb.P, pb.q, pb.G, pb.h, pb.A, pb.b, pb.lb, pb.ub, np.asarray(rows, dtype=np.int64),
                      np.asarray(box, dtype=np.int8), tol, x, xc, r_in, slack)
    return code, xc


def _truth(pb):
    x = reference(pb)
    rows, box = active_set(pb.G, pb.h, x, pb.lb, pb.ub, 1e-7)
    return x, rows, box


@pytest.mark.parametrize("i", range(len(PROBLEMS)))
def test_true_active_set_is_certified_and_is_the_optimum(i):
    pb = PROBLEMS[i]
    x, rows, box = _truth(pb)
    code, xc = _certify(pb, rows, box)
    assert code >= 0 and not code & (VERIFIED_BAD | 2), code
    np.testing.assert_allclose(xc, x, atol=1e-8)


def test_wrong_guesses_are_never_certified():
    rng = np.random.default_rng(5)
    tried = rejected = 0
    for pb in PROBLEMS:
        if not pb.m:
            continue
        _, rows, box = _truth(pb)
        true = set(rows.tolist())
        for _ in range(6):
            guess = set(int(r) for r in rng.choice(pb.m, size=rng.integers(0, pb.m + 1), replace=False))
            if guess == true:
                continue
            tried += 1
            code, _ = _certify(pb, sorted(guess), box)
            rejected += code == BOX_FAILED or bool(code & VERIFIED_BAD)
    assert tried > 50 and rejected == tried


def _moving_problems(rng, steps=60):
    """A QP whose data drift slowly (a filter step after step): rank-3 P, 3 equalities, 7 rows."""
    base = random_problem(rng, 7, 3)
    G0, h0 = base.G, base.h - 1.5  # tighter: some rows active
    for k in range(steps):
        s = 0.02 * k
        yield QPProblem(base.P, base.q + np.sin(s) * 2.0, G0 + 0.01 * np.cos(s), h0 + 0.3 * np.sin(3 * s),
                        base.A, base.b, base.lb, base.ub)


def test_remembered_active_set_skips_the_backend_and_matches_it():
    fast, exact = QPSolver("daqp"), QPSolver("daqp", shortcut=False)
    calls = []
    solve = fast._backend.solve
    fast._backend.solve = lambda *a: calls.append(1) or solve(*a)
    steps = active = 0
    stages = []
    for pb in _moving_problems(np.random.default_rng(2)):
        r, ref = fast.solve(pb, np.zeros(N)), exact.solve(pb, np.zeros(N))
        assert r.status == ref.status == "optimal" and ref.stage == "solver"
        stages.append(r.stage)
        np.testing.assert_allclose(r.x, ref.x, atol=1e-8)
        steps += 1
        active += bool(np.any(ref.residual > -1e-7))
    assert active > steps // 2  # the sequence exercises active rows...
    assert len(calls) < active // 3  # ...and most of those steps are certified without DAQP
    assert stages.count("solver") == len(calls) and stages.count("warm") > active // 2
    assert set(stages) <= {"kkt", "warm", "corrected", "solver"}


def test_wrong_remembered_set_is_harmless_and_reset_forgets():
    pb = PROBLEMS[-1]
    sv = QPSolver("daqp")
    sv._guess = (np.arange(pb.m, dtype=np.int64), np.ones(N, dtype=np.int8))  # every row and bound: wrong
    np.testing.assert_allclose(sv.solve(pb, np.zeros(N)).x, reference(pb), atol=1e-7)
    assert sv._guess is not None
    sv.reset()
    assert sv._guess is None


def test_dependent_guess_is_singular_not_accepted():
    pb = PROBLEMS[-1]
    G = np.vstack([pb.G, pb.G[:1]])  # a duplicated row: guessing both makes the KKT matrix singular
    h = np.concatenate([pb.h, pb.h[:1]])
    dup = QPProblem(pb.P, pb.q, G, h, pb.A, pb.b, pb.lb, pb.ub)
    code, _ = _certify(dup, [0, pb.m], np.zeros(N))
    assert code & SINGULAR or code == BOX_FAILED or code & VERIFIED_BAD


def _search(pb, rows, box, corrections, tol=1e-6):
    x, xc, r_in, slack = np.empty(N), np.empty(N), np.empty(pb.m), np.empty(pb.m)
    rows_out, box_out = np.empty(pb.m, dtype=np.int64), np.empty(N, dtype=np.int8)
    code, _, used = search(pb.P, pb.q, pb.G, pb.h, pb.A, pb.b, pb.lb, pb.ub, np.asarray(rows, dtype=np.int64),
                           np.asarray(box, dtype=np.int8), tol, corrections, x, xc, r_in, slack, rows_out, box_out)
    return code, xc, used, rows_out[rows_out >= 0], box_out


def test_search_certifies_more_with_more_corrections_and_never_a_wrong_point():
    """From the empty guess on moving and random QPs: every certified point is DAQP's optimum;
    the corrections used never exceed the budget; four corrections certify at least as many
    problems as one, and strictly more on this set (a set needing several steps exists)."""
    problems = list(PROBLEMS) + list(_moving_problems(np.random.default_rng(4), steps=40))
    exact = QPSolver("daqp", shortcut=False)
    certified = {1: 0, 4: 0}
    for pb in problems:
        r = exact.solve(pb, np.zeros(N))
        if r.status != "optimal":
            continue
        ref = r.x
        for budget in certified:
            code, xc, used, rows, box = _search(pb, [], np.zeros(N), budget)
            assert used <= budget
            if code >= 0 and not code & (VERIFIED_BAD | 2):
                certified[budget] += 1
                np.testing.assert_allclose(xc, ref, atol=1e-7)
                if used:  # the reported set is the one certified: it reproduces the point
                    code2, xc2 = _certify(pb, rows, box)
                    assert code2 == code and np.array_equal(xc2, xc)
    assert certified[4] > certified[1] > 0, certified


def test_search_stops_when_a_correction_changes_nothing():
    """A guess whose KKT point is certified needs no correction (``used = 0``); a problem whose
    corrections cycle or stall returns uncertified within the budget, never raises."""
    pb = PROBLEMS[-1]
    _, rows, box = _truth(pb)
    code, _, used, _, _ = _search(pb, rows, box, 4)
    assert code >= 0 and not code & VERIFIED_BAD and used == 0
    infeasible = QPProblem(np.eye(N), np.zeros(N), np.vstack([np.eye(N)[:1], -np.eye(N)[:1]]), np.array([-1.0, -1.0]),
                           np.zeros((0, N)), np.zeros(0), np.full(N, -5.0), np.full(N, 5.0))
    code, _, used, _, _ = _search(infeasible, [], np.zeros(N), 4)
    assert (code < 0 or code & VERIFIED_BAD) and used <= 4


def test_warm_up_runs_every_path_and_leaves_no_state(monkeypatch):
    stages = []
    solve = QPSolver.solve
    monkeypatch.setattr(QPSolver, "solve", lambda self, *a, **k: stages.append(solve(self, *a, **k).stage) or None)
    sv = QPSolver("daqp")
    sv.warm_up()
    assert {"solver", "relaxed", "fallback"} <= set(stages) and {"warm", "corrected"} & set(stages), stages
    assert sv._guess is None and not sv._warm_first and sv.shortcut


def test_one_correction_adds_violated_and_drops_negative_multiplier_rows():
    """Separable QP ``min ½‖x - c‖²  s.t.  x_i <= h_i``: the active set is ``{i : c_i > h_i}``.
    From the empty guess the KKT point is ``c`` (violated rows added); from the full guess it
    is ``h`` with multipliers ``c - h`` (negative ones dropped): one correction is exact."""
    rng = np.random.default_rng(9)
    c, h = rng.normal(size=N), rng.normal(size=N)
    pb = QPProblem(np.eye(N), -c, np.eye(N), h, np.zeros((0, N)), np.zeros(0), np.full(N, -10.0), np.full(N, 10.0))
    truth = np.flatnonzero(c > h)
    for start in (np.zeros(0, dtype=np.int64), np.arange(N, dtype=np.int64)):
        code, x, used, rows, box = _search(pb, start, np.zeros(N), 1, tol=1e-9)
        assert used == 1 and list(rows) == list(truth) and not box.any()
        assert code == 0
        np.testing.assert_allclose(x, np.minimum(c, h), atol=1e-12)
