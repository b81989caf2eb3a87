"""Rows and the zeroing-barrier base class (hrc_gym.safety.barrier)."""
import numpy as np
import pytest

from hrc_gym.safety.barrier import Rows


def test_controllable_drops_only_the_rows_no_torque_changes():
    A = np.array([[0.0, 0.0, 0.0], [1e-300, 0.0, 0.0], [0.0, -2.0, 1.0], [0.0, 0.0, 0.0]])
    info = {"h": np.array([0.3, 0.2, 0.1, -0.4])}
    rows = Rows(A=A, a=np.array([-1.0, 2.0, 3.0, 4.0]), labels=("a", "b", "c", "d"), info=info)
    kept = rows.controllable()
    assert kept.labels == ("b", "c") and np.array_equal(kept.A, A[[1, 2]]) and np.array_equal(kept.a, [2.0, 3.0])
    assert kept.info is info  # per-pair quantities stay whole (every pair is still reported)
    full = Rows(A=A[[1, 2]], a=np.array([2.0, 3.0]), labels=("b", "c"))
    assert full.controllable() is full  # nothing to drop: the same object, no copy


def test_controllable_refuses_equality_rows():
    with pytest.raises(ValueError, match="inequality"):
        Rows(A=np.zeros((1, 2)), a=np.ones(1), labels=("e",), equality=True).controllable()
