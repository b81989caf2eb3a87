"""Tests of the QP layer of eq. (30): hrc_gym.safety.qp."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from hrc_gym.errors import UnknownNameError
from hrc_gym.safety.qp import (
    DEFAULT_SOLVER,
    SOLVERS,
    QPProblem,
    QPSolver,
    resolve_solver,
)

N = 6
AGREE = 1e-6
# Every solver qpsolvers can wrap that the `solvers` extra may install; absent ones skip.
KNOWN = ["clarabel"] + [f"qpsolvers:{s}" for s in (
    "clarabel", "cvxopt", "daqp", "ecos", "highs", "osqp", "piqp", "proxqp", "qpalm",
    "quadprog", "scs")]


# ECOS solves a QP as an SOCP through a Cholesky factor of P; even with tight tolerances it
# misses 1e-6 (errors 1e-5..1e-4, failures on rank-3 P): not in the `solvers` extra.
INACCURATE = {"qpsolvers:ecos": "ECOS (QP via SOCP) does not reach 1e-6 agreement"}


def _skip_absent(name, accuracy=False):
    if name not in SOLVERS:
        pytest.skip(f"{name} not installed")
    if accuracy and name in INACCURATE:
        pytest.xfail(INACCURATE[name])


def random_problem(rng, m, p, box=10.0):
    """Feasible, unique-solution QP: rank-3 P (paper) when p = 3, PD P when p = 0."""
    At = rng.normal(size=(3 if p else N, N))
    P = 2.0 * At.T @ At + (0.0 if p else 0.1 * np.eye(N))
    q = rng.normal(scale=5.0, size=N)
    tau0 = rng.uniform(-0.3, 0.3, N) * box
    G = rng.normal(size=(m, N))
    h = G @ tau0 + rng.exponential(1.0, m)
    A = rng.normal(size=(p, N))
    b = A @ tau0
    return QPProblem(P, q, G, h, A, b, -box * np.ones(N), box * np.ones(N))


def kkt_polish(pb, x, act_tol=1e-5):
    """Exact solution for the active set of x; checks the KKT sign conditions."""
    I = np.eye(N)
    act = np.abs(pb.G @ x - pb.h) < act_tol
    lo, hi = np.abs(x - pb.lb) < act_tol, np.abs(x - pb.ub) < act_tol
    C = np.vstack([pb.A, pb.G[act], -I[lo], I[hi]])
    d = np.concatenate([pb.b, pb.h[act], -pb.lb[lo], pb.ub[hi]])
    k = C.shape[0]
    K = np.block([[pb.P, C.T], [C, np.zeros((k, k))]])
    sol = np.linalg.solve(K, np.concatenate([-pb.q, d]))
    xr, lam = sol[:N], sol[N + pb.p:]
    assert np.all(lam >= -1e-8), "reference active set is not optimal"
    assert np.all(pb.G @ xr <= pb.h + 1e-9) and np.all(np.abs(pb.A @ xr - pb.b) < 1e-9)
    return xr


def reference(pb):
    """Independent reference: SLSQP, then an exact KKT solve on its active set."""
    cons = [{"type": "ineq", "fun": lambda x: pb.h - pb.G @ x, "jac": lambda x: -pb.G}] * (pb.m > 0)
    cons += [{"type": "eq", "fun": lambda x: pb.A @ x - pb.b, "jac": lambda x: pb.A}] * (pb.p > 0)
    res = minimize(lambda x: 0.5 * x @ pb.P @ x + pb.q @ x, np.zeros(N),
                   jac=lambda x: pb.P @ x + pb.q, bounds=list(zip(pb.lb, pb.ub)),
                   constraints=cons, method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    return kkt_polish(pb, res.x)


CASES = [(m, p, s) for m in (0, 5, 14) for p in (0, 3) for s in range(3)]
PROBLEMS = [random_problem(np.random.default_rng(100 * m + 10 * p + s), m, p) for m, p, s in CASES]


@pytest.fixture(scope="module")
def clarabel_results():
    sv = QPSolver("clarabel", shortcut=False)
    return [sv.solve(pb, np.zeros(N)) for pb in PROBLEMS]


@pytest.mark.parametrize("i", range(len(PROBLEMS)), ids=[f"m{m}-p{p}-s{s}" for m, p, s in CASES])
def test_clarabel_matches_reference(i, clarabel_results):
    r, pb = clarabel_results[i], PROBLEMS[i]
    assert r.status == "optimal", r.message
    assert r.solver == "clarabel" and r.message == "" and r.solve_time > 0
    assert r.slack.shape == (pb.m,) and np.all(r.slack <= 1e-6) and r.eq_residual <= 1e-6
    np.testing.assert_allclose(r.x, reference(pb), atol=AGREE, rtol=0)


def test_equality_only_matches_kkt():
    rng = np.random.default_rng(7)
    pb = random_problem(rng, 0, 3, box=1e3)  # box inactive: pure KKT system
    K = np.block([[pb.P, pb.A.T], [pb.A, np.zeros((3, 3))]])
    x = np.linalg.solve(K, np.concatenate([-pb.q, pb.b]))[:N]
    np.testing.assert_allclose(QPSolver("clarabel", shortcut=False).solve(pb, np.zeros(N)).x, x, atol=AGREE)


@pytest.mark.parametrize("name", KNOWN)
def test_solver_agrees_with_clarabel(name, clarabel_results):
    _skip_absent(name, accuracy=True)
    sv = QPSolver(name, shortcut=False)
    for pb, r0 in zip(PROBLEMS, clarabel_results):
        r = sv.solve(pb, np.zeros(N))
        assert r.status == "optimal", (name, r.message)
        np.testing.assert_allclose(r.x, r0.x, atol=AGREE, rtol=0, err_msg=name)


def test_clarabel_data_update_path_matches_fresh_solver():
    sv = QPSolver("clarabel", shortcut=False)
    for pb in PROBLEMS[::2] + PROBLEMS[1::2]:  # shapes interleave: cache + update
        np.testing.assert_allclose(sv.solve(pb, np.zeros(N)).x,
                                   QPSolver("clarabel", shortcut=False).solve(pb, np.zeros(N)).x, atol=1e-9)
    assert len(sv._backend._cache) == len({(pb.m, pb.p) for pb in PROBLEMS})
    bad = contradiction()  # an infeasible solve must not spoil the next update
    ok = QPProblem(bad.P, bad.q, bad.G, np.array([1.0, 1.0, 5.0]), bad.A, bad.b, bad.lb, bad.ub)
    assert sv.solve(bad, np.zeros(N)).status == "relaxed"
    np.testing.assert_allclose(sv.solve(ok, np.zeros(N)).x,
                               QPSolver("clarabel", shortcut=False).solve(ok, np.zeros(N)).x, atol=1e-9)


def contradiction():
    G = np.zeros((3, N))
    G[0, 0], G[1, 0], G[2, 1] = -1.0, 1.0, 1.0  # τ0 >= 1, τ0 <= -1, τ1 <= 5 (fine)
    return QPProblem.make(2 * np.eye(N), np.ones(N), -10 * np.ones(N), 10 * np.ones(N),
                          G=G, h=np.array([-1.0, -1.0, 5.0]))


@pytest.mark.parametrize("name", ["clarabel", DEFAULT_SOLVER])
def test_infeasible_is_relaxed(name):
    r = QPSolver(name, shortcut=False).solve(contradiction(), np.zeros(N))
    assert r.status == "relaxed"
    assert np.all(np.isfinite(r.x)) and np.all(np.abs(r.x) <= 10)
    assert r.slack.shape == (3,) and r.slack.max() > 0.5 and r.slack[2] == 0
    np.testing.assert_allclose(r.slack[:2].sum(), 2.0, atol=1e-4)  # least total violation
    assert "[0, 1]" in r.message and "inequality" in r.message


@pytest.mark.parametrize("name", KNOWN)
def test_every_solver_survives_infeasible(name):
    _skip_absent(name)
    r = QPSolver(name, shortcut=False).solve(contradiction(), np.full(N, 3.0))
    assert r.status in ("relaxed", "fallback") and r.message
    assert np.all(np.isfinite(r.x)) and np.all(np.abs(r.x) <= 10)


@pytest.mark.parametrize("name", KNOWN)
def test_every_solver_deep_copies_after_a_relaxed_solve(name):
    """gym.make deep-copies filter kwargs (the controller's QPSolver): a solver whose relaxed
    path built the robust Clarabel fallback must still copy (proxqp did not) and keep solving."""
    import copy
    import pickle

    _skip_absent(name)
    qp = QPSolver(name, shortcut=False)
    qp.solve(contradiction(), np.full(N, 3.0))
    for c in (copy.deepcopy(qp), pickle.loads(pickle.dumps(qp))):
        r = c.solve(contradiction(), np.full(N, 3.0))
        assert r.status in ("relaxed", "fallback") and np.all(np.isfinite(r.x))


def test_infeasible_equality_rows_are_relaxed():
    A = np.eye(N)[:2]  # τ0 = 50 is outside the box ±10
    pb = QPProblem.make(np.eye(N), np.zeros(N), -10 * np.ones(N), 10 * np.ones(N),
                        A=A, b=np.array([50.0, 1.0]))
    r = QPSolver("clarabel", shortcut=False).solve(pb, np.zeros(N))
    assert r.status == "relaxed" and "equality rows [0]" in r.message
    assert r.x[0] == pytest.approx(10.0) and r.x[1] == pytest.approx(1.0, abs=1e-5)
    assert r.eq_residual == pytest.approx(40.0, abs=1e-4)


FIELDS = ("P", "q", "G", "h", "A", "b", "lb", "ub")


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("name", ["clarabel", DEFAULT_SOLVER])
def test_nan_data_falls_back(field, name):
    d = {f: getattr(PROBLEMS[-1], f).copy() for f in FIELDS}
    d[field].flat[0] = np.nan
    fb = np.array([1.0, np.nan, 100.0, -100.0, np.inf, 0.5])
    r = QPSolver(name, shortcut=False).solve(QPProblem(**d), fb)
    assert r.status in ("fallback", "relaxed") and r.message
    assert np.all(np.isfinite(r.x))
    if field not in ("lb", "ub"):
        assert np.all(r.x >= -10) and np.all(r.x <= 10)
        np.testing.assert_array_equal(r.x, [1.0, 0.0, 10.0, -10.0, 0.0, 0.5])


def test_plus_inf_rhs_is_an_inactive_row():
    pb = PROBLEMS[-1]
    h = pb.h.copy()
    h[0] = np.inf
    r = QPSolver("clarabel", shortcut=False).solve(QPProblem(pb.P, pb.q, pb.G, h, pb.A, pb.b, pb.lb, pb.ub),
                                   np.zeros(N))
    assert r.status == "optimal" and np.all(np.isfinite(r.x)) and r.slack[0] == 0


@pytest.mark.parametrize("name", KNOWN)
def test_box_always_respected(name):
    _skip_absent(name)
    rng = np.random.default_rng(3)
    sv = QPSolver(name, shortcut=False)
    for k in range(4):
        pb = random_problem(rng, 5, 3 * (k % 2), box=1.0)
        pb = QPProblem(pb.P, 1e3 * pb.q, pb.G, pb.h, pb.A, pb.b, pb.lb, pb.ub)  # push out
        r = sv.solve(pb, np.full(N, 5.0))
        assert np.all(r.x >= pb.lb) and np.all(r.x <= pb.ub), (name, r.x)


def test_backend_exception_or_garbage_never_escapes(monkeypatch):
    sv = QPSolver("clarabel", shortcut=False)
    pb = PROBLEMS[-1]
    for bad in (RuntimeError("boom"), (np.full(N, np.nan), "nan"), (np.full(N, 1e3), "out")):
        def fake(*args, bad=bad):
            if isinstance(bad, Exception):
                raise bad
            return bad[0].copy(), bad[1]
        monkeypatch.setattr(sv._backend, "solve", fake)
        r = sv.solve(pb, np.full(N, 2.0))
        assert r.status == "fallback" and np.all(r.x == 2.0), r.message
        assert "relaxed QP failed" in r.message


def test_unknown_solver_lists_names():
    with pytest.raises(UnknownNameError) as exc:
        QPSolver("no-such-solver")
    assert isinstance(exc.value, KeyError)
    for name in SOLVERS:
        assert name in str(exc.value)
    assert "clarabel" in exc.value.choices


def test_names_and_default():
    assert SOLVERS[0] == "clarabel" and DEFAULT_SOLVER in SOLVERS
    direct = {"clarabel", "daqp"}
    for name in SOLVERS:
        if name in direct or name.split(":", 1)[1] in direct:
            continue
        assert resolve_solver(name.split(":", 1)[1]) == name
    for name in direct & set(SOLVERS):
        assert resolve_solver(name) == name  # the direct backend, not qpsolvers'


@pytest.mark.parametrize("m,p", [(0, 0), (0, 3), (4, 0)])
@pytest.mark.parametrize("name", ["clarabel", DEFAULT_SOLVER])
def test_empty_blocks(m, p, name):
    rng = np.random.default_rng(11)
    pb = random_problem(rng, m, p)
    assert pb.G.shape == (m, N) and pb.A.shape == (p, N)
    r = QPSolver(name, shortcut=False).solve(pb, np.zeros(N))
    assert r.status == "optimal" and r.slack.shape == (m,)
    np.testing.assert_allclose(r.x, reference(pb), atol=AGREE)
    pb2 = QPProblem.make(pb.P, pb.q, pb.lb, pb.ub, G=pb.G if m else None,
                         h=pb.h if m else None, A=pb.A if p else None, b=pb.b if p else None)
    np.testing.assert_allclose(QPSolver(name, shortcut=False).solve(pb2, np.zeros(N)).x, r.x, atol=1e-12)
    QPProblem(pb.P, pb.q, [], [], [], [], pb.lb, pb.ub)  # lists convert to (0, n)


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        QPProblem(np.eye(N), np.zeros(N), np.zeros((2, N)), np.zeros(3),
                  np.zeros((0, N)), np.zeros(0), -np.ones(N), np.ones(N))


def determined_problem():
    """Paper structure: P = 2 A_tᵀA_t of rank 3, 3 equality rows fixing null(P); box inactive."""
    rng = np.random.default_rng(5)
    R = np.linalg.qr(rng.normal(size=(N, N)))[0]  # task rows ⟂-ish to the equality rows
    At = rng.uniform(0.5, 2.0, (3, 1)) * R[:3] + 0.2 * rng.normal(size=(3, N))
    A = R[3:] + 0.2 * rng.normal(size=(3, N))
    tau0 = rng.normal(scale=5.0, size=N)
    pb = QPProblem.make(2.0 * At.T @ At, rng.normal(scale=5.0, size=N), -1e3 * np.ones(N),
                        1e3 * np.ones(N), A=A, b=A @ tau0)
    Z = np.linalg.svd(A)[2][3:].T  # null(A)
    assert np.linalg.matrix_rank(pb.P) == 3 and np.linalg.eigvalsh(Z.T @ pb.P @ Z).min() > 0.5
    K = np.block([[pb.P, A.T], [A, np.zeros((3, 3))]])
    return pb, np.linalg.solve(K, np.concatenate([-pb.q, pb.b]))[:N]


@pytest.mark.parametrize("name", KNOWN)
def test_regularization_does_not_change_unique_solution(name):
    """rank(P) = 3 + 3 equality rows fix τ: P + reg·I leaves the answer unchanged."""
    _skip_absent(name, accuracy=True)
    pb, x = determined_problem()
    xs = []
    for reg in (0.0, 1e-9):
        r = QPSolver(name, regularization=reg, shortcut=False).solve(pb, np.zeros(N))
        assert r.status == "optimal", (name, reg, r.message)
        np.testing.assert_allclose(r.x, x, atol=AGREE, err_msg=f"{name} reg={reg}")
        xs.append(r.x)
    np.testing.assert_allclose(xs[0], xs[1], atol=AGREE)


def test_stage0_shortcut_matches_the_backend_and_skips_it():
    """No active inequality: the equality-constrained minimiser is returned directly."""
    rng = np.random.default_rng(21)
    pb = random_problem(rng, 5, 3)
    inactive = QPProblem(pb.P, pb.q, pb.G, np.full(pb.m, 1e6), pb.A, pb.b, np.full(N, -1e6), np.full(N, 1e6))
    fast, slow = QPSolver("clarabel"), QPSolver("clarabel", shortcut=False)
    calls = []
    fast._backend = type("Spy", (), {"solve": lambda self, *a: calls.append(1) or (None, "spy")})()
    r = fast.solve(inactive, np.zeros(N))
    assert r.status == "optimal" and not calls
    np.testing.assert_allclose(r.x, slow.solve(inactive, np.zeros(N)).x, atol=1e-7)
    # with an active row the backend is used
    r2 = fast.solve(pb, np.zeros(N))
    assert calls  # an active row: the backend was called (the spy returns nothing -> fallback)
    assert r2.status == "fallback"
