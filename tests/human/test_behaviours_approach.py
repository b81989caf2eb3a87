"""Approach: where the hand comes from (direction, start), chase or fixed goal, "ee" aimed at
the gripper's surface; synthetic contexts (kinematic hand) and one MuJoCo episode."""
import numpy as np
import pytest

from hrc_gym.errors import UnknownNameError
from hrc_gym.human import Approach, make_behaviour

from .test_behaviours import DT, R_H, RADII, SEGMENTS, arr, make_ctx, run, surface_dist

TCP_INSIDE = (0.81, 0.13, -0.135)  # 15 mm past the gripper segment's end, inside its 30 mm radius


def test_ee_stop_distance_zero_ends_on_the_gripper_surface():
    """The TCP is inside the gripper capsule: aiming at the TCP itself, d = 0 would be 15 mm
    inside the gripper. The hand heads for the TCP and stops on the capsule's surface."""
    def ctx_kw(t, p):
        return {"ee_pos": TCP_INSIDE}
    p0 = np.array([0.81, 0.6, -0.135])
    b = Approach(link="ee", speed=0.4, stop_distance=0.0)
    ts, cmds = run(b, 3.0, p0=p0, ctx_kw=ctx_kw, until_done=True)
    assert b.done and not b.contact
    p = cmds[-1].p
    assert surface_dist(p, "gripper") == pytest.approx(0.0, abs=1e-9)  # exactly on the surface
    np.testing.assert_allclose(np.cross(p - p0, np.subtract(TCP_INSIDE, p0)), 0.0, atol=1e-12)
    assert np.linalg.norm(p - TCP_INSIDE) > R_H + 0.01  # it did not go for the TCP itself


def test_ee_stop_distance_zero_touches_the_gripper_in_the_simulation():
    """MuJoCo: the hand reaches the gripper (surface distance ~0), holds there, and does not
    press (before: it went for the TCP, 35 mm inside, never arrived and pushed the compliant
    robot 0.4 m away with the drive's 150 N)."""
    from hrc_gym.control import UnifiedTaskController
    from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
    from hrc_gym.envs import TrackEnv

    home = np.array([0.45, 0.0, 0.30])
    env = TrackEnv(human=("approach", {"link": "ee", "speed": 0.3, "stop_distance": 0.0}),
                   trajectory=WaypointTrajectory([Waypoint(0.0, home)]))
    ctrl = UnifiedTaskController()
    _, info = env.reset(seed=0)
    g = env.capsule_names.index("gripper")
    d_done, forces = None, []
    for _ in range(300):
        _, _, term, _, info = env.step(ctrl(info))
        forces.append(info["contact_force"])
        if env.behaviour.done and d_done is None:
            d_done = info["distances"][g]
        assert not term
    assert d_done is not None and abs(d_done) < 1.5e-3  # arrived touching
    assert abs(info["distances"][g]) < 1e-3 and info["contact_forces"][g] > 0.0  # still touching
    assert max(forces) < 10.0  # touching, not pressing
    assert np.linalg.norm(info["ee_pos"] - home) < 0.01
    env.close()


def test_direction_fixed_comes_from_that_side_in_a_straight_line():
    speed, p0 = 0.4, np.array([0.6, 0.6, 0.3])
    b = Approach(link="forearm", speed=speed, direction=(0.0, 0.0, 2.0), mode="fixed", stop_distance=0.05)
    ts, cmds = run(b, 6.0, p0=p0, until_done=True)
    assert b.done
    np.testing.assert_allclose(b.direction, (0, 0, 1))
    c = np.array([0.6, 0.0, 0.16])  # the forearm point nearest the hand at reset
    start = c + np.linalg.norm(p0 - c) * np.array([0.0, 0.0, 1.0])
    T = 1.875 * np.linalg.norm(start - p0) / speed  # the move there: min-jerk, peak speed `speed`
    p, v = arr(cmds, "p"), arr(cmds, "v")
    k = int(np.ceil(T / DT))  # the first approach step: it moved off `start` by < 1e-5 m
    assert np.linalg.norm(p[k] - start) < 1e-5 and np.linalg.norm(p[k - 1] - start) < 1e-5
    assert np.linalg.norm(v[:k], axis=1).max() == pytest.approx(speed, rel=1e-3)
    # from the start point straight down (-direction) to 5 cm above the forearm
    np.testing.assert_allclose(p[k:, :2] - start[:2], 0.0, atol=1e-12)
    assert np.all(v[k:, 2] <= 0.0) and np.allclose(v[k:, :2], 0.0)
    assert surface_dist(p[-1], "forearm") == pytest.approx(0.05, abs=1e-9)


def test_start_point_then_approach_after_start_time():
    start = np.array([1.1, 0.13, -0.06])
    b = Approach(link="gripper", speed=0.5, start=start, start_time=4.0, stop_distance=0.02)
    ts, cmds = run(b, 8.0, p0=(0.5, 0.5, 0.3), until_done=True)
    p, v = arr(cmds, "p"), arr(cmds, "v")
    moved = int(np.ceil(1.875 * np.linalg.norm(start - (0.5, 0.5, 0.3)) / 0.5 / DT))
    assert moved < 400  # the move ends before start_time ...
    np.testing.assert_allclose(p[moved:401] - start, 0.0, atol=1e-12)  # ... so the hand waits there
    assert not v[moved:401].any() and v[402:410].any()
    assert b.done and surface_dist(p[-1], "gripper") == pytest.approx(0.02, abs=1e-9)
    np.testing.assert_allclose(p[-1][1:], start[1:], atol=1e-12)  # along x, from the start point


def test_fixed_goes_where_the_link_was_chase_follows_it():
    def ctx_kw(t, p):  # the forearm moves away from the hand, -y at 0.1 m/s for 2 s
        y = -0.1 * min(t, 2.0)
        return {"segments": {**SEGMENTS, "forearm": ((0.42, y, 0.16), (0.81, y, 0.16))}}
    p0 = (0.6, 0.5, 0.16)
    at_start = ctx_kw(0.5, None)["segments"]
    ends = {}
    for mode in ("chase", "fixed"):
        b = Approach(link="forearm", speed=0.3, stop_distance=0.02, start_time=0.5, mode=mode)
        ts, cmds = run(b, 5.0, p0=p0, ctx_kw=ctx_kw, until_done=True)
        assert b.done
        ends[mode] = (ts[-1], arr(cmds, "p"))
    t_end, p = ends["fixed"]
    assert surface_dist(p[-1], "forearm", at_start) == pytest.approx(0.02, abs=1e-9)
    off = p - p[0]
    u = off[-1] / np.linalg.norm(off[-1])
    np.testing.assert_allclose(off - np.outer(off @ u, u), 0.0, atol=1e-12)  # a straight line
    assert surface_dist(p[-1], "forearm", ctx_kw(t_end, None)["segments"]) == pytest.approx(0.02 + 0.15, abs=1e-9)
    t_end, p = ends["chase"]
    assert surface_dist(p[-1], "forearm", ctx_kw(t_end, None)["segments"]) == pytest.approx(0.02, abs=2e-3)


@pytest.mark.parametrize("kw, exc, needles", [
    (dict(mode="orbit"), UnknownNameError, ["Approach.mode", "'orbit'", "chase, fixed"]),
    (dict(direction=(0, 0, 0)), ValueError, ["Approach.direction", "nonzero"]),
    (dict(direction=(1, np.nan, 0)), ValueError, ["Approach.direction", "finite"]),
    (dict(direction=(1, 0)), ValueError, ["Approach.direction", "shape (3,)"]),
    (dict(start="left"), ValueError, ["Approach.start", "3-vector"]),
    (dict(start=(0, 0, np.inf)), ValueError, ["Approach.start", "finite"]),
    (dict(direction=(0, 1, 0), start=(0, 0, 0)), ValueError, ["direction or start"]),
    (dict(link=3), ValueError, ["Approach.link"]),
])
def test_invalid_parameters(kw, exc, needles):
    with pytest.raises(exc) as ei:
        Approach(**kw)
    for n in needles:
        assert n in str(ei.value)


def test_new_parameters_by_name():
    b = make_behaviour(("approach", {"link": "wrist_3", "mode": "fixed", "direction": [0, 2, 0]}))
    assert isinstance(b, Approach) and b.mode == "fixed" and np.allclose(b.direction, (0, 1, 0))
    assert set(RADII) == set(SEGMENTS)
    b.reset(np.random.default_rng(0), make_ctx())
    assert not b.done
