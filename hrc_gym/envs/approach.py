"""ApproachEnv (``hrc_gym/Approach-v0``): the comparison of paper Sec. IV.C / Fig. 8."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual
from hrc_gym.human import Approach, Reach, Sequence, Still

HOME_EE = np.array([0.45, 0.0, 0.30])
SWEEP = 0.25  # m: the EE works back and forth along y, +-SWEEP around the home TCP


def sweep_trajectory(cycles: int = 3, move: float = 1.0, dwell: float = 1.5) -> WaypointTrajectory:
    """The robot's work: min-jerk moves between y = -0.25 m and y = +0.25 m (0.5 m in ``move``
    s, peak 0.94 m/s), dwelling ``dwell`` s at each end."""
    a, b = HOME_EE + [0.0, -SWEEP, 0.0], HOME_EE + [0.0, SWEEP, 0.0]
    wps, t = [Waypoint(0.0, HOME_EE), Waypoint(0.5, a)], 0.5
    for i in range(2 * cycles):
        t += dwell
        wps.append(Waypoint(t, wps[-1].p))
        t += move
        wps.append(Waypoint(t, b if i % 2 == 0 else a))
    return WaypointTrajectory(wps)


class ApproachEnv(HRCEnv):
    HAND_START = np.array([0.75, 0.30, 0.42])

    def default_trajectory(self):
        return sweep_trajectory()

    def scenario_human(self, rng: np.random.Generator):
        """While the robot works at the far end, move into its path (y ~ +0.15 m, gripper
        height) and stop there; wait; then walk in slowly (5 cm/s) to touch the gripper (so
        SSM's stopped robot is reached too). Peak reach speed ~0.3 m/s: slow enough for the
        robot to keep ``v >= v̄`` by backing off."""
        stop = np.array([0.45, 0.15, 0.40]) + rng.uniform(-0.02, 0.02, 3)
        return Sequence(
            behaviours=[
                Still(duration=float(rng.uniform(2.6, 3.0))),
                Reach(target=stop, duration=float(rng.uniform(2.0, 2.4))),
                Still(duration=float(rng.uniform(1.0, 1.5))),
                Approach(link="gripper", speed=0.1),
                Still(),
            ]
        )

    def scenario_reset(self, rng) -> None:
        self._t_contact = np.inf

    def scenario_info(self) -> dict:
        if np.isinf(self._t_contact) and self._meas["contact_forces"].max() > 0:
            self._t_contact = self.t
        return {"completion_time": self._t_contact}


ApproachEnv.__doc__ = manual(
    description="""
The comparison of Shi & Hu Sec. IV.C (Fig. 8). The robot works: its TCP sweeps 0.5 m
back and forth along y (1 s moves, peak 0.94 m/s, 1.5 s dwells, tool down). The hand moves
into the sweep path (peak ~0.3 m/s) while the robot is at the far end and stops there at
gripper height, waits 1-1.5 s, then walks in at 10 cm/s until it touches the gripper. Expected: method I (``safety_filter="none"``) hits the stopped hand above
``F_c``; method II (``"ssm"``) slows and stops the robot below 0.2 m, so contact waits for
the human; the proposed TV-ZCBF (``"tvzcbf"``) lets the robot back off and then reach the
stopped hand at a safe approach velocity (physical HRC entered early).
""",
    reward="``r = -‖p_e - p_d‖`` (m): the work's tracking error.",
    start="""
Arm at the home pose plus ``U(±reset_noise_scale)`` rad, at rest; hand at (0.75, 0.30,
0.42) m plus noise. Drawn from the seed: the stop point (±2 cm), the start (2.6-3 s),
reach time (2-2.4 s) and wait (1-1.5 s).
""",
    episode_end="Never terminated (except divergence); truncated after 1000 steps (10 s).",
    args="""
| ``human`` | the sequence above (seeded) | behaviour spec (see ``Track-v0``) |
| ``trajectory`` | the sweep | callable ``t -> TaskReference`` |
| ``hand_start`` | (0.75, 0.30, 0.42) m | hand start |
""",
    info="``completion_time``: time of the first hand-robot contact (s; inf before).",
)
