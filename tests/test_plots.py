"""Smoke tests for hrc_gym.plots: each function writes one non-blank PNG."""

from __future__ import annotations

import os

import numpy as np
import pytest

from hrc_gym import plots
from hrc_gym.safety import Boundary

NAMES = ("shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3", "gripper")
T = 50


def _record(filt="tvzcbf", seed=0, drop=()):
    rng = np.random.default_rng(seed)
    K = len(NAMES)
    dt = 0.02
    t = np.arange(T) * dt
    dist = np.clip(0.5 - 0.4 * t[:, None] / t[-1] + 0.05 * rng.standard_normal((T, K)), 0.0, None)
    vel = np.gradient(dist, dt, axis=0)
    v_bar = -0.25 - 0.3 * np.sqrt(np.clip(dist, 0, None))
    ee = np.array([0.4, 0.0, 0.5]) + 0.02 * np.cumsum(rng.standard_normal((T, 3)), axis=0) * 0.1
    p_d = ee + 0.01 * rng.standard_normal((T, 3))
    steps = {
        "time": t,
        "contact_force": np.where(t > 0.7, 100.0 * rng.random(T), 0.0),
        "distances": dist,
        "approach_velocity": vel,
        "v_bar": v_bar,
        "barrier_h": vel - v_bar,
        "ee_pos": ee,
        "p_d": p_d,
        "ctrl_p_d": p_d + 0.005,
        "hand_pos": ee + dist[:, -1:],
        "F_h": rng.standard_normal((T, 3)),
        "T_h": rng.standard_normal((T, 3)),
    }
    meta = {"scenario": "approach", "filter": filt, "seed": seed, "dt": dt, "F_c": 140.0,
            "k": 75000.0, "capsule_names": NAMES, "p_g": np.array([0.5, 0.1, 0.4])}
    for key in drop:
        steps.pop(key, None)
        meta.pop(key, None)
    return {"meta": meta, "steps": steps}


@pytest.fixture(scope="module")
def boundary():
    return Boundary.paper()


def _check_png(path):
    import matplotlib.image as mpimg

    assert path is not None and os.path.isfile(path)
    assert os.path.getsize(path) > 0
    with open(path, "rb") as fh:
        assert fh.read(4) == b"\x89PNG"
    img = mpimg.imread(path)
    assert img.ndim == 3 and float(np.std(img)) > 0.01


def test_boundary(tmp_path, boundary):
    _check_png(plots.plot_boundary(boundary, tmp_path / "fig3.png"))
    _check_png(plots.plot_boundary(boundary, str(tmp_path / "sub" / "fig3b.png"), d_max=1.0))


def test_phase_portrait_and_forces(tmp_path, boundary):
    recs = [_record(f, seed=i) for i, f in enumerate(("tvzcbf", "ssm", "none"))]
    _check_png(plots.plot_phase_portrait(recs, boundary, tmp_path / "fig8a.png"))
    _check_png(plots.plot_contact_forces(recs, tmp_path / "fig8b.png"))


def test_single_record_figures(tmp_path):
    rec = _record()
    out = plots.plot_barriers(rec, tmp_path / "fig6a.png")
    assert out == str(tmp_path / "fig6a.png")
    _check_png(out)
    _check_png(plots.plot_guiding(rec, tmp_path / "fig7a.png"))
    _check_png(plots.plot_tracking(rec, tmp_path / "fig6b.png"))


def test_missing_optional_keys_still_plot(tmp_path, boundary):
    """Missing overlays (p_g, ctrl_p_d, p_d, time, F_c, distances for tracking) are skipped."""
    rec = _record(drop=("p_g", "ctrl_p_d", "time", "F_c", "barrier_h"))
    _check_png(plots.plot_guiding(rec, tmp_path / "g.png"))
    _check_png(plots.plot_contact_forces([rec], tmp_path / "f.png"))
    _check_png(plots.plot_phase_portrait([rec, _record(drop=("distances",))], boundary, tmp_path / "p.png"))
    bare = _record(drop=("p_d", "ctrl_p_d", "distances", "time", "dt"))
    _check_png(plots.plot_tracking(bare, tmp_path / "t.png"))
    _check_png(plots.plot_guiding(bare, tmp_path / "g2.png"))


def test_missing_essential_data_returns_none(tmp_path, boundary):
    """No data for the figure's subject -> None and no file written."""
    rec = _record(drop=("barrier_h", "ee_pos", "contact_force", "distances"))
    cases = {
        "b.png": lambda p: plots.plot_barriers(rec, p),
        "g.png": lambda p: plots.plot_guiding(rec, p),
        "t.png": lambda p: plots.plot_tracking(rec, p),
        "f.png": lambda p: plots.plot_contact_forces([rec], p),
        "p.png": lambda p: plots.plot_phase_portrait([rec], boundary, p),
        "l.png": lambda p: plots.plot_barriers(_record(), p, links=("nope",)),
    }
    for name, fn in cases.items():
        assert fn(tmp_path / name) is None
        assert not (tmp_path / name).exists()
    assert plots.plot_phase_portrait([], boundary, tmp_path / "e.png") is None


def test_labels_and_colors():
    assert plots.filter_label("tvzcbf") == "proposed (TV-ZCBF)"
    assert plots.filter_label("ssm") == "method II (SSM)"
    assert plots.filter_label("none") == "method I (none)"
    assert len({plots.filter_color(f) for f in ("tvzcbf", "ssm", "none")}) == 3
