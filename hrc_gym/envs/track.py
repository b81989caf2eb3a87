"""TrackEnv (``hrc_gym/Track-v0``): contactless trajectory tracking beside a human hand."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import TOOL_DOWN, LissajousTrajectory
from hrc_gym.envs.hrc_env import BehaviourSpec, HRCEnv
from hrc_gym.human import Approach
from hrc_gym.safety.body_regions import BodyRegion

# Elbow-up pose with the TCP at (0.45, 0, 0.30) m, tool pointing down (R_d = TOOL_DOWN).
HOME_QPOS = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])
HOME_EE = np.array([0.45, 0.0, 0.30])
HAND_START = np.array([0.75, 0.45, 0.35])


def default_trajectory() -> LissajousTrajectory:
    """Figure-eight in the y-z plane around the home TCP: 0.15 m x 0.06 m, 10 s period."""
    return LissajousTrajectory(
        center=HOME_EE,
        amplitude=np.array([0.0, 0.15, 0.06]),
        frequency=np.array([0.0, 0.1, 0.2]),
        phase=np.zeros(3),
        ramp_time=1.0,
        R=TOOL_DOWN,
        u=0.0,
    )


class TrackEnv(HRCEnv):
    """
    ## Description

    A torque-controlled UR5e (6 DOF, Robotiq-2F-85-sized gripper) tracks a smooth
    end-effector trajectory ``p_d(t)``, ``R_d(t)``, ``u_d(t)`` while a simulated human
    hand moves nearby (Shi & Hu, Fig. 6 setting). The hand is a dynamic sphere
    (radius 0.05 m, mass ``m_h`` of the body region, 5.6 kg by default) pushed by a
    bounded muscle-like drive toward the intended trajectory of its *behaviour*;
    hand-robot collisions are real two-body impacts with the body region's
    stiffness ``k`` (75 000 N/m by default), so a free impact at approach speed ``v``
    peaks near ``v sqrt(m_e k)`` (eq. 7).

    Physics: MuJoCo at ``physics_dt`` (2 ms), control at ``control_dt`` (10 ms, 100 Hz).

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

    ## Rewards

    ``r = -‖p_e - p_d‖`` (m) after the step: the tracking error.

    ## Starting State

    Arm at the home pose (TCP at (0.45, 0, 0.30) m, tool down) plus
    ``U(-reset_noise_scale, reset_noise_scale)`` rad per joint, at rest; hand at
    ``hand_start`` plus ``U(-hand_start_noise, hand_start_noise)`` m per axis.
    Seeded: the same seed gives the same episode.

    ## Episode End

    Terminated only if the simulation diverges (non-finite state; ``info["diverged"]``).
    Truncated by ``TimeLimit`` after 1000 steps (10 s) when made with ``gym.make``.

    ## Info

    Every step: ``time``; arm ``q``, ``qd``; ``ee_pos``, ``ee_vel``, ``ee_rot``; the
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
    With ``safety_filter=`` the filter adds its own fields (``filter_*``, ``barrier_*``,
    ``tau_nominal``, ``tau``; see :class:`hrc_gym.wrappers.SafetyFilter`).

    ## Arguments

    | argument | default | meaning |
    |---|---|---|
    | ``human`` | approach ``wrist_2`` at 0.25 m/s from t = 2 s, stop 3 cm away | behaviour name, ``(name, params)``, dict, :class:`HumanBehaviour` or callable ``f(t) -> (p, v, a)`` |
    | ``trajectory`` | figure-eight around the home TCP | callable ``t -> TaskReference`` |
    | ``body_region`` | ``"hand"`` (paper: F_c 140 N, k 75 000 N/m, m_h 5.6 kg) | name in ``hrc_gym.safety.BODY_REGIONS`` or a ``BodyRegion`` |
    | ``control_dt`` / ``physics_dt`` | 0.01 / 0.002 s | control period / physics step |
    | ``reset_noise_scale`` | 0.01 rad | joint noise at reset |
    | ``hand_start`` / ``hand_start_noise`` | (0.75, 0.45, 0.35) m / 0.02 m | hand start |
    | ``contact_damping_ratio`` | 0.05 | damping ratio of the hand-robot contact (a little tissue damping; free-impact peaks stay within 7% of eq. 7) |
    | ``safety_filter`` (``gym.make`` only) | ``None`` | ``"tvzcbf"``, ``"ssm"`` or ``"none"``: wrap in that filter; ``filter_kwargs`` passes its arguments |
    | ``render_mode`` | None | ``"rgb_array"``, ``"depth_array"`` (headless with ``MUJOCO_GL=egl``) or ``"human"`` |
    | ``width``, ``height``, ``camera_name`` | 640, 480, ``"side"`` | rendering |
    """

    def __init__(
        self,
        *,
        human: BehaviourSpec | None = None,
        trajectory=None,
        body_region: str | BodyRegion = "hand",
        control_dt: float = 0.01,
        physics_dt: float = 0.002,
        reset_noise_scale: float = 0.01,
        hand_start: np.ndarray | None = None,
        hand_start_noise: float = 0.02,
        contact_damping_ratio: float = 0.05,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        camera_name: str = "side",
    ):
        super().__init__(
            trajectory=default_trajectory() if trajectory is None else trajectory,
            human=Approach(link="wrist_2", speed=0.25, start_time=2.0, stop_distance=0.03) if human is None else human,
            home_qpos=HOME_QPOS,
            hand_start=HAND_START if hand_start is None else hand_start,
            body_region=body_region,
            control_dt=control_dt,
            physics_dt=physics_dt,
            reset_noise_scale=reset_noise_scale,
            hand_start_noise=hand_start_noise,
            contact_damping_ratio=contact_damping_ratio,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
