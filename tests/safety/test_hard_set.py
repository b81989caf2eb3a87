"""HardSet: the compiled rows equal the three barrier sets' rows (pruned the same way), and the
pruning drops only rows no torque in the box can violate."""
import numpy as np
import pytest

from hrc_gym.robot import RobotModel
from hrc_gym.safety.context import HumanSpheres, SafetyContext
from hrc_gym.safety.hard_set import HardRows, HardSet

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def _ctx(robot, q, qd):
    s = robot.compute(q, qd)
    return SafetyContext.build(s, np.zeros(3), np.zeros(3), HumanSpheres.one([2, 2, 2], [0, 0, 0], [0, 0, 0], 0.05))


@pytest.mark.parametrize("seed", range(5))
def test_compiled_rows_equal_the_sets(robot, seed):
    rng = np.random.default_rng(seed)
    hs = HardSet(HardRows(), robot)
    q = Q0 + rng.uniform(-1.5, 1.5, 6)
    q[2] = rng.choice([-1, 1]) * rng.uniform(2.9, 3.1)  # the elbow near a limit
    ctx = _ctx(robot, q, rng.uniform(-3.0, 3.0, 6))
    parts = [s.rows(ctx) for s in hs.sets]
    A, a = np.vstack([r.A for r in parts]), np.concatenate([r.a for r in parts])
    h = np.concatenate([r.info["h"] for r in parts])
    labels = sum((r.labels for r in parts), ())
    keep = np.flatnonzero(a - np.abs(A) @ robot.tau_max <= 0.0)
    rows = hs.rows(ctx)
    assert rows.labels == tuple(labels[i] for i in keep)
    np.testing.assert_allclose(rows.A, A[keep], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(rows.a, a[keep], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(rows.info["h"], h[keep], rtol=1e-12, atol=1e-12)
    # a dropped row holds for every torque in the box (its worst corner)
    for i in np.setdiff1d(np.arange(a.shape[0]), keep):
        assert A[i] @ (-np.sign(A[i]) * robot.tau_max) + a[i] > 0.0
    assert 0 < rows.m < a.shape[0]


def test_off_has_no_rows_and_bad_config_raises(robot):
    assert HardSet(HardRows.off(), robot).rows(_ctx(robot, Q0, np.zeros(6))).m == 0
    with pytest.raises(ValueError, match="qd_scale"):
        HardRows(qd_scale=1.5)
