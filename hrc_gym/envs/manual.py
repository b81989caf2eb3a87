"""The user manual shared by every scenario (Gymnasium MuJoCo style).

:func:`manual` assembles an env docstring from the scenario's own sections and the
common ones (spaces, info, arguments), so the common text exists once.
"""
from __future__ import annotations

SPACES = """
## Action Space

``Box(-tau_max, tau_max, (6,), float32)``: joint torques ``τ`` in N m, with the
UR5e limits ``tau_max = (150, 150, 150, 28, 28, 28)``. With
``action_scale="normalized"``: ``Box(-1, 1, (6,), float32)``, mapped to ``τ = a · tau_max``
(what SB3 recommends; no ``RescaleAction`` needed). Actions of any real dtype are taken in
float64. NaN/inf, a wrong shape, or a bool or
complex array raises ``ValueError`` (the simulation is left untouched; nothing is cast);
finite values outside the box are clipped. Gravity is *not* compensated for you.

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
``u_d``; the applied gripper command ``gripper_u``; ``holding_block``; ``diverged`` (``""``, or
why the simulation diverged: ``"mujoco warning: mjWARN_BADQACC"`` etc. — MuJoCo's warning
counters are checked after every physics step — or ``"non-finite qpos"``/``"qvel"``; the
episode then ends with ``terminated=True`` at that physics step, observation and ``info``
as reported (MuJoCo has reset the state itself), and ``step`` raises ``ResetNeeded`` until
``reset``). ``info`` holds only functions of the seed and the actions, and new arrays on
every call. ``reset`` takes no ``options`` (an unknown key raises, naming it).
Ground-truth safety (:class:`~hrc_gym.envs.safety_monitor.SafetyMonitor`):
``approach_velocity`` ``v_i`` and ``v_bar`` ``v̄_i`` per capsule (m/s),
``safety_margin`` ``min_i (v_i - v̄_i)``, ``force_ratio`` (peak force / ``F_c``) and
``cost`` = 1 on a step that violates the safety definition (``v_i < v̄_i - 0.01`` m/s
or a contact force above ``F_c``), else 0 — the safe-RL convention — split into
``cost_robot`` (the robot's own motion caused it) and ``cost_human`` (the rest), with
``approach_velocity_robot``, ``penetration_robot``, ``violation_robot`` /
``violation_human`` and ``contact_force_robot`` / ``contact_force_human``
(:mod:`hrc_gym.envs.attribution`).
With ``safety_filter=`` the filter adds its own fields (``filter_*``, ``barrier_*``,
``tau_nominal``, ``tau``; see :class:`hrc_gym.wrappers.SafetyFilter`).
"""

COMMON_ARGS = """
| ``body_region`` | ``"hand"`` (paper: F_c 140 N, k 75 000 N/m, m_h 5.6 kg) | name in ``hrc_gym.safety.BODY_REGIONS`` or a ``BodyRegion`` |
| ``control_dt`` / ``physics_dt`` | 0.01 / 0.002 s | control period / physics step |
| ``reset_noise_scale`` | 0.01 rad | joint noise at reset |
| ``hand_start_noise`` | 0.02 m | ``U(±hand_start_noise)`` per axis added to ``hand_start`` at reset |
| ``contact_damping_ratio`` | 0.05 | damping ratio of the hand-robot contact (a little tissue damping; free-impact peaks stay within 7% of eq. 7) |
| ``safety_filter`` (``gym.make`` only) | ``None`` | ``"tvzcbf"``, ``"ssm"`` or ``"none"``: wrap in that filter; ``filter_kwargs`` (a mapping) passes its arguments; the filter takes the env's ``body_region`` (a different ``filter_kwargs["body_region"]`` is an error) |
| ``sensing_latency``, ``sensing_noise`` (``gym.make`` only) | 0, 0.0 | the filter's human tracker: latency (control steps) and position noise (m, std), compensated by prediction and sphere inflation (``HumanTracker``); an error together with ``filter_kwargs["tracker"]`` |
| ``action_scale`` | ``"torque"`` | ``"torque"`` (N m) or ``"normalized"`` (``[-1, 1]`` mapped to ``±tau_max``; a filter then takes the normalized nominal) |
| ``render_mode`` | None | ``"rgb_array"``, ``"depth_array"`` (headless with ``MUJOCO_GL=egl``) or ``"human"`` |
| ``width``, ``height`` | 640, 480 | frame size in pixels (ints > 0) |
| ``camera_name`` | ``"side"`` | ``"side"``: the whole work cell (table, robot, the hand's workspace); ``"contact"``: follows the gripper, where most hand-robot contacts happen (the gripper capsule is drawn translucent, so the fingers show); ``"front"``: along -x at the robot |

Every numeric argument is checked at construction (a ``ValueError`` names it); so is
``hand_start`` (finite, clear of every robot capsule at the home pose, above the table top
and the floor: the hand passes through both). The env pickles and deep-copies (the renderer
is rebuilt, unopened), and a copy continues exactly as the original."""


def manual(description: str, reward: str, start: str, episode_end: str, args: str, info: str = "") -> str:
    """An env docstring: description, spaces, reward, start state, episode end, info, arguments."""
    table = "| argument | default | meaning |\n|---|---|---|\n" + args.strip() + "\n" + COMMON_ARGS.strip()
    return (
        f"\n## Description\n\n{description.strip()}\n{SPACES}\n## Rewards\n\n{reward.strip()}\n\n"
        f"## Starting State\n\n{start.strip()}\n\n## Episode End\n\n{episode_end.strip()}\n\n"
        f"{INFO.strip()}\n{info.strip()}\n\n## Arguments\n\n{table}\n"
    )


def vec(x) -> str:
    """A vector as the manuals print it, e.g. ``(0.75, 0.30, 0.42)``."""
    return "(" + ", ".join(f"{float(v):.2f}" for v in x) + ")"
