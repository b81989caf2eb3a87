"""Who caused a violation: ViolationAttribution on hand-made steps and in the physics."""
import numpy as np
import pytest

from hrc_gym.envs.attribution import ViolationAttribution
from hrc_gym.envs.track import TrackEnv
from hrc_gym.human import HandDrive
from hrc_gym.robot import RobotModel

F_C, K = 140.0, 75_000.0
DT = 0.01


R = 0.05  # capsule and hand radii of the synthetic pair


def _step(att, i, v, v_r, v_bar=-0.25, f=0.0, y=0.0, hy=1.0):
    """A capsule along x at height y, the hand sphere at height hy above it (n = +y)."""
    a, b, p = np.array([[0.0, y, 0.0]]), np.array([[1.0, y, 0.0]]), np.array([[0.5, hy, 0.0]])
    d = hy - y - 2 * R
    return att.update((i + 1) * DT, p, a, b, [R], [R], [d], [v], [v_r], [v_bar], [f], F_C, K)


def test_velocity_split_synthetic():
    att = ViolationAttribution()
    hand = _step(att, 0, v=-0.5, v_r=0.0)  # a hand running into a robot that stands still
    assert hand["cost_human"] == 1.0 and hand["cost_robot"] == 0.0
    assert hand["violation_robot"] == 0.0 and hand["violation_human"] == pytest.approx(0.25)
    away = _step(att, 1, v=-0.5, v_r=0.1)  # ... or moves away
    assert away["cost_human"] == 1.0 and away["cost_robot"] == 0.0
    robot = _step(att, 2, v=-0.5, v_r=-0.5)  # a robot moving into a hand that stands still
    assert robot["cost_robot"] == 1.0 and robot["cost_human"] == 0.0 and robot["violation_robot"] == pytest.approx(0.25)
    both = _step(att, 3, v=-0.5, v_r=-0.3)  # both approach: the robot's own excess is its part
    assert both["cost_robot"] == 1.0
    assert both["violation_robot"] == pytest.approx(0.05) and both["violation_human"] == pytest.approx(0.2)
    chase = _step(att, 4, v=0.1, v_r=-0.4)  # the hand retreats faster than the robot follows
    assert chase["cost_robot"] == chase["cost_human"] == 0.0 and chase["violation_robot"] == 0.0
    # deep in contact the boundary asks for a retreat (v̄ > 0): a still robot is not at fault
    deep = _step(att, 5, v=-0.1, v_r=0.0, v_bar=0.05, hy=2 * R - 0.004)
    assert deep["cost_robot"] == 0.0 and deep["cost_human"] == 1.0


def test_force_split_synthetic():
    att = ViolationAttribution()
    # a hand pushes into a robot that yields (it moves away, -y): the robot's part is negative
    for i in range(6):
        out = _step(att, i, v=-0.12, v_r=0.02, f=50.0 * i, y=-0.0002 * i, hy=2 * R + 0.001 - 0.0012 * i)
    assert out["contact_force_human"] == 250.0 and out["contact_force_robot"] == 0.0
    assert out["cost_human"] == 1.0 and out["cost_robot"] == 0.0
    assert out["penetration_robot"][0] == pytest.approx(-0.001 - 0.0002 * 5)  # it is short of the hand
    # separation; then the robot creeps (2 mm/s, far inside v̄) into a hand that stands still
    # until the spring force exceeds F_c
    hy = 2 * R + 0.001
    _step(att, 6, v=0.0, v_r=0.0, hy=hy)
    for i in range(7, 300):
        y = 0.002 * (i - 6) * DT
        pen = max(y - 0.001, 0.0)
        out = _step(att, i, v=-0.002, v_r=-0.002, f=K * pen, y=y, hy=hy)
        if K * pen > F_C:
            break
    assert out["violation_robot"] == 0.0  # the velocity criterion alone would not see it
    assert out["cost_robot"] == 1.0 and out["cost_human"] == 0.0
    assert out["penetration_robot"][0] == pytest.approx(pen)
    # a reset (time does not increase) restarts: a contact present at a reset is the robot's
    assert _step(att, -1, v=0.0, v_r=0.0, f=200.0, y=y, hy=hy)["cost_robot"] == 1.0


def _run(hand, steps, torque, hand_start, drive=None, **env_kwargs):
    env = TrackEnv(human=hand, hand_start=np.asarray(hand_start), hand_start_noise=0.0,
                   reset_noise_scale=0.0, hand_drive=drive, **env_kwargs)
    robot = RobotModel()
    _, info = env.reset(seed=0)
    q0 = info["q"].copy()
    infos = []
    for i in range(steps):
        s = robot.compute(info["q"], info["qd"], info["q_fingers"], info["qd_fingers"])
        _, _, term, _, info = env.step(torque(i, s, q0))
        assert not term
        infos.append(info)
    env.close()
    return infos


def _hold(i, s, q0):
    """Stiff joint PD about the start pose (30 rad/s, critically damped), gravity compensated:
    a robot that stands still, and barely moves when struck."""
    return s.bias + s.M @ (-900.0 * (s.q - q0) - 60.0 * s.qd)


def _sum(infos, key):
    return sum(i[key] for i in infos)


def test_hand_running_into_a_still_robot_is_the_humans():
    hand = ("approach", {"link": "forearm", "speed": 0.8, "ramp_time": 0.01})  # holds where it hits
    infos = _run(hand, 150, _hold, hand_start=(0.45, 0.45, 0.45))
    assert max(i["contact_force"] for i in infos) > F_C  # a real violation, by the hand
    assert _sum(infos, "cost_human") > 0 and _sum(infos, "cost_robot") == 0
    assert max(i["contact_force_robot"] for i in infos) < F_C  # no robot-attributed contact above the limit
    assert all(i["cost"] == max(i["cost_robot"], i["cost_human"]) for i in infos)


def test_robot_moving_into_a_still_hand_is_the_robots():
    env = TrackEnv(reset_noise_scale=0.0, hand_start_noise=0.0)
    env.reset(seed=0)
    ee = env.data.site_xpos[env.ix.ee_site].copy()
    env.close()
    target = ee + np.array([0.0, 0.20, 0.0])
    push = lambda i, s, q0: s.bias + s.M @ _ee_pd(s, target)  # noqa: E731
    infos = _run(("still", {}), 120, push, hand_start=ee + np.array([0.0, 0.16, 0.0]))
    first = next(k for k, i in enumerate(infos) if i["contact_force"] > 0)
    assert max(np.linalg.norm(i["hand_vel"]) for i in infos[:first]) < 1e-3  # the hand stood still
    assert _sum(infos[:first + 1], "cost_robot") > 0 and _sum(infos[:first + 1], "cost_human") == 0
    assert max(i["violation_robot"] for i in infos) > 0.1


def _ee_pd(s, target, kp=40.0, kd=12.0, axes=(0, 1, 2)):
    """Joint accelerations that pull the EE toward ``target`` along ``axes`` (damped least squares)."""
    acc = np.zeros(3)
    ax = list(axes)
    acc[ax] = kp * (target - s.ee_pos)[ax] - kd * s.ee_vel[ax]
    acc -= s.ee_dJdq_v
    J = s.J_v
    return J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), acc) - 5.0 * s.qd


def test_slow_pushing_into_a_still_hand_above_the_limit_is_the_robots():
    # a hand held stiffly in place (a pinned hand), the gripper beside it, pushed by a slowly
    # growing force: the robot creeps (mm/s) into the hand until the contact exceeds F_c
    env = TrackEnv(reset_noise_scale=0.0, hand_start_noise=0.0)
    env.reset(seed=0)
    ix = env.ix
    g = list(env.capsule_names).index("gripper")
    a, b = env.data.site_xpos[ix.capsule_sites[g, 0]], env.data.site_xpos[ix.capsule_sites[g, 1]]
    mid, r_g = 0.5 * (a + b), float(ix.capsule_radii[g])
    env.close()
    p_h = mid + np.array([0.0, r_g + 0.05 + 0.002, 0.0])
    drive = HandDrive(kp=4e4, kd=400.0, f_max=3000.0)
    ee0 = None

    def push(i, s, q0):  # hold the EE in x and z, push along +y with a force growing 0.5 N/step
        nonlocal ee0
        ee0 = s.ee_pos.copy() if ee0 is None else ee0
        # stiff enough across the push that the (frictionless, soft) contact does not let the
        # gripper slide off the sphere before F_c
        hold = s.M @ _ee_pd(s, ee0, kp=400.0, kd=40.0, axes=(0, 2))
        return s.bias + hold + s.J_v.T @ np.array([0.0, 0.5 * i, 0.0])

    infos = _run(("still", {"position": p_h}), 500, push, hand_start=p_h, drive=drive)
    first = next((k for k, i in enumerate(infos) if i["contact_force"] > F_C), None)
    assert first is not None, "the push never exceeded F_c"
    slow = infos[first - 20:first + 1]  # the last 0.2 s of the push, up to the limit
    assert all(i["contact_force"] > 0 for i in slow)  # in contact all along
    assert max(abs(i["approach_velocity_robot"][g]) for i in slow) < 0.1  # creeping: inside v̄
    # the velocity criterion sees nothing until the penetration passes the in-contact bound
    # (δ_max = 0.8 F_c / k: with F = k δ, at 0.8 F_c)
    below = [i["violation_robot"] for i in infos[:first] if 0.0 < i["contact_force"] < 0.8 * F_C]
    assert len(below) > 50 and max(below) == 0.0
    assert infos[first]["cost_robot"] == 1.0 and infos[first]["cost_human"] == 0.0
    assert infos[first]["contact_force_robot"] == infos[first]["contact_force"]
