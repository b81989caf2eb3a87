"""The env's per-step outputs: the observation and the ``info`` dict at each ``info_level``.

``info_level="full"`` (default): every field of the manual's "Info" section. ``"lean"``: only
what vectorised training, the metrics' per-step cost and the consumers in this package read
per step — the safety filter wrappers (:class:`hrc_gym.wrappers.SafetyFilter`, its
:class:`~hrc_gym.wrappers.HumanTracker`) and :class:`hrc_gym.control.UnifiedTaskController`
(``ctrl(info)``) — listed in :data:`LEAN_KEYS`. The filter wrapper adds its own fields
(``filter_status``, ...) at either level. The ground-truth monitor runs at both levels (the
cost is the same); lean drops the per-capsule arrays, the attribution details and the
scenario's task fields, so less crosses a vector env's pipe every step.
"""
from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

INFO_LEVELS = ("full", "lean")

# What the metrics' cost needs, plus what the filter wrappers and UnifiedTaskController read.
LEAN_KEYS = (
    "cost", "cost_robot", "cost_human", "contact_force", "diverged", "time",
    "q", "qd", "q_fingers", "qd_fingers", "payload", "ee_pos", "ee_vel", "hand_pos", "hand_vel", "hand_acc",
    "hand_holding", "F_h", "T_h", "p_d", "v_d", "a_d", "R_d", "w_d", "dw_d", "u_d", "protective_stop_active",
)


def observation(env, ref, ee_vel: np.ndarray) -> np.ndarray:
    """The 42-dim observation of :data:`hrc_gym.envs.hrc_env.OBS_LAYOUT` (non-finite entries 0)."""
    d, ix, meas = env.data, env.ix, env._meas
    obs = np.empty(42)
    obs[0:6] = d.qpos[ix.arm_qpos_s]
    obs[6:12] = d.qvel[ix.arm_qvel_s]
    obs[12:15] = d.site_xpos[ix.ee_site]
    obs[15:18] = ee_vel
    mujoco.mju_mat2Quat(obs[18:22], d.site_xmat[ix.ee_site])
    obs[22:25] = ref.p
    obs[25:28] = ref.v
    obs[28:31] = d.qpos[ix.hand_qpos_s]
    obs[31:34] = d.qvel[ix.hand_qvel_s]
    obs[34:37] = meas["F_h"]
    obs[37:40] = meas["T_h"]
    obs[40] = float(np.mean(d.qpos[ix.finger_qpos_s]))
    obs[41] = ref.u
    if not np.isfinite(obs).all():
        obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
    return obs


def step_info(env, ref, diverged: str, ee_vel: np.ndarray, level: str) -> dict[str, Any]:
    """``info`` at ``level`` (module docstring); new arrays on every call."""
    d, ix, meas = env.data, env.ix, env._meas
    forces = meas["contact_forces"]
    safety = env.monitor.evaluate(env.model, d, ix, env.contact.r_h, forces)
    info = {
        "time": env.t,
        "q": d.qpos[ix.arm_qpos_s].copy(),
        "qd": d.qvel[ix.arm_qvel_s].copy(),
        "q_fingers": d.qpos[ix.finger_qpos_s].copy(),
        "qd_fingers": d.qvel[ix.finger_qvel_s].copy(),
        "ee_pos": d.site_xpos[ix.ee_site].copy(),
        "ee_vel": ee_vel.copy(),
        "hand_pos": d.qpos[ix.hand_qpos_s].copy(),
        "hand_vel": d.qvel[ix.hand_qvel_s].copy(),
        "hand_acc": d.qacc[ix.hand_qvel_s].copy(),
        "hand_holding": bool(env._cmd.holding),
        "contact_force": float(forces.max()),
        "F_h": meas["F_h"].copy(),
        "T_h": meas["T_h"].copy(),
        "p_d": ref.p.copy(),
        "v_d": ref.v.copy(),
        "a_d": ref.a.copy(),
        "R_d": ref.R.copy(),
        "w_d": ref.w.copy(),
        "dw_d": ref.dw.copy(),
        "u_d": float(ref.u),
        "payload": env.grasp.payload,
        "diverged": diverged,  # "" or the reason the simulation diverged
        "protective_stop_active": env.protective_stop.active,
    }
    if level == "lean":
        for key in ("cost", "cost_robot", "cost_human"):
            info[key] = safety[key]
        return info
    # full: today's dict, in its documented order
    return {
        **safety,
        **env.scenario_info(),
        "time": info["time"],
        "task_time": env.task_time,
        "q": info["q"],
        "qd": info["qd"],
        "q_fingers": info["q_fingers"],
        "qd_fingers": info["qd_fingers"],
        "ee_pos": info["ee_pos"],
        "ee_vel": info["ee_vel"],
        "ee_rot": d.site_xmat[ix.ee_site].reshape(3, 3).copy(),
        "hand_pos": info["hand_pos"],
        "hand_vel": info["hand_vel"],
        "hand_acc": info["hand_acc"],
        "hand_target": env._cmd.p.copy(),
        "hand_holding": info["hand_holding"],
        "contact_forces": forces.copy(),
        "contact_force": info["contact_force"],
        "F_h": info["F_h"],
        "T_h": info["T_h"],
        "p_d": info["p_d"],
        "v_d": info["v_d"],
        "a_d": info["a_d"],
        "R_d": info["R_d"],
        "w_d": info["w_d"],
        "dw_d": info["dw_d"],
        "u_d": info["u_d"],
        "gripper_u": float(meas["u"]),
        "holding_block": env.grasp.holding,
        "block_in_hand": env.grasp.in_hand is not None,
        "payload": info["payload"],
        "diverged": diverged,
        "protective_stop": env._stop_event or {},  # {} (not None): vector envs stack it as a dict
        "protective_stop_active": info["protective_stop_active"],
    }
