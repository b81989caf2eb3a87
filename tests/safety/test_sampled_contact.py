"""The sampled-data in-contact rows (safety/sampled_contact.py) against MuJoCo: the torque held
over one 10 ms step ends the step where the row says, and eq. (19) alone does not; the braking
horizon only tightens the row."""
import mujoco
import numpy as np
import pytest

from hrc_gym.robot import RobotModel, names
from hrc_gym.safety import Boundary
from hrc_gym.safety.contact_boundary import RowBoundary, row_boundary, row_v_c
from hrc_gym.safety.geometry import distance_rate, segment_distance
from hrc_gym.safety.sampled_contact import _peak_bound, _reaches_contact, end_state_root
from hrc_gym.safety.tvzcbf import BRAKE_HORIZON, TVZCBFSet
from tests.safety.sim_fd import capsule_frame, context, rigid_arm, site_state
from tests.safety.test_tvzcbf import Q0, R_H, mujoco_inverse_mass

DT = 0.01
LAM = 10.0
BOUNDARY = RowBoundary(Boundary.paper())


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


def _measure(m, d, sa, sb, r_r, p, v):
    (pa, va), (pb, vb) = site_state(m, d, sa), site_state(m, d, sb)
    sd = segment_distance(p, pa, pb, r_r, R_H)
    vel = distance_rate(sd, v, va, vb)
    w = mujoco_inverse_mass(m, d, sa, sb, sd.t, sd.n)
    return vel - BOUNDARY.v_bar(sd.d, 1.0 / w), sd.d, vel


def _setup(capsule, seed, gap, speed):
    """The rigid arm at a random state, its ``capsule`` driven at ``speed`` m/s into a hand that
    stands ``gap`` m from it (a kinematic sphere: no contact force in this model)."""
    m, d = rigid_arm(1e-4)
    rng = np.random.default_rng(seed)
    d.qpos[:6], d.qvel[:6] = Q0 + rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.2, 0.2, 6)
    mujoco.mj_forward(m, d)
    sa, sb = names.capsule_sites(capsule)
    a, b, r_r, axis, perp = capsule_frame(m, d, capsule, rng)
    ja, jb = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, ja, None, m.site(sa).id)
    mujoco.mj_jacSite(m, d, jb, None, m.site(sb).id)
    J = 0.5 * (ja + jb)[:, :6]
    d.qvel[:6] += np.linalg.pinv(J) @ (perp * speed)  # the link's mid point toward the hand
    mujoco.mj_forward(m, d)
    p0 = a + 0.5 * (b - a) + perp * (r_r + R_H + gap)
    return m, d, sa, sb, r_r, p0, np.zeros(3)


def _hold(m, d, tau, p0, v_h, sa, sb, r_r):
    """Hold ``tau`` for one control step; ``(h, d, v)`` at its end and the smallest ``d`` in it."""
    n = int(round(DT / m.opt.timestep))
    d_min = np.inf
    for i in range(n):
        d.ctrl[:6] = tau
        mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        h, dist, vel = _measure(m, d, sa, sb, r_r, p0 + v_h * (i + 1) * m.opt.timestep, v_h)
        d_min = min(d_min, dist)
    return (h, dist, vel), d_min


@pytest.mark.parametrize("capsule", ["upper_arm", "forearm", "wrist_2", "wrist_3", "gripper"])
@pytest.mark.parametrize("gap, speed", [(0.0005, 0.24), (-0.0008, 0.1), (0.0015, 0.3)])
def test_a_torque_on_the_sampled_row_ends_the_step_on_its_bound(robot, capsule, gap, speed):
    seed = names.CAPSULES.index(capsule) + int(round(gap * 1e4)) + 10
    m, d, sa, sb, r_r, p0, v_h = _setup(capsule, seed, gap, speed)
    k = names.CAPSULES.index(capsule)
    ctx = context(robot, d, p0, v_h, np.zeros(3), R_H)
    rows = TVZCBFSet(BOUNDARY, robot.capsule_names, robot.capsule_radii, robot=robot, sample_time=DT).rows(ctx)
    info, K = rows.info, len(robot.capsule_names)
    assert info["sampled"][k] and rows.labels[K + int(np.flatnonzero(np.flatnonzero(info["sampled"]) == k)[0])] == capsule + "@end"
    j = K + int(np.flatnonzero(np.flatnonzero(info["sampled"]) == k)[0])  # the pair's sampled row
    h0 = info["h"][k]
    tau_g = robot.gravity(d.qpos[:6].copy())
    state = (d.qpos.copy(), d.qvel.copy())

    W = robot.tau_max ** 2  # lean on the strong joints: the torque stays inside the actuators' range

    def end(A, a_row):  # hold the torque that makes the row A τ + a_row >= 0 exactly active
        d.qpos[:], d.qvel[:] = state
        mujoco.mj_forward(m, d)
        tau = tau_g - (A @ tau_g + a_row) * W * A / (A @ (W * A))
        assert np.all(np.abs(tau) <= robot.tau_max)
        return _hold(m, d, tau, p0, v_h, sa, sb, r_r)

    (h1, d1, v1), d_min = end(rows.A[j], rows.a[j])
    # the row's own prediction of the step's end (module docstring), at the α it asks for
    inv_m_h, F_lim, kk, m_floor, a_b, eps, delta, dm, v_ret = BOUNDARY.params()
    d0, v0, w, w_dot = info["d"][k], info["v"][k], info["w"][k], info["w_dot"][k]
    v_c1 = row_v_c(w + w_dot * DT, inv_m_h, F_lim, kk, m_floor)[0]
    target = np.exp(-LAM * DT) * h0
    alpha = max(end_state_root(0.0, target, d0, v0, DT, v_c1, a_b, eps, delta, dm, v_ret),
                _peak_bound(d0, v0, BRAKE_HORIZON * DT, dm))
    # exact to first order: measured -2 µm / -0.8 mm/s toward the hand at worst, up to +31 µm /
    # +9.9 mm/s away from it (the robot's own velocity terms brake it further; the larger α of the
    # two-step braking horizon, 12-15 m/s², makes them larger: +19 µm / +4.8 mm/s with one step)
    assert -5e-6 <= d1 - (d0 + v0 * DT + 0.5 * alpha * DT * DT) <= 4e-5
    assert -2e-3 <= v1 - (v0 + alpha * DT) <= 1.2e-2
    assert h1 >= target - 2e-3  # (E)
    assert d_min >= -dm - 1e-6  # (P): the penetration bound inside the step
    if gap > 0:  # entering contact, eq. (19) alone brakes too late: the gap the sampled row closes
        (h1_ct, _, _), _ = end(rows.A[k], rows.a[k])
        assert h1_ct < target - (0.01 if speed < 0.3 else 0.0)  # at 0.24 m/s by more than the monitor's v_tol


def test_eq_19_rows_are_kept_bit_for_bit_and_far_pairs_get_no_sampled_row(robot):
    rng = np.random.default_rng(3)
    m, d = rigid_arm()
    for _ in range(20):
        d.qpos[:6], d.qvel[:6] = Q0 + rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.8, 0.8, 6)
        mujoco.mj_forward(m, d)
        ctx = context(robot, d, np.array([0.3, -0.3, 0.4]) + rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.5, 0.5, 3),
                      rng.uniform(-2, 2, 3), R_H)
        ct = TVZCBFSet(BOUNDARY, robot.capsule_names, robot.capsule_radii, robot=robot, robot_rows=False).rows(ctx)
        sd = TVZCBFSet(BOUNDARY, robot.capsule_names, robot.capsule_radii, robot=robot, sample_time=DT,
                       robot_rows=False).rows(ctx)  # the sampled rows alone (the robot rows come after)
        K = ct.m
        assert np.array_equal(sd.A[:K], ct.A) and np.array_equal(sd.a[:K], ct.a) and sd.labels[:K] == ct.labels
        assert sd.m == K + sd.info["sampled"].sum()
        far = ct.info["d"] + DT * np.minimum(ct.info["v"], 0.0) > 0.05
        assert far.any() and not sd.info["sampled"][far].any()
    paper = RowBoundary(Boundary.paper(), contact_margin=None)  # no penetration bound: never tightened
    ctx = context(robot, d, np.array([0.45, 0.0, 0.3]), np.array([0.0, 0.0, 0.3]), np.zeros(3), R_H)
    rows = TVZCBFSet(paper, robot.capsule_names, robot.capsule_radii, robot=robot, sample_time=DT,
                     robot_rows=False).rows(ctx)
    assert not rows.info["sampled"].any() and rows.m == len(robot.capsule_names)


@pytest.mark.parametrize("seed", range(6))
def test_the_end_state_root_and_the_peak_bound(seed):
    """``h⁺`` is increasing in ``α``; the root meets its target; the peak bound is the smallest
    ``α`` keeping the parabola above ``-δ_max`` on the step (checked on a fine grid)."""
    rng = np.random.default_rng(seed)
    pars = BOUNDARY.params()
    inv_m_h, F_lim, k, m_floor, a_b, eps, delta, dm, v_ret = pars
    w = 1.0 / rng.uniform(5.0, 60.0)
    v_c = row_v_c(w, inv_m_h, F_lim, k, m_floor)[0]
    d0, v0 = rng.uniform(-1.4e-3, 2e-3), rng.uniform(-0.3, 0.05)
    target = rng.uniform(-0.02, 0.05)

    def h_end(alpha):
        dp = d0 + v0 * DT + 0.5 * alpha * DT * DT
        return v0 + alpha * DT - row_boundary(dp, v_c, a_b, eps, delta, dm, v_ret)[0]

    grid = np.linspace(-200.0, 200.0, 4001)
    assert np.all(np.diff([h_end(x) for x in grid]) > 0)
    alpha = end_state_root(-50.0, target, d0, v0, DT, v_c, a_b, eps, delta, dm, v_ret)
    assert h_end(alpha) >= target and h_end(alpha) == pytest.approx(target, abs=1e-9)
    for start in (alpha + 1.0, alpha - 30.0):  # the same root from any start
        assert end_state_root(start, target, d0, v0, DT, v_c, a_b, eps, delta, dm, v_ret) == pytest.approx(alpha, abs=1e-9)
    for T in (DT, BRAKE_HORIZON * DT, 3 * DT):  # the step, the default braking horizon, a longer one
        peak = _peak_bound(d0, v0, T, dm)
        t = np.linspace(0.0, T, 20001)
        lowest = lambda a: np.min(d0 + v0 * t + 0.5 * a * t * t)  # noqa: E731
        assert lowest(peak) >= -dm - 1e-12
        if lowest(peak - 1.0) < -dm:  # tight where it binds
            assert lowest(peak - 1e-3) < -dm + 1e-9


@pytest.mark.parametrize("capsule", ["upper_arm", "forearm", "wrist_3"])
def test_the_braking_horizon_only_tightens_the_row_and_brakes_before_contact(robot, capsule):
    """``brake_horizon=H``: (P) over ``H`` steps. Every pair with a one-step row has one with the
    horizon, with the same ``A`` and a bound at least as high; a link 3 mm from the hand at
    0.24 m/s (contact in ~13 ms: not within this step) gets its row, and must brake, one step
    earlier."""
    k = names.CAPSULES.index(capsule)
    for gap, speed in ((0.0005, 0.24), (-0.0008, 0.1), (0.003, 0.24)):
        m, d, sa, sb, r_r, p0, v_h = _setup(capsule, k + 40, gap, speed)
        ctx = context(robot, d, p0, v_h, np.zeros(3), R_H)
        one, two = (TVZCBFSet(BOUNDARY, robot.capsule_names, robot.capsule_radii, robot=robot, sample_time=DT,
                              brake_horizon=H).rows(ctx) for H in (1, 2))
        K = len(robot.capsule_names)
        assert np.array_equal(one.A[:K], two.A[:K]) and np.array_equal(one.a[:K], two.a[:K])  # eq. (19) as it was
        s1, s2 = one.info["sampled"], two.info["sampled"]
        assert not (s1 & ~s2).any()
        for i in np.flatnonzero(s1):
            r1, r2 = K + int(np.sum(s1[:i])), K + int(np.sum(s2[:i]))
            assert np.array_equal(one.A[r1], two.A[r2]) and two.a[r2] <= one.a[r1] + 1e-12
        if gap == 0.003:
            assert s2[k] and not s1[k]
            r2 = K + int(np.sum(s2[:k]))
            tau_g = robot.gravity(d.qpos[:6].copy())
            assert two.A[r2] @ tau_g + two.a[r2] < 0  # holding gravity alone breaks it: it asks to brake now


@pytest.mark.parametrize("seed", range(4))
def test_reaches_contact_is_the_parabolas_least_value_over_the_horizon(seed):
    rng = np.random.default_rng(50 + seed)
    t = np.linspace(0.0, 2 * DT, 20001)
    for _ in range(200):
        d0, v0, a0 = rng.uniform(-1e-3, 6e-3), rng.uniform(-0.4, 0.2), rng.uniform(-60.0, 60.0)
        assert _reaches_contact(d0, v0, a0, 2 * DT) == bool(np.min(d0 + v0 * t + 0.5 * a0 * t * t) < 0.0)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_a_bad_brake_horizon_is_refused(robot, bad):
    with pytest.raises(ValueError, match="brake_horizon"):
        TVZCBFSet(BOUNDARY, robot.capsule_names, robot.capsule_radii, robot=robot, sample_time=DT, brake_horizon=bad)
