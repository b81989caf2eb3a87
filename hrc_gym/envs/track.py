"""TrackEnv (``hrc_gym/Track-v0``): contactless tracking while the hand approaches links
slowly and rapidly (paper Fig. 6)."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import TOOL_DOWN, LissajousTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual
from hrc_gym.human import Approach, Reach, Sequence, Still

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
    def default_trajectory(self):
        return default_trajectory()

    def scenario_human(self, rng: np.random.Generator):
        """Slow approach to wrist 1, retract, rapid approach to wrist 3, retract, rapid
        approach to the gripper — the links near the EE, as in Fig. 6; each stops 5 cm from
        the link, retracts are slow (2 s). Speeds and start time are drawn from ``rng``."""
        back = self.HAND_START
        return Sequence(
            behaviours=[
                Approach(link="wrist_1", speed=float(rng.uniform(0.08, 0.12)), start_time=float(rng.uniform(1.0, 1.5)), stop_distance=0.05),
                Still(duration=0.5),
                Reach(target=back, duration=2.0),
                Approach(link="wrist_3", speed=float(rng.uniform(0.35, 0.5)), stop_distance=0.05),
                Still(duration=0.5),
                Reach(target=back, duration=2.0),
                Approach(link="gripper", speed=float(rng.uniform(0.35, 0.5)), stop_distance=0.05),
                Still(),
            ]
        )


TrackEnv.__doc__ = manual(
    description="""
A torque-controlled UR5e (6 DOF, Robotiq-2F-85-sized gripper) tracks a smooth
end-effector trajectory ``p_d(t)``, ``R_d(t)``, ``u_d(t)`` (a figure-eight around the home
TCP, tool down) while a simulated human hand approaches different links slowly and
rapidly (wrist 1 at ~0.1 m/s, wrist 3 and the gripper at 0.35-0.5 m/s) and stops 5 cm from
them (Shi & Hu, Fig. 6). The hand is a dynamic sphere
(radius 0.05 m, mass ``m_h`` of the body region, 5.6 kg by default) pushed by a bounded
muscle-like drive toward its behaviour's intended trajectory; hand-robot collisions are
real two-body impacts with the body region's stiffness ``k`` (75 000 N/m by default), so a
free impact at approach speed ``v`` peaks near ``v sqrt(m_e k)`` (eq. 7).
Physics: MuJoCo at ``physics_dt`` (2 ms), control at ``control_dt`` (10 ms, 100 Hz).
""",
    reward="``r = -‖p_e - p_d‖`` (m) after the step: the tracking error.",
    start="""
Arm at the home pose (TCP at (0.45, 0, 0.30) m, tool down) plus
``U(-reset_noise_scale, reset_noise_scale)`` rad per joint, at rest; hand at
``hand_start`` plus ``U(-hand_start_noise, hand_start_noise)`` m per axis; the default
human's speeds (slow 0.08-0.12 m/s, rapid 0.35-0.5 m/s) and start time (1-1.5 s) are
drawn from the seed. The same seed gives the same episode.
""",
    episode_end="""
Terminated only if the simulation diverges (a MuJoCo warning or non-finite state; ``info["diverged"]``).
Truncated by ``TimeLimit`` after 1000 steps (10 s) when made with ``gym.make``.
""",
    args="""
| ``human`` | the Fig. 6 sequence above (seeded) | behaviour name, ``(name, params)``, dict, :class:`HumanBehaviour` or callable ``f(t) -> (p, v, a)`` |
| ``trajectory`` | figure-eight around the home TCP | callable ``t -> TaskReference`` |
| ``hand_start`` | (0.75, 0.45, 0.35) m | hand start |
""",
)
