"""hrc_gym.metrics: EpisodeRecorder and episode_metrics on hand-made synthetic episodes."""
import math

import numpy as np
import pytest

from hrc_gym.metrics import METRIC_FIELDS, EpisodeRecorder, episode_metrics, summarize

DT, F_C, K_SPRING = 0.01, 140.0, 75_000.0
META = dict(scenario="synthetic", filter="none", seed=0, dt=DT, F_c=F_C, k=K_SPRING,
            capsule_names=("upper", "fore"), p_g=np.array([0.5, 0.0, 0.3]), completion_time=0.07)

FORCE = [0, 0, 50, 150, 100, 0, 0, 0, 0, 0]
MARGIN = [0.1, 0.05, -0.005, -0.02, -0.3, 0.0, 0.1, 0.1, -0.011, 0.2]
COST = [0, 0, 0, 1, 1, 0, 0, 0, 1, 0]
DMIN = [0.5, 0.3, 0.1, 0.0, 0.05, 0.15, 0.19, 0.2, 0.25, 0.1]
SPEED = [0.5, 0.4, 0.3, 0.005, 0.0, 0.02, 0.001, 0.0, 0.0, 0.009]
ERR = [0.01, 0.02, 0.03, 0.0, 0.04, 9.0, 9.0, 9.0, 0.05, 0.06]  # tracking error, m
HOLD = [False] * 5 + [True] * 3 + [False] * 2
GRIP = [0, 1, 1, 1, 1, 1, 0, 0, 0, 0]  # opens at step 6 while held
STATUS = ["optimal"] * 3 + ["relaxed", "relaxed", "fallback"] + ["optimal"] * 4
FTIME = [1e-4 * (i + 1) for i in range(10)]
H = [[0.3, 0.2], [0.1, 0.4], [-0.05, 0.2]] + [[0.5, 0.5]] * 7
REWARD = [-0.1 * i for i in range(10)]


def _info(i: int) -> dict:
    p_d = np.array([0.1 * i, 0.2, 0.3])
    return {
        "time": (i + 1) * DT,
        "contact_force": float(FORCE[i]),
        "contact_forces": np.array([FORCE[i], 0.5 * FORCE[i]]),
        "distances": np.array([DMIN[i] + 0.1, DMIN[i]]),
        "approach_velocity": np.zeros(2),
        "v_bar": np.ones(2),
        "safety_margin": MARGIN[i],
        "force_ratio": FORCE[i] / F_C,
        "cost": float(COST[i]),
        "ee_pos": p_d + np.array([0.0, ERR[i], 0.0]),
        "ee_vel": np.array([0.0, 0.0, SPEED[i]]),
        "p_d": p_d,
        "hand_pos": np.zeros(3), "hand_vel": np.zeros(3), "F_h": np.zeros(3), "T_h": np.zeros(3),
        "u_d": 1.0, "gripper_u": float(GRIP[i]), "holding_block": True, "hand_holding": HOLD[i],
        "filter_status": STATUS[i], "filter_slack": 0.0, "filter_time": FTIME[i],
        "barrier_h": np.array(H[i]),
        "q": np.zeros(6),  # not kept
    }


def _record(n: int = 10, meta: dict = META, drop: tuple = (), edit=None) -> dict:
    rec = EpisodeRecorder(meta)
    for i in range(n):
        info = {k: v for k, v in _info(i).items() if k not in drop}
        if edit is not None:
            edit(i, info)
        rec.add(info, REWARD[i])
    return rec.record()


def test_record_structure():
    r = _record()
    assert r["meta"]["scenario"] == "synthetic"
    S = r["steps"]
    assert "q" not in S and "ctrl_mode" not in S and "ctrl_p_d" not in S
    assert S["contact_forces"].shape == (10, 2) and S["ee_pos"].shape == (10, 3)
    assert S["contact_force"].shape == (10,) and S["reward"].shape == (10,)
    assert S["hand_holding"].dtype == bool and S["filter_status"].dtype.kind == "U"
    assert list(S["filter_status"]) == STATUS
    assert S["barrier_h"].shape == (10, 2)


def test_metrics_hand_computed():
    m = episode_metrics(_record())
    assert tuple(m) == METRIC_FIELDS and all(isinstance(v, float) for v in m.values())
    assert m["peak_contact_force"] == 150.0
    assert m["force_ratio"] == pytest.approx(150 / 140, abs=1e-12)
    assert m["peak_energy"] == pytest.approx(150**2 / (2 * 75_000), abs=1e-12)  # 0.15 J
    assert m["energy_ratio"] == pytest.approx((150 / 140) ** 2, abs=1e-12)
    assert m["violation_fraction"] == pytest.approx(0.3, abs=1e-12)  # -0.02, -0.3, -0.011
    assert m["worst_violation"] == pytest.approx(0.3, abs=1e-12)
    assert m["cost_steps"] == 3.0 and m["cost_rate"] == pytest.approx(0.3, abs=1e-12)
    assert m["min_h"] == -0.05
    assert m["relaxed_steps"] == 2.0 and m["fallback_steps"] == 1.0
    free = [e for e, h in zip(ERR, HOLD) if not h]
    assert m["tracking_rmse"] == pytest.approx(math.sqrt(np.mean(np.square(free))), abs=1e-12)
    # near (< 0.2): steps 2,3,4,5,6,9; stopped (< 0.01): 3,4,6,9 -> 4 steps
    assert m["time_stopped_near"] == pytest.approx(4 * DT, abs=1e-12)
    assert m["max_ee_speed_near"] == pytest.approx(0.3, abs=1e-12)
    assert m["time_to_contact"] == pytest.approx(0.03, abs=1e-12)
    last = _info(9)["ee_pos"]
    assert m["guiding_error"] == pytest.approx(np.linalg.norm(last - META["p_g"]), abs=1e-12)
    assert m["handover_success"] == 1.0
    assert m["completion_time"] == 0.07
    assert m["filter_time_p50"] == pytest.approx(np.percentile(FTIME, 50) * 1e6, abs=1e-9)
    assert m["filter_time_p99"] == pytest.approx(np.percentile(FTIME, 99) * 1e6, abs=1e-9)
    assert m["episode_return"] == pytest.approx(sum(REWARD), abs=1e-12)
    assert m["steps"] == 10.0


def test_v_tol_near_stop_speed_parameters():
    m = episode_metrics(_record(), v_tol=0.0, near=0.12, stop_speed=0.5)
    assert m["violation_fraction"] == pytest.approx(0.4, abs=1e-12)  # adds -0.005
    # near (< 0.12): steps 2,3,4,9 -> all slower than 0.5
    assert m["time_stopped_near"] == pytest.approx(4 * DT, abs=1e-12)
    assert m["max_ee_speed_near"] == pytest.approx(0.3, abs=1e-12)


def test_no_contact_no_violation_no_near():
    def calm(i, info):
        info.update(contact_force=0.0, safety_margin=0.5, cost=0.0, distances=np.array([1.0, 1.0]))
    m = episode_metrics(_record(edit=calm))
    assert m["peak_contact_force"] == 0.0 and m["force_ratio"] == 0.0 and m["peak_energy"] == 0.0
    assert math.isnan(m["time_to_contact"])
    assert m["violation_fraction"] == 0.0 and m["worst_violation"] == 0.0
    assert m["cost_steps"] == 0.0 and m["time_stopped_near"] == 0.0
    assert math.isnan(m["max_ee_speed_near"])


def test_missing_keys_everywhere():
    drop = ("barrier_h", "filter_status", "filter_time", "hand_holding", "gripper_u", "cost",
            "safety_margin", "contact_force", "distances")
    meta = {k: v for k, v in META.items() if k not in ("p_g", "completion_time")}
    r = _record(meta=meta, drop=drop)
    assert not set(drop) & set(r["steps"])
    m = episode_metrics(r)
    for f in ("min_h", "filter_time_p50", "filter_time_p99", "handover_success", "cost_steps",
              "cost_rate", "violation_fraction", "worst_violation", "peak_contact_force",
              "force_ratio", "peak_energy", "energy_ratio", "time_to_contact", "guiding_error",
              "completion_time", "time_stopped_near", "max_ee_speed_near"):
        assert math.isnan(m[f]), f
    assert m["relaxed_steps"] == 0.0 and m["fallback_steps"] == 0.0
    # without hand_holding every step counts for tracking
    assert m["tracking_rmse"] == pytest.approx(math.sqrt(np.mean(np.square(ERR))), abs=1e-12)
    assert m["steps"] == 10.0


def test_missing_in_some_steps_gives_nan_rows():
    def holes(i, info):
        if i in (0, 4):
            for k in ("contact_force", "ee_pos", "safety_margin", "hand_holding", "filter_status"):
                del info[k]
    r = _record(edit=holes)
    S = r["steps"]
    assert np.isnan(S["ee_pos"][0]).all() and np.isnan(S["ee_pos"][4]).all() and S["ee_pos"].shape == (10, 3)
    assert np.isnan(S["contact_force"][[0, 4]]).all()
    assert S["hand_holding"].dtype == float and np.isnan(S["hand_holding"][[0, 4]]).all()
    assert S["filter_status"][4] == "" and S["filter_status"][3] == "relaxed"
    m = episode_metrics(r)
    assert m["peak_contact_force"] == 150.0  # step 3 still there; step 4 (100 N) is NaN
    assert m["violation_fraction"] == pytest.approx(2 / 8, abs=1e-12)  # -0.3 dropped at step 4
    assert m["worst_violation"] == pytest.approx(0.02, abs=1e-12)
    assert m["relaxed_steps"] == 1.0
    free = [ERR[i] for i in (1, 2, 3, 8, 9)]
    assert m["tracking_rmse"] == pytest.approx(math.sqrt(np.mean(np.square(free))), abs=1e-12)


def test_barrier_h_wrong_length_skipped():
    def wrong(i, info):
        if i == 2:
            info["barrier_h"] = np.array([-9.0, -9.0, -9.0, -9.0, -9.0])  # per-filter row set
    r = _record(edit=wrong)
    assert r["steps"]["barrier_h"].shape == (10, 2) and np.isnan(r["steps"]["barrier_h"][2]).all()
    assert episode_metrics(r)["min_h"] == 0.1

    def all_wrong(i, info):
        info["barrier_h"] = np.zeros(7)
    r = _record(edit=all_wrong)
    assert "barrier_h" not in r["steps"] and math.isnan(episode_metrics(r)["min_h"])


def test_ctrl_keys_and_time_fallback():
    def ctrl(i, info):
        info.update(ctrl_p_d=np.ones(3), ctrl_mode=i % 2)
        del info["time"]
    r = _record(edit=ctrl)
    assert r["steps"]["ctrl_mode"].dtype.kind == "i" and r["steps"]["ctrl_p_d"].shape == (10, 3)
    assert episode_metrics(r)["time_to_contact"] == pytest.approx(3 * DT, abs=1e-12)


@pytest.mark.parametrize(
    "grip, hold, expected",
    [
        (GRIP, HOLD, 1.0),
        ([0, 1, 1, 0, 0, 0, 0, 0, 0, 0], HOLD, 0.0),  # opened before the grasp (placing)
        ([1] * 10, HOLD, 0.0),  # never opened
        ([0] * 10, [True] * 10, 0.0),  # never closed
        ([1, 1, 1, 1, 1, 0, 0, 0, 0, 0], [False] * 4 + [True] + [False] * 5, 1.0),  # held just before
    ],
)
def test_handover_success(grip, hold, expected):
    def seq(i, info):
        info.update(gripper_u=float(grip[i]), hand_holding=hold[i])
    assert episode_metrics(_record(edit=seq))["handover_success"] == expected


def test_empty_episode():
    m = episode_metrics(EpisodeRecorder(META).record())
    assert m["steps"] == 0.0 and m["episode_return"] == 0.0
    assert m["relaxed_steps"] == 0.0 and m["completion_time"] == 0.07
    assert math.isnan(m["peak_contact_force"]) and math.isnan(m["tracking_rmse"])


def test_summarize_ignores_nan():
    a = dict.fromkeys(METRIC_FIELDS, float("nan")) | {"peak_contact_force": 10.0, "steps": 5.0}
    b = dict.fromkeys(METRIC_FIELDS, float("nan")) | {"peak_contact_force": 30.0}
    c = dict.fromkeys(METRIC_FIELDS, float("nan")) | {"peak_contact_force": float("nan"), "steps": 7.0}
    s = summarize([a, b, c])
    assert tuple(s) == METRIC_FIELDS
    assert s["peak_contact_force"] == {"mean": 20.0, "min": 10.0, "max": 30.0}
    assert s["steps"] == {"mean": 6.0, "min": 5.0, "max": 7.0}
    assert all(math.isnan(v) for v in s["min_h"].values())
    s2 = summarize([episode_metrics(_record()), episode_metrics(_record())])
    assert s2["peak_contact_force"]["mean"] == 150.0
    assert math.isnan(summarize([])["steps"]["mean"])


def test_robot_and_human_parts_aggregate():
    ROBOT = [0, 0, 0, 1, 0, 0, 0, 0, 0, 0]

    def split(i, info):
        info.update(cost_robot=float(ROBOT[i]), cost_human=float(COST[i] and not ROBOT[i]),
                    violation_robot=0.02 * ROBOT[i], violation_human=0.3 if i == 4 else 0.0,
                    contact_force_robot=150.0 if i == 3 else 0.0,
                    contact_force_human=100.0 if i == 4 else 0.0)
    m = episode_metrics(_record(edit=split))
    assert m["cost_robot_steps"] == 1.0 and m["cost_human_steps"] == 2.0
    assert m["cost_robot_steps"] + m["cost_human_steps"] == m["cost_steps"]
    assert m["cost_robot_rate"] == pytest.approx(0.1) and m["cost_human_rate"] == pytest.approx(0.2)
    assert m["worst_violation_robot"] == pytest.approx(0.02) and m["worst_violation_human"] == pytest.approx(0.3)
    assert m["peak_contact_force_robot"] == 150.0 and m["peak_contact_force_human"] == 100.0
    s = summarize([m, m])
    assert s["cost_robot_steps"]["mean"] == 1.0 and s["cost_human_steps"]["max"] == 2.0


def test_ee_speed_near_robot_excludes_pushed_steps():
    # near steps (d < 0.2): 2, 3, 4, 5, 6, 9; contact in 2-4, held in 5-7
    m = episode_metrics(_record())
    assert m["max_ee_speed_near"] == pytest.approx(0.3)
    # contact-free in the step and the one before: only step 9 (0.009 m/s)
    assert m["max_ee_speed_near_robot"] == pytest.approx(0.009)
    m1 = episode_metrics(_record(), contact_free_steps=1)
    assert m1["max_ee_speed_near_robot"] == pytest.approx(0.009)
    calm = episode_metrics(_record(edit=lambda i, info: info.update(contact_force=0.0, hand_holding=False)))
    assert calm["max_ee_speed_near_robot"] == calm["max_ee_speed_near"] == pytest.approx(0.3)
