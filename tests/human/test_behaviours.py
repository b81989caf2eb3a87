"""Behaviours on synthetic contexts (kinematic hand: the hand follows the command)."""

import numpy as np
import pytest

from hrc_gym.errors import UnknownNameError
from hrc_gym.human import (
    Approach, Guide, HandCommand, Handover, HumanContext, PassBy, RandomReach, Reach,
    Sequence, Still, Trajectory, min_jerk,
)

SEGMENTS = {  # synthetic arm, m
    "shoulder": ((0.0, 0.0, 0.0), (0.0, 0.0, 0.16)),
    "upper_arm": ((0.0, 0.0, 0.16), (0.42, 0.0, 0.16)),
    "forearm": ((0.42, 0.0, 0.16), (0.81, 0.0, 0.16)),
    "wrist_1": ((0.81, 0.0, 0.16), (0.81, 0.13, 0.16)),
    "wrist_2": ((0.81, 0.13, 0.16), (0.81, 0.13, 0.06)),
    "wrist_3": ((0.81, 0.13, 0.06), (0.81, 0.13, 0.0)),
    "gripper": ((0.81, 0.13, 0.0), (0.81, 0.13, -0.12)),
}
RADII = {"shoulder": 0.06, "upper_arm": 0.05, "forearm": 0.04, "wrist_1": 0.035,
         "wrist_2": 0.035, "wrist_3": 0.035, "gripper": 0.03}
EE = (0.81, 0.13, -0.15)
R_H = 0.04
DT = 0.01


def make_ctx(t=0.0, p=(0.5, 0.5, 0.3), v=(0, 0, 0), ee_pos=EE, ee_vel=(0, 0, 0), ee_rot=None,
             segments=None, contact_force=0.0, in_contact_with=()):
    segs = {k: (np.array(a, float), np.array(b, float))
            for k, (a, b) in (SEGMENTS if segments is None else segments).items()}
    return HumanContext(t=t, p=p, v=v, ee_pos=ee_pos, ee_vel=ee_vel,
                        ee_rot=np.eye(3) if ee_rot is None else ee_rot, segments=segs,
                        radii=dict(RADII), r_h=R_H, contact_force=contact_force,
                        in_contact_with=tuple(in_contact_with))


def surface_dist(p, name, segments=SEGMENTS):
    a, b = (np.array(x, float) for x in segments[name])
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    return np.linalg.norm(p - (a + t * (b - a))) - RADII[name] - R_H


def run(beh, T, p0=(0.5, 0.5, 0.3), seed=0, ctx_kw=lambda t, p: {}, until_done=False):
    """Reset, then step with a kinematic hand (p <- cmd.p); returns (times, commands)."""
    p = np.array(p0, float)
    beh.reset(np.random.default_rng(seed), make_ctx(0.0, p, **ctx_kw(0.0, p)))
    ts, cmds = [], []
    for k in range(int(round(T / DT)) + 1):
        t = k * DT
        cmd = beh.command(make_ctx(t, p, **ctx_kw(t, p)))
        ts.append(t), cmds.append(cmd)
        p = cmd.p
        if until_done and beh.done:
            break
    return np.array(ts), cmds


def arr(cmds, field):
    return np.array([getattr(c, field) for c in cmds])


# --- data classes -------------------------------------------------------------------

def test_context_copies_and_validates():
    src = np.array([0.1, 0.2, 0.3])
    ctx = make_ctx(p=src)
    src[0] = 9.0
    assert ctx.p[0] == 0.1 and ctx.p.dtype == np.float64
    with pytest.raises(ValueError, match=r"HumanContext.v must have shape \(3,\)"):
        make_ctx(v=(0, 0))
    with pytest.raises(ValueError, match="ee_rot"):
        make_ctx(ee_rot=np.eye(2))
    with pytest.raises(ValueError, match="radii lacks"):
        HumanContext(t=0, p=src, v=src, ee_pos=src, ee_vel=src, ee_rot=np.eye(3),
                     segments={"x": (src, src)}, radii={}, r_h=0.04)
    assert make_ctx(contact_force=3.0).in_contact
    assert make_ctx(in_contact_with=["gripper"]).in_contact
    assert not make_ctx().in_contact


def test_hand_command_validates():
    c = HandCommand(p=[1, 2, 3], v=[0, 0, 0], a=[0, 0, 0])
    assert c.force_ee.shape == (3,) and not c.holding and not c.torque_ee.any()
    with pytest.raises(ValueError, match="HandCommand.a must be finite"):
        HandCommand(p=[1, 2, 3], v=[0, 0, 0], a=[0, np.inf, 0])


# --- min-jerk, Still, Reach ---------------------------------------------------------

def test_min_jerk_profile():
    p0, p1, T = np.array([0.0, 1.0, 2.0]), np.array([0.3, 0.5, 2.0]), 0.8
    assert np.allclose(min_jerk(p0, p1, T, 0.0)[0], p0)
    assert np.allclose(min_jerk(p0, p1, T, T / 2)[0], (p0 + p1) / 2)
    for tau in np.linspace(0.01, T - 0.01, 17):  # analytic v, a match finite differences
        h = 1e-6
        pm, vm, _ = min_jerk(p0, p1, T, tau - h)
        pp, vp, _ = min_jerk(p0, p1, T, tau + h)
        _, v, a = min_jerk(p0, p1, T, tau)
        np.testing.assert_allclose(v, (pp - pm) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(a, (vp - vm) / (2 * h), atol=1e-4)
    peak = np.linalg.norm(min_jerk(p0, p1, T, T / 2)[1])
    assert peak == pytest.approx(1.875 * np.linalg.norm(p1 - p0) / T)


def test_still_holds_reset_or_given_position():
    ts, cmds = run(Still(), 0.5, p0=(0.1, 0.2, 0.3))
    assert np.allclose(arr(cmds, "p"), [0.1, 0.2, 0.3]) and not arr(cmds, "v").any()
    b = Still(position=(1, 1, 1), duration=0.3)
    ts, cmds = run(b, 0.5)
    assert np.allclose(cmds[-1].p, 1.0) and b.done


def test_reach_min_jerk_exact():
    target, T, t0 = np.array([0.7, 0.0, 0.5]), 0.8, 0.2
    b = Reach(target=target, duration=T, start_time=t0)
    ts, cmds = run(b, 1.5)
    p0 = np.array([0.5, 0.5, 0.3])
    for t, c in zip(ts, cmds):
        ref = min_jerk(p0, target, T, t - t0)
        for x, y in zip((c.p, c.v, c.a), ref):
            np.testing.assert_allclose(x, y, atol=1e-12)
    assert np.allclose(cmds[int(0.15 / DT)].p, p0) and np.allclose(cmds[-1].p, target)
    assert b.done


def test_reach_default_target_is_ee_and_done_timing():
    b = Reach(duration=0.5)
    ts, cmds = run(b, 0.45)
    assert not b.done
    b.command(make_ctx(t=0.5))
    assert b.done and np.allclose(b.command(make_ctx(t=0.6)).p, EE)


# --- Approach -----------------------------------------------------------------------

def test_approach_stops_at_stop_distance_with_smooth_speed():
    speed = 0.4
    b = Approach(link="forearm", speed=speed, start_time=0.1, stop_distance=0.05)
    ts, cmds = run(b, 3.0, p0=(0.6, 0.6, 0.3))
    p, v, a = arr(cmds, "p"), arr(cmds, "v"), arr(cmds, "a")
    s = np.linalg.norm(v, axis=1)
    assert b.done
    assert surface_dist(p[-1], "forearm") == pytest.approx(0.05, abs=1.5e-3)
    assert s.max() <= speed + 1e-12 and s.max() > 0.99 * speed
    assert not s[: int(0.1 / DT)].any()  # waits until start_time
    # acceleration bounded and consistent with the velocity profile (no jumps)
    assert np.linalg.norm(a, axis=1).max() < 2.0 * speed / 0.2
    fd = np.linalg.norm(np.diff(v, axis=0), axis=1) / DT
    assert fd.max() < 2.0 * speed / 0.2
    # moved straight toward the closest segment point (0.6, 0, 0.16)
    u = np.array([0.0, -0.6, -0.14]) / np.hypot(0.6, 0.14)
    off = p - p[0]
    np.testing.assert_allclose(off - np.outer(off @ u, u), 0.0, atol=1e-12)


def test_approach_tracks_moving_link():
    def ctx_kw(t, p):  # the forearm slides +x at 0.1 m/s
        return {"segments": {**SEGMENTS, "forearm": ((0.42 + 0.1 * t, 0, 0.16),
                                                     (0.81 + 0.1 * t, 0, 0.16))}}
    b = Approach(link="forearm", speed=0.3, stop_distance=0.02)
    ts, cmds = run(b, 4.0, p0=(1.2, 0.5, 0.16), ctx_kw=ctx_kw, until_done=True)
    assert b.done
    segs = ctx_kw(ts[-1], None)["segments"]
    assert surface_dist(cmds[-1].p, "forearm", segs) == pytest.approx(0.02, abs=2e-3)


def test_approach_contact_mode_stops_where_contact_reported():
    def ctx_kw(t, p):
        touching = surface_dist(p, "gripper") <= 0.0
        return {"in_contact_with": ("gripper",) if touching else (),
                "contact_force": 5.0 if touching else 0.0}
    b = Approach(link="gripper", speed=0.5)
    ts, cmds = run(b, 3.0, p0=(0.81, 0.6, -0.06), ctx_kw=ctx_kw)
    p = arr(cmds, "p")
    k = next(i for i, c in enumerate(cmds) if b.done and np.allclose(c.p, cmds[-1].p))
    assert b.done and b.contact
    assert -0.011 <= surface_dist(p[-1], "gripper") <= 0.0  # stopped at the surface
    assert np.allclose(p[k:], p[-1])  # and holds there
    s = np.linalg.norm(arr(cmds, "v"), axis=1)
    assert s[k - 1] < 0.5 * s.max()  # decelerating when it touches


def test_approach_contact_mode_without_contact_stops_at_zero_distance():
    """``"ee"``: heads for the TCP, stops where the hand meets the gripper capsule."""
    b = Approach(link="ee", speed=0.5)
    ts, cmds = run(b, 3.0, p0=(0.81, 0.6, -0.15))
    assert b.done and not b.contact
    assert surface_dist(cmds[-1].p, "gripper") == pytest.approx(0.0, abs=1e-3)
    off = cmds[-1].p - np.array([0.81, 0.6, -0.15])
    np.testing.assert_allclose(np.cross(off, np.array(EE) - (0.81, 0.6, -0.15)), 0.0, atol=1e-12)  # on the line to the TCP


def test_approach_unknown_link():
    b = Approach(link="elbow")
    with pytest.raises(UnknownNameError) as ei:
        b.reset(np.random.default_rng(0), make_ctx())
    msg = str(ei.value)
    assert isinstance(ei.value, KeyError) and not msg.startswith(("'", '"'))
    assert "'elbow'" in msg and all(n in msg for n in [*SEGMENTS, "ee"])


@pytest.mark.parametrize("kw, match", [(dict(speed=0), "speed"), (dict(ramp_time=-1), "ramp_time"),
                                       (dict(stop_distance=np.nan), "stop_distance")])
def test_approach_invalid(kw, match):
    with pytest.raises(ValueError, match=match):
        Approach(**kw)


# --- PassBy, RandomReach, Trajectory -------------------------------------------------

def test_pass_by_straight_with_peak_speed():
    start, end = np.array([0.5, 0.5, 0.3]), np.array([0.5, -0.5, 0.3])
    b = PassBy(start=start, end=end, speed=0.8, start_time=0.3)
    ts, cmds = run(b, 3.0, p0=start)
    p, s = arr(cmds, "p"), np.linalg.norm(arr(cmds, "v"), axis=1)
    assert s.max() == pytest.approx(0.8, rel=1e-3)
    assert np.allclose(p[:, [0, 2]], [0.5, 0.3]) and np.allclose(p[-1], end)
    assert b.done and ts[np.argmax(s > 0)] == pytest.approx(0.31)


def test_pass_by_transfers_to_start_first_and_default_end_mirrors_through_ee():
    b = PassBy(start=(0.6, 0.5, 0.3), speed=0.5)
    ts, cmds = run(b, 4.0, p0=(0.5, 0.5, 0.3))
    p = arr(cmds, "p")
    assert np.linalg.norm(np.diff(p, axis=0), axis=1).max() < 0.5 * DT * 1.01  # no jumps
    assert np.min(np.linalg.norm(p - [0.6, 0.5, 0.3], axis=1)) < 1e-4
    assert np.allclose(p[-1], [2 * 0.81 - 0.6, 2 * 0.13 - 0.5, 0.3]) and b.done


def random_traj(seed, **kw):
    return arr(run(RandomReach(**kw), 4.0, seed=seed)[1], "p")


def test_random_reach_seeded_inside_box_and_speed_bounded():
    kw = dict(low=(0.2, -0.3, 0.1), high=(0.6, 0.3, 0.5), max_speed=1.0)
    a, b, c = random_traj(1, **kw), random_traj(1, **kw), random_traj(2, **kw)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.05
    inside = a[int(2.0 / DT):]  # after the first reach (which starts outside)
    assert np.all(inside >= np.array(kw["low"]) - 1e-9)
    assert np.all(inside <= np.array(kw["high"]) + 1e-9)
    assert np.linalg.norm(np.diff(a, axis=0), axis=1).max() / DT <= 1.0 + 1e-6
    assert len({tuple(np.round(x, 6)) for x in a}) > 100  # actually moves


def test_random_reach_independent_of_later_outer_rng_use_and_finishes():
    beh = RandomReach(n_reaches=2, pause_range=(0.0, 0.0), duration_range=(0.5, 0.5))
    rng = np.random.default_rng(5)
    beh.reset(rng, make_ctx())
    first = [beh.command(make_ctx(t=k * DT)).p for k in range(300)]
    rng2 = np.random.default_rng(5)
    beh.reset(rng2, make_ctx())
    rng2.random(100)  # the env keeps using its rng
    second = [beh.command(make_ctx(t=k * DT)).p for k in range(300)]
    np.testing.assert_array_equal(first, second)
    assert beh.done


def test_random_reach_invalid():
    with pytest.raises(ValueError, match="low"):
        RandomReach(low=(1, 0, 0), high=(0, 1, 1))
    with pytest.raises(ValueError, match="duration_range"):
        RandomReach(duration_range=(0.0, 1.0))


def test_trajectory_wraps_and_validates():
    f = lambda t: (np.array([t, 0, 0]), np.array([1.0, 0, 0]), np.zeros(3))  # noqa: E731
    b = Trajectory(fn=f, duration=1.0, relative_time=True)
    b.reset(np.random.default_rng(0), make_ctx(t=2.0))
    assert np.allclose(b.command(make_ctx(t=2.5)).p, [0.5, 0, 0]) and not b.done
    b.command(make_ctx(t=3.0))
    assert b.done
    bad = [lambda t: (np.zeros(2), np.zeros(3), np.zeros(3)), lambda t: np.zeros(3),
           lambda t: (np.zeros(3), np.full(3, np.nan), np.zeros(3))]
    for g, match in zip(bad, [r"p must have shape \(3,\)", "triple", "v must be finite"]):
        tb = Trajectory(fn=g)
        tb.reset(np.random.default_rng(0), make_ctx())
        with pytest.raises(ValueError, match=match):
            tb.command(make_ctx())
    with pytest.raises(ValueError, match="callable"):
        Trajectory(fn=3)


# --- Guide, Handover ----------------------------------------------------------------

class PointEE:
    """EE as a free 2 kg point mass pushed by the hand's force_ee; contact within 3 cm."""

    def __init__(self):
        self.x, self.v, self.rot = np.array(EE, float), np.zeros(3), np.eye(3)

    def kw(self, t, p):
        touching = np.linalg.norm(p - self.x) <= R_H + 0.03
        return {"ee_pos": self.x, "ee_vel": self.v, "ee_rot": self.rot,
                "in_contact_with": ("gripper",) if touching else ()}

    def step(self, cmd):
        if cmd.holding:
            self.v = self.v + DT * cmd.force_ee / 2.0
        self.x = self.x + DT * self.v


def run_grasp(beh, T):
    ee, p = PointEE(), np.array([0.81, 0.5, -0.15])
    beh.reset(np.random.default_rng(0), make_ctx(0.0, p, **ee.kw(0, p)))
    cmds, xs, vs = [], [], []
    for k in range(int(T / DT)):
        cmd = beh.command(make_ctx(k * DT, p, **ee.kw(k * DT, p)))
        cmds.append(cmd), xs.append(ee.x), vs.append(ee.v)
        ee.step(cmd)
        p = cmd.p
    return np.array(xs), np.array(vs), cmds


def test_guide_eq4_force_settles_releases_retracts():
    b = Guide(displacement=(0.0, 0.0, 0.1), max_force=5.0)
    xs, vs, cmds = run_grasp(b, 8.0)
    hold = [i for i, c in enumerate(cmds) if c.holding]
    assert hold and hold == list(range(hold[0], hold[-1] + 1))  # one contiguous hold
    f = arr(cmds, "force_ee")
    assert np.linalg.norm(f, axis=1).max() == pytest.approx(5.0)  # saturated at first
    assert not f[hold[-1] + 1:].any() and not f[: hold[0]].any()
    i = hold[-1]  # unsaturated step: exactly eq. (4) with the default gains
    np.testing.assert_allclose(f[i], -60 * (xs[i] - b.p_g) - 30 * vs[i], atol=1e-12)
    np.testing.assert_allclose(cmds[i].p, xs[i] + b._offset, atol=1e-12)
    assert np.linalg.norm(xs[hold[-1]] - b.p_g) < 0.01  # settled at the goal when released
    # while holding, the hand follows the EE with the grasp offset
    assert np.linalg.norm(np.diff(arr(cmds, "p")[hold] - 0, axis=0), axis=1).max() < 0.01
    away = cmds[i].p - xs[i + 1]  # hand minus EE at release
    retract = cmds[-1].p - cmds[i].p
    assert b.done and np.linalg.norm(retract) == pytest.approx(0.15, abs=1e-3)
    assert retract @ away / np.linalg.norm(away) == pytest.approx(0.15, abs=1e-3)
    # released exactly settle_time (0.5 s) after |e| < tol and |v| < 0.01 began to hold
    ok = (np.linalg.norm(xs - b.p_g, axis=1) < 0.01) & (np.linalg.norm(vs, axis=1) < 0.01)
    j = hold[-1]
    while ok[j - 1]:
        j -= 1
    assert ok[j:hold[-1] + 1].all() and (hold[-1] + 1 - j) * DT == pytest.approx(0.5, abs=1.5 * DT)
    assert j > hold[0]  # settling took a while (not trivially settled at grasp)


def test_guide_force_formula_matrix_gains():
    b = Guide(goal=(1.0, 0.0, 0.0), K_hp=np.diag([10.0, 20.0, 30.0]), K_hd=1.0, max_force=1e3)
    b.reset(np.random.default_rng(0), make_ctx(p=(0.81, 0.13 + R_H, -0.15)))
    c = b.command(make_ctx(p=(0.81, 0.13 + R_H, -0.15), in_contact_with=("gripper",)))
    c = b.command(make_ctx(t=0.01, p=c.p, ee_vel=(0.1, 0.0, 0.0), in_contact_with=("gripper",)))
    e = np.array(EE) - [1.0, 0.0, 0.0]
    np.testing.assert_allclose(c.force_ee, -np.array([10, 20, 30]) * e - [0.1, 0, 0])
    assert c.holding and np.allclose(c.v, [0.1, 0, 0])
    with pytest.raises(ValueError, match="K_hp"):
        Guide(K_hp=np.ones((2, 2)))


def test_handover_twists_about_tool_axis_then_releases():
    rot = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])  # tool axis (column 2) = +y
    b = Handover(torque=1.0, twist_duration=0.5)
    ee = PointEE()
    ee.rot = rot
    p = np.array([0.81, 0.5, -0.15])
    b.reset(np.random.default_rng(0), make_ctx(0.0, p, **ee.kw(0, p)))
    cmds = []
    for k in range(300):
        cmds.append(b.command(make_ctx(k * DT, p, **ee.kw(k * DT, p))))
        p = cmds[-1].p
    hold = [c for c in cmds if c.holding]
    assert len(hold) * DT == pytest.approx(0.5, abs=1.5 * DT)
    for c in hold:
        np.testing.assert_allclose(c.torque_ee, [0, 1.0, 0])
        assert not c.force_ee.any()
    assert b.done and not cmds[-1].holding and not cmds[-1].torque_ee.any()
    expected = np.linalg.norm(b._offset) + 0.15  # retracted along the hand-EE offset
    assert np.linalg.norm(cmds[-1].p - EE) == pytest.approx(expected, abs=1e-6)


# --- Sequence -----------------------------------------------------------------------

def test_sequence_switches_and_resets_children_with_switch_context():
    seq = Sequence(behaviours=[("reach", {"target": (0.6, 0.4, 0.3), "duration": 0.5}),
                               Still(duration=0.2),
                               Reach(target=(0.5, 0.5, 0.3), duration=0.5)])
    ts, cmds = run(seq, 1.5)
    p = arr(cmds, "p")
    assert np.allclose(p[int(0.6 / DT)], [0.6, 0.4, 0.3])  # first reach done, Still holds
    assert seq.index == 2 and seq.done and np.allclose(p[-1], [0.5, 0.5, 0.3])
    assert np.linalg.norm(np.diff(p, axis=0), axis=1).max() < 0.03  # continuous hand-over
    k = int(round(0.7 / DT)) + 1  # second reach starts at its switch time
    assert not np.allclose(p[k + 5], p[k - 1])


def test_sequence_deterministic_with_random_child():
    def make():
        return Sequence(behaviours=[RandomReach(n_reaches=1), "still"])
    a = arr(run(make(), 2.0, seed=3)[1], "p")
    b = arr(run(make(), 2.0, seed=3)[1], "p")
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="at least one"):
        Sequence()


def test_command_before_reset_raises():
    with pytest.raises(RuntimeError, match="before reset"):
        Reach().command(make_ctx())


def test_wait_for_task_holds_until_the_robot_task_clock():
    from dataclasses import replace

    from hrc_gym.human import Reach, WaitForTask

    beh = WaitForTask(task_time=2.0, behaviour=Reach(target=[0.5, 0.0, 0.5], duration=1.0))
    c0 = replace(make_ctx(t=0.0), task_time=0.0)
    beh.reset(np.random.default_rng(0), c0)
    held = beh.command(replace(make_ctx(t=5.0), task_time=1.5))
    np.testing.assert_allclose(held.p, c0.p)  # the wall clock is past 2 s, the task clock is not
    assert not beh.started
    beh.command(replace(make_ctx(t=5.1), task_time=2.0))
    assert beh.started and not beh.done
