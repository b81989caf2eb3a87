"""ApproachEnv (``hrc_gym/Approach-v0``): the comparison of paper Sec. IV.C / Fig. 8."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual, vec
from hrc_gym.human import Approach, Reach, Sequence, Still

HOME_EE = np.array([0.45, 0.0, 0.30])
SWEEP = 0.25  # m: the EE works back and forth along y, +-SWEEP around the home TCP
MOVE, DWELL = 1.0, 1.5  # s: one sweep (min-jerk), the dwell at each end


def sweep_trajectory(cycles: int = 3, move: float = MOVE, dwell: float = DWELL) -> WaypointTrajectory:
    """The robot's work: min-jerk moves between y = -SWEEP and y = +SWEEP (``2 SWEEP`` m in
    ``move`` s, peak ``1.875 * 2 SWEEP / move`` m/s), dwelling ``dwell`` s at each end."""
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
    # The default human (every number of the docstring below is formatted from these):
    STOP_POINT = np.array([0.45, 0.15, 0.40])  # m: in the sweep path, at gripper height
    STOP_NOISE = 0.02  # m: U(-, +) per axis
    START_DELAY = (2.6, 3.0)  # s: still at hand_start, drawn U(lo, hi)
    REACH_TIME = (2.0, 2.4)  # s: min-jerk reach to the stop point
    WAIT = (1.0, 1.5)  # s: still at the stop point
    WALK_IN_SPEED = 0.1  # m/s: then approach the gripper until contact

    def default_trajectory(self):
        return sweep_trajectory()

    def scenario_human(self, rng: np.random.Generator):
        """While the robot works at the far end, move into its path (``STOP_POINT``, gripper
        height) and stop there; wait; then walk in at ``WALK_IN_SPEED`` to touch the gripper
        (so SSM's stopped robot is reached too). The reach is slow enough for the robot to keep
        ``v >= v̄`` by backing off."""
        stop = self.STOP_POINT + rng.uniform(-self.STOP_NOISE, self.STOP_NOISE, 3)
        return Sequence(
            behaviours=[
                Still(duration=float(rng.uniform(*self.START_DELAY))),
                Reach(target=stop, duration=float(rng.uniform(*self.REACH_TIME))),
                Still(duration=float(rng.uniform(*self.WAIT))),
                Approach(link="gripper", speed=self.WALK_IN_SPEED),
                Still(),
            ]
        )

    def scenario_reset(self, rng) -> None:
        self._t_contact = np.inf

    def scenario_info(self) -> dict:
        if np.isinf(self._t_contact) and self._meas["contact_forces"].max() > 0:
            self._t_contact = self.t
        return {"completion_time": self._t_contact}


def _reach_speeds(cls=ApproachEnv) -> tuple[float, float]:
    """Peak speed (m/s) of the default reach, longest and shortest reach time (no noise)."""
    dist = float(np.linalg.norm(cls.STOP_POINT - cls.HAND_START))
    return 1.875 * dist / cls.REACH_TIME[1], 1.875 * dist / cls.REACH_TIME[0]


def _manual(A: type[ApproachEnv]) -> str:
    """The user manual, every number formatted from the scenario's constants."""
    return manual(
        description=f"""
The comparison of Shi & Hu Sec. IV.C (Fig. 8). The robot works: its TCP sweeps {2 * SWEEP:g} m
back and forth along y ({MOVE:g} s moves, peak {1.875 * 2 * SWEEP / MOVE:.2f} m/s, {DWELL:g} s dwells,
tool down). The hand moves into the sweep path (peak ~{_reach_speeds(A)[0]:.2f}-{_reach_speeds(A)[1]:.2f} m/s)
while the robot is at the far end and stops there at gripper height, waits {A.WAIT[0]:g}-{A.WAIT[1]:g} s,
then walks in at {100 * A.WALK_IN_SPEED:g} cm/s until it touches the gripper. Expected: method I
(``safety_filter="none"``) hits the stopped hand above ``F_c``; method II (``"ssm"``) slows
and stops the robot below 0.2 m, so contact waits for the human; the proposed TV-ZCBF
(``"tvzcbf"``) lets the robot back off and then reach the stopped hand at a safe approach
velocity (physical HRC entered early).
    """,
        reward="``r = -‖p_e - p_d‖`` (m): the work's tracking error.",
        start=f"""
Arm at the home pose plus ``U(±reset_noise_scale)`` rad, at rest; hand at ``hand_start``
plus ``U(±hand_start_noise)`` m per axis. Drawn from the seed: the stop point
{vec(A.STOP_POINT)} m ±{100 * A.STOP_NOISE:g} cm per axis, the start ({A.START_DELAY[0]:g}-{A.START_DELAY[1]:g} s),
reach time ({A.REACH_TIME[0]:g}-{A.REACH_TIME[1]:g} s) and wait ({A.WAIT[0]:g}-{A.WAIT[1]:g} s).
    """,
        episode_end="Never terminated (except divergence); truncated after 1000 steps (10 s).",
        args=f"""
| ``human`` | the sequence above (seeded) | behaviour spec (see ``Track-v0``) |
| ``trajectory`` | the sweep | callable ``t -> TaskReference`` |
| ``hand_start`` | {vec(A.HAND_START)} m | hand start |
    """,
        info="``completion_time``: time of the first hand-robot contact (s; inf before).",
    )


ApproachEnv.__doc__ = _manual(ApproachEnv)
