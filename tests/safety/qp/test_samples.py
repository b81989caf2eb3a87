"""hrc_gym.safety.qp.samples: the QP sample file."""
from __future__ import annotations

import numpy as np

from hrc_gym.safety.qp.samples import load_samples, save_samples
from tests.safety.qp.test_solver import FIELDS, PROBLEMS


def test_save_load_samples_roundtrip(tmp_path):
    path = tmp_path / "qp_samples.npz"
    save_samples(path, PROBLEMS)
    back = load_samples(path)
    assert len(back) == len(PROBLEMS)
    for a, b in zip(PROBLEMS, back):
        for f in FIELDS:
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
