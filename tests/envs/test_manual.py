"""The env docstrings (user manuals) state each number once, and it is the number the code
uses: the manuals are formatted from the scenarios' constants, and the constants are what
the default humans, trajectories and registrations actually use."""
import inspect
import re

import gymnasium as gym
import numpy as np
import pytest

import hrc_gym  # noqa: F401  (registers the ids)
from hrc_gym.control.gripper import GripperLogic
from hrc_gym.envs import manual as manual_module
from hrc_gym.envs.approach import DWELL, MOVE, SWEEP, ApproachEnv, sweep_trajectory
from hrc_gym.envs.handguide import HandGuideEnv
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import vec
from hrc_gym.envs.pickplace import CYCLE, TARGETS_XY, PickPlaceEnv
from hrc_gym.envs.track import TrackEnv
from hrc_gym.human import Approach, Guide, Handover, Reach, Still
from hrc_gym.safety.body_regions import get_region

ENVS = {"hrc_gym/Track-v0": TrackEnv, "hrc_gym/Approach-v0": ApproachEnv,
        "hrc_gym/HandGuide-v0": HandGuideEnv, "hrc_gym/PickPlace-v0": PickPlaceEnv}


def human(cls, seed=0):
    env = cls.__new__(cls)  # scenario_human needs only the class constants
    return env.scenario_human(np.random.default_rng(seed)).behaviours


@pytest.mark.parametrize("env_id", sorted(ENVS))
def test_one_hand_start_default_and_it_is_the_class_constant(env_id):
    doc = ENVS[env_id].__doc__
    rows = [ln for ln in doc.splitlines() if ln.startswith("| ``hand_start``")]
    assert len(rows) == 1 and rows[0].split("|")[2].strip() == f"{vec(ENVS[env_id].HAND_START)} m"
    assert "hand_start``" not in manual_module.COMMON_ARGS.split("hand_start_noise")[0]


@pytest.mark.parametrize("env_id", sorted(ENVS))
def test_documented_episode_length_is_the_registered_one(env_id):
    steps, secs = re.search(r"truncated (?:by ``TimeLimit`` )?after (\d+) steps \((\d+) s\)", ENVS[env_id].__doc__,
                            flags=re.I).groups()
    assert int(steps) == gym.spec(env_id).max_episode_steps
    assert float(secs) == pytest.approx(int(steps) * inspect.signature(HRCEnv).parameters["control_dt"].default)


def test_approach_walk_in_speed_and_timing():
    doc = ApproachEnv.__doc__
    assert re.findall(r"([\d.]+) cm/s", doc) == [f"{100 * ApproachEnv.WALK_IN_SPEED:g}"]  # one walk-in speed
    for seed in range(5):
        still, reach, wait, walk, _ = human(ApproachEnv, seed)
        assert isinstance(walk, Approach) and walk.speed == ApproachEnv.WALK_IN_SPEED and walk.link == "gripper"
        assert ApproachEnv.START_DELAY[0] <= still.duration <= ApproachEnv.START_DELAY[1]
        assert ApproachEnv.REACH_TIME[0] <= reach.duration <= ApproachEnv.REACH_TIME[1]
        assert ApproachEnv.WAIT[0] <= wait.duration <= ApproachEnv.WAIT[1]
        assert np.all(np.abs(reach.target - ApproachEnv.STOP_POINT) <= ApproachEnv.STOP_NOISE)
    assert f"waits {ApproachEnv.WAIT[0]:g}-{ApproachEnv.WAIT[1]:g} s" in doc
    assert f"stop point\n{vec(ApproachEnv.STOP_POINT)} m" in doc
    # the robot's sweep: amplitude, move time, dwell and the peak speed the manual states
    traj = sweep_trajectory()
    t = np.arange(0.0, 8.0, 0.001)
    speed = np.array([np.linalg.norm(traj(ti).v) for ti in t])
    peak = float(re.search(r"peak ([\d.]+) m/s, ", doc).group(1))
    assert speed.max() == pytest.approx(peak, abs=0.005)
    assert f"sweeps {2 * SWEEP:g} m" in doc and f"({MOVE:g} s moves" in doc and f"{DWELL:g} s dwells" in doc


def test_track_human_speeds_and_hand():
    doc = TrackEnv.__doc__
    slow = f"{TrackEnv.SLOW_SPEED[0]:g}-{TrackEnv.SLOW_SPEED[1]:g} m/s"
    rapid = f"{TrackEnv.RAPID_SPEED[0]:g}-{TrackEnv.RAPID_SPEED[1]:g} m/s"
    assert doc.count(slow) == 2 and doc.count(rapid) == 2
    for seed in range(5):
        seq = human(TrackEnv, seed)
        approaches = [b for b in seq if isinstance(b, Approach)]
        assert [a.link for a in approaches] == ["wrist_1", "wrist_3", "gripper"]
        assert TrackEnv.SLOW_SPEED[0] <= approaches[0].speed <= TrackEnv.SLOW_SPEED[1]
        assert all(TrackEnv.RAPID_SPEED[0] <= a.speed <= TrackEnv.RAPID_SPEED[1] for a in approaches[1:])
        assert all(a.stop_distance == TrackEnv.STOP_DISTANCE for a in approaches)
        assert TrackEnv.START_TIME[0] <= approaches[0].start_time <= TrackEnv.START_TIME[1]
        assert {b.duration for b in seq if isinstance(b, Reach)} == {TrackEnv.RETRACT_TIME}
    env = TrackEnv()
    region = get_region("hand")
    assert f"radius {env.contact.r_h:g} m" in doc and f"{region.m_h:g} kg by default" in doc
    assert f"({region.k:,.0f} N/m".replace(",", " ") in doc
    params = inspect.signature(HRCEnv).parameters
    assert f"``physics_dt`` ({1000 * params['physics_dt'].default:g} ms)" in doc
    assert f"``control_dt`` ({1000 * params['control_dt'].default:g} ms" in doc
    env.close()


def test_handguide_gains_goal_and_twist():
    doc = HandGuideEnv.__doc__
    for seed in range(5):
        guide, handover, _ = human(HandGuideEnv, seed)
        assert isinstance(guide, Guide) and isinstance(handover, Handover)
        np.testing.assert_array_equal(guide.K_hp, HandGuideEnv.K_HP * np.eye(3))
        np.testing.assert_array_equal(guide.K_hd, HandGuideEnv.K_HD * np.eye(3))
        assert guide.tol == HandGuideEnv.GUIDE_TOL and guide.settle_time == HandGuideEnv.SETTLE_TIME
        off = guide.goal - np.array([0.45, 0.0, 0.30])
        assert np.all(off >= HandGuideEnv.GOAL_LOW) and np.all(off <= HandGuideEnv.GOAL_HIGH)
        assert handover.torque == HandGuideEnv.TWIST
    assert HandGuideEnv.GOAL_LOW[0] == -HandGuideEnv.GOAL_HIGH[0]  # the manual writes U(±x)
    assert f"< {1000 * HandGuideEnv.GUIDE_TOL:g}`` mm has held for {HandGuideEnv.SETTLE_TIME:g} s" in doc
    assert f"``K_hp = {HandGuideEnv.K_HP:g}`` N/m" in doc and f"({HandGuideEnv.TWIST:g} N m" in doc
    assert f"``ε_T = {GripperLogic().eps_T:g}`` N m" in doc


def test_pickplace_cycle_and_goal_shift():
    doc = PickPlaceEnv.__doc__
    assert f"one per {CYCLE:g} s cycle" in doc
    lo, hi = PickPlaceEnv.GOAL_SHIFT_Y
    assert f"{100 * lo:g}-{100 * hi:g} cm beyond" in doc
    env = PickPlaceEnv.__new__(PickPlaceEnv)
    for seed in range(5):
        env.scenario_human(np.random.default_rng(seed))
        assert lo <= env.p_g[1] - TARGETS_XY[1][1] <= hi
