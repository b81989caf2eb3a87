"""UnifiedTaskController recovery: after a relaxed step or far off its path the reference is
re-planned from where the EE is, with a min-jerk return at bounded speed."""
import numpy as np
import pytest

from hrc_gym.control import UnifiedTaskController

P_TASK = np.array([0.45, 0.0, 0.30])


def _info(t, ee_pos, status="optimal"):
    return {"p_d": P_TASK, "v_d": np.zeros(3), "a_d": np.zeros(3), "F_h": np.zeros(3), "time": t,
            "ee_pos": np.asarray(ee_pos, float), "filter_status": status, "u_d": 0.0}


@pytest.mark.parametrize("status, off", [("relaxed", 0.01), ("fallback", 0.4)])
def test_replans_from_the_ee_and_returns_at_bounded_speed(status, off):
    ctrl = UnifiedTaskController()
    p_e = P_TASK + np.array([0.0, off, 0.0])
    p, v, _ = ctrl._reference(_info(0.0, p_e, status))
    np.testing.assert_allclose(p, p_e, atol=1e-12)  # starts where the EE is
    assert ctrl.replans == 1
    speeds, t = [], 0.0
    while t < 5.0:  # the EE follows the new reference exactly
        t += 0.01
        p, v, _ = ctrl._reference(_info(t, p))
        speeds.append(np.linalg.norm(v))
    assert ctrl.replans == 1
    assert max(speeds) <= ctrl.recover_speed + 1e-9
    np.testing.assert_allclose(p, P_TASK, atol=1e-9)  # back on the task


def test_no_replan_while_the_filter_is_in_control_and_validation():
    ctrl = UnifiedTaskController()
    for off in (0.01, 0.4):  # optimal steps, even far off the path (a TV-ZCBF moving the EE aside)
        p, _, _ = ctrl._reference(_info(0.0, P_TASK + off))
        np.testing.assert_allclose(p, P_TASK)
    assert ctrl.replans == 0


def test_far_off_the_path_during_a_recovery_replans_again():
    ctrl = UnifiedTaskController()
    ctrl._reference(_info(0.0, P_TASK + 0.01, "relaxed"))
    p, _, _ = ctrl._reference(_info(0.01, P_TASK + np.array([0.0, 0.3, 0.0])))  # pushed 30 cm off
    np.testing.assert_allclose(p, P_TASK + np.array([0.0, 0.3, 0.0]), atol=1e-12)
    assert ctrl.replans == 2
    with pytest.raises(ValueError, match="recover_error"):
        UnifiedTaskController(recover_error=0.0)
    with pytest.raises(ValueError, match="recover_speed"):
        UnifiedTaskController(recover_speed=-1.0)


def test_a_moving_ee_is_slowed_before_it_returns():
    ctrl = UnifiedTaskController()
    p_e, v_e = P_TASK + np.array([0.01, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    info = _info(0.0, p_e, "relaxed")
    info["ee_vel"] = v_e
    p, v, a = ctrl._reference(info)
    np.testing.assert_allclose(v, v_e, atol=1e-12)  # the reference moves as the EE does: no jump
    ps, vs, acc, t = [p], [v], [a], 0.0
    while t < 3.0:
        t += 0.001
        p, v, a = ctrl._reference(_info(t, p))
        ps.append(p), vs.append(v), acc.append(a)
    speed, accel = np.linalg.norm(vs, axis=1), np.linalg.norm(acc, axis=1)
    assert speed.max() <= 1.0 + 1e-6 and accel.max() <= ctrl.recover_accel
    assert np.all(np.diff(speed[: int(0.1 / 0.001)]) < 0)  # it slows first
    np.testing.assert_allclose(ps[-1], P_TASK, atol=1e-9)
