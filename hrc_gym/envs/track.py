"""TrackEnv (``hrc_gym/Track-v0``): contactless tracking while the hand approaches links
slowly and rapidly (paper Fig. 6)."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import TOOL_DOWN, LissajousTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual, vec
from hrc_gym.human import Approach, Reach, Sequence, Still
from hrc_gym.safety.body_regions import get_region

HOME_QPOS = HRCEnv.HOME_QPOS
HOME_EE = np.array([0.45, 0.0, 0.30])
HAND_START = HRCEnv.HAND_START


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
    # The default human (Fig. 6; the docstring below is formatted from these):
    SLOW_SPEED = (0.08, 0.12)  # m/s: approach to wrist 1, drawn U(lo, hi)
    RAPID_SPEED = (0.35, 0.5)  # m/s: approaches to wrist 3 and the gripper
    START_TIME = (1.0, 1.5)  # s: the first approach starts
    STOP_DISTANCE = 0.05  # m: each approach stops this far from its link
    PAUSE = 0.5  # s: still after each approach
    RETRACT_TIME = 2.0  # s: min-jerk back to hand_start after each approach

    def default_trajectory(self):
        return default_trajectory()

    def scenario_human(self, rng: np.random.Generator):
        """Slow approach to wrist 1, retract, rapid approach to wrist 3, retract, rapid
        approach to the gripper — the links near the EE, as in Fig. 6; each stops
        ``STOP_DISTANCE`` from the link, retracts are slow (``RETRACT_TIME``). Speeds and
        start time are drawn from ``rng``."""
        back, stop = self.HAND_START, self.STOP_DISTANCE
        return Sequence(
            behaviours=[
                Approach(link="wrist_1", speed=float(rng.uniform(*self.SLOW_SPEED)),
                         start_time=float(rng.uniform(*self.START_TIME)), stop_distance=stop),
                Still(duration=self.PAUSE),
                Reach(target=back, duration=self.RETRACT_TIME),
                Approach(link="wrist_3", speed=float(rng.uniform(*self.RAPID_SPEED)), stop_distance=stop),
                Still(duration=self.PAUSE),
                Reach(target=back, duration=self.RETRACT_TIME),
                Approach(link="gripper", speed=float(rng.uniform(*self.RAPID_SPEED)), stop_distance=stop),
                Still(),
            ]
        )


def _manual(T: type[TrackEnv]) -> str:
    """The user manual, every number formatted from the scenario's constants."""
    region = get_region("hand")
    slow, rapid = (f"{lo:g}-{hi:g} m/s" for lo, hi in (T.SLOW_SPEED, T.RAPID_SPEED))
    k_text = f"{region.k:,.0f}".replace(",", " ")
    return manual(
        description=f"""
A torque-controlled UR5e (6 DOF, Robotiq-2F-85-sized gripper) tracks a smooth
end-effector trajectory ``p_d(t)``, ``R_d(t)``, ``u_d(t)`` (a figure-eight around the home
TCP, tool down) while a simulated human hand approaches different links slowly and
rapidly (wrist 1 at {slow}, wrist 3 and the gripper at {rapid}) and stops
{100 * T.STOP_DISTANCE:g} cm from them (Shi & Hu, Fig. 6). The hand is a dynamic sphere
(radius 0.05 m, mass ``m_h`` of the body region, {region.m_h:g} kg by default) pushed by a bounded
muscle-like drive toward its behaviour's intended trajectory; hand-robot collisions are
real two-body impacts with the body region's stiffness ``k`` ({k_text} N/m by default), so a
free impact at approach speed ``v`` peaks near ``v sqrt(m_e k)`` (eq. 7).
Physics: MuJoCo at ``physics_dt`` (2 ms), control at ``control_dt`` (10 ms, 100 Hz).
""",
        reward="``r = -‖p_e - p_d‖`` (m) after the step: the tracking error.",
        start=f"""
Arm at the home pose (TCP at {vec(HOME_EE)} m, tool down) plus
``U(-reset_noise_scale, reset_noise_scale)`` rad per joint, at rest; hand at
``hand_start`` plus ``U(-hand_start_noise, hand_start_noise)`` m per axis; the default
human's speeds (slow {slow}, rapid {rapid}) and start time ({T.START_TIME[0]:g}-{T.START_TIME[1]:g} s) are
drawn from the seed. The same seed gives the same episode.
""",
        episode_end="""
Terminated only if the simulation diverges (a MuJoCo warning or non-finite state; ``info["diverged"]``).
Truncated by ``TimeLimit`` after 1000 steps (10 s) when made with ``gym.make``.
""",
        args=f"""
| ``human`` | the Fig. 6 sequence above (seeded) | behaviour name, ``(name, params)``, dict, :class:`HumanBehaviour` or callable ``f(t) -> (p, v, a)`` |
| ``trajectory`` | figure-eight around the home TCP | callable ``t -> TaskReference`` |
| ``hand_start`` | {vec(T.HAND_START)} m | hand start |
""",
    )


TrackEnv.__doc__ = _manual(TrackEnv)
