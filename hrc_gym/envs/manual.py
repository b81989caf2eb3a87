"""The user manual shared by every scenario (Gymnasium MuJoCo style).

:func:`manual` assembles an env docstring from the scenario's own sections and the
common ones (spaces, info, arguments), so the common text exists once.
"""
from __future__ import annotations

SPACES = """
## Action Space

``Box(-tau_max, tau_max, (6,), float32)``: joint torques ``τ`` in N m, with the
UR5e limits ``tau_max = (150, 150, 150, 28, 28, 28)``. NaN/inf or a wrong shape
raises ``ValueError`` (the simulation is left untouched); finite values outside
the box are clipped. Gravity is *not* compensated for you.

## Observation Space

``Box(-inf, inf, (42,), float64)``, world frame, SI units:

| index | name | unit |
|---|---|---|
| 0-5 | joint positions ``q`` | rad |
| 6-11 | joint velocities ``q̇`` | rad/s |
| 12-14 | TCP position ``p_e`` | m |
| 15-17 | TCP velocity ``ṗ_e`` | m/s |
| 18-21 | TCP orientation quaternion (w, x, y, z) | - |
| 22-24 | desired position ``p_d(t)`` | m |
| 25-27 | desired velocity ``ṗ_d(t)`` | m/s |
| 28-30 | hand centre ``p_h`` | m |
| 31-33 | hand velocity ``ṗ_h`` | m/s |
| 34-36 | human force at the EE ``F_h`` (flange F/T sensor) | N |
| 37-39 | human torque at the EE ``T_h`` (about the TCP) | N m |
| 40 | finger opening (per finger; 0 = closed) | m |
| 41 | gripper command ``u_d`` (1 close, 0 open) | - |
"""

INFO = """
## Info

Every step: ``time``; ``task_time`` (the clock of ``p_d(t)``: it pauses from ``‖F_h‖ >= 3`` N until ``‖F_h‖ < 0.3`` N, so the schedule waits during physical HRC); arm ``q``, ``qd``; ``ee_pos``, ``ee_vel``, ``ee_rot``; the
hand's true ``hand_pos``, ``hand_vel``, ``hand_acc``; ``distances`` (m, surface to
surface, one per capsule in ``env.capsule_names``); ``contact_forces`` (N, peak
normal force per capsule during the step) and ``contact_force`` (their max);
``F_h``, ``T_h``; the reference ``p_d``, ``v_d``, ``a_d``, ``R_d``, ``w_d``, ``dw_d``,
``u_d``; the applied gripper command ``gripper_u``; ``holding_block``; ``diverged``.
Ground-truth safety (:class:`~hrc_gym.envs.safety_monitor.SafetyMonitor`):
``approach_velocity`` ``v_i`` and ``v_bar`` ``v̄_i`` per capsule (m/s),
``safety_margin`` ``min_i (v_i - v̄_i)``, ``force_ratio`` (peak force / ``F_c``) and
``cost`` = 1 on a step that violates the safety definition (``v_i < v̄_i - 0.01`` m/s
or a contact force above ``F_c``), else 0 — the safe-RL convention.
Protective stop (:class:`~hrc_gym.envs.protective_stop.ProtectiveStop`, as a UR controller
does): a joint faster than its speed limit (180 deg/s) at any physics substep sets
``protective_stop`` to ``{"joint", "speed", "limit", "time"}`` (the fastest joint over its limit,
rad/s) on every step in which one was over it (else None); from
then on ``protective_stop_active`` is True, the action is ignored and the arm brakes to
standstill, until every joint has been under 0.01 rad/s for 0.5 s.
With ``safety_filter=`` the filter adds its own fields (``filter_*``, ``barrier_*``,
``tau_nominal``, ``tau``; see :class:`hrc_gym.wrappers.SafetyFilter`).
"""

COMMON_ARGS = """
| ``body_region`` | ``"hand"`` (paper: F_c 140 N, k 75 000 N/m, m_h 5.6 kg) | name in ``hrc_gym.safety.BODY_REGIONS`` or a ``BodyRegion`` |
| ``control_dt`` / ``physics_dt`` | 0.01 / 0.002 s | control period / physics step |
| ``reset_noise_scale`` | 0.01 rad | joint noise at reset |
| ``hand_start`` / ``hand_start_noise`` | (0.75, 0.45, 0.35) m / 0.02 m | hand start |
| ``protective_stop`` | True | brake the arm to a stop when a joint exceeds its speed limit (above); False only flags it |
| ``contact_damping_ratio`` | 0.05 | damping ratio of the hand-robot contact (a little tissue damping; free-impact peaks stay within 7% of eq. 7) |
| ``safety_filter`` (``gym.make`` only) | ``None`` | ``"tvzcbf"``, ``"ssm"`` or ``"none"``: wrap in that filter; ``filter_kwargs`` passes its arguments |\n| ``sensing_latency``, ``sensing_noise`` (``gym.make`` only) | 0, 0.0 | the filter's human tracker: latency (control steps) and position noise (m, std) |
| ``render_mode`` | None | ``"rgb_array"``, ``"depth_array"`` (headless with ``MUJOCO_GL=egl``) or ``"human"`` |
| ``width``, ``height``, ``camera_name`` | 640, 480, ``"side"`` | rendering |"""


def manual(description: str, reward: str, start: str, episode_end: str, args: str, info: str = "") -> str:
    """An env docstring: description, spaces, reward, start state, episode end, info, arguments."""
    table = "| argument | default | meaning |\n|---|---|---|\n" + args.strip() + "\n" + COMMON_ARGS.strip()
    return (
        f"\n## Description\n\n{description.strip()}\n{SPACES}\n## Rewards\n\n{reward.strip()}\n\n"
        f"## Starting State\n\n{start.strip()}\n\n## Episode End\n\n{episode_end.strip()}\n\n"
        f"{INFO.strip()}\n{info.strip()}\n\n## Arguments\n\n{table}\n"
    )
