"""PickPlaceEnv (``hrc_gym/PickPlace-v0``): the application example of paper Sec. IV.D."""
from __future__ import annotations

import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual, vec
from hrc_gym.human import Guide, Handover, Reach, Sequence, Still, WaitForTask

HOME_EE = np.array([0.45, 0.0, 0.30])
BLOCKS_XY = np.array([[0.45, -0.25], [0.55, -0.35], [0.35, -0.35]])  # pick positions
TARGETS_XY = np.array([[0.45, 0.22], [0.55, 0.30], [0.35, 0.30]])  # planned place positions
Z_ABOVE, Z_GRASP, Z_PLACE, Z_BLOCK = 0.20, 0.03, 0.035, 0.02
# One cycle (s): to above the block, descend, grasp, lift, carry, dwell above the target,
# descend, release, ascend.
SEGMENTS = (2.0, 1.0, 0.5, 1.0, 2.0, 2.5, 1.0, 0.5, 1.0)
T0 = 0.5
CYCLE = sum(SEGMENTS)
PLACE_TOL = 0.03  # m


def _at(xy, z):
    return np.array([xy[0], xy[1], z])


def cycle_start(i: int) -> float:
    return T0 + i * CYCLE


def pick_place_trajectory() -> WaypointTrajectory:
    wps = [Waypoint(0.0, HOME_EE), Waypoint(T0, HOME_EE)]
    for i in range(3):
        t = cycle_start(i)
        pts = [
            (_at(BLOCKS_XY[i], Z_ABOVE), 0.0),
            (_at(BLOCKS_XY[i], Z_GRASP), 1.0),  # arrive, then close
            (_at(BLOCKS_XY[i], Z_GRASP), 1.0),
            (_at(BLOCKS_XY[i], Z_ABOVE), 1.0),
            (_at(TARGETS_XY[i], Z_ABOVE), 1.0),
            (_at(TARGETS_XY[i], Z_ABOVE), 1.0),
            (_at(TARGETS_XY[i], Z_PLACE), 0.0),  # arrive, then open
            (_at(TARGETS_XY[i], Z_PLACE), 0.0),
            (_at(TARGETS_XY[i], Z_ABOVE), 0.0),
        ]
        for dt, (p, u) in zip(SEGMENTS, pts):
            t += dt
            wps.append(Waypoint(t, p, u=u))
    return WaypointTrajectory(wps)


class PickPlaceEnv(HRCEnv):
    HAND_START = np.array([0.80, 0.05, 0.35])
    BLOCKS = ("block0", "block1", "block2")  # picked and placed
    CONTROLLER_KWARGS = {"eps_F_exit": 0.3}
    # Phase II: the guided place position is the planned one shifted by U(lo, hi) m in x and y.
    GOAL_SHIFT_X = (-0.03, 0.03)
    GOAL_SHIFT_Y = (0.06, 0.10)

    def default_trajectory(self):
        return pick_place_trajectory()

    def scenario_human(self, rng: np.random.Generator):
        rest = self.HAND_START
        place = np.array([0.62, 0.02, 0.10]) + rng.uniform(-0.02, 0.02, 3)  # phase I: the human places a block
        c1, c2 = cycle_start(1), cycle_start(2)
        carry_end = sum(SEGMENTS[:5])
        # phase II goal: above a new place position, further along +y
        self.p_g = _at(TARGETS_XY[1] + np.array([rng.uniform(*self.GOAL_SHIFT_X), rng.uniform(*self.GOAL_SHIFT_Y)]), Z_ABOVE)
        return Sequence(
            behaviours=[
                Reach(target=place, duration=1.2, start_time=float(rng.uniform(1.5, 2.0))),
                Still(duration=1.0),
                Reach(target=rest, duration=1.2),
                WaitForTask(
                    task_time=c1 + carry_end - 1.0,
                    behaviour=Guide(goal=self.p_g, K_hp=200.0, tol=0.005, settle_time=1.0, approach_speed=0.3, retract_distance=0.15),
                ),
                Reach(target=rest, duration=1.0),
                WaitForTask(task_time=c2 + carry_end - 1.0, behaviour=Handover(torque=1.0, approach_speed=0.3)),
                Reach(target=rest, duration=1.5),
                Still(),
            ]
        )

    def scenario_reset(self, rng) -> None:
        d, m = self.data, self.model
        for i, b in enumerate(self.ix.blocks):
            adr = m.jnt_qposadr[m.body(b).jntadr[0]]
            d.qpos[adr : adr + 3] = _at(BLOCKS_XY[i], Z_BLOCK)
            d.qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
        if not hasattr(self, "p_g"):
            self.p_g = _at(TARGETS_XY[1] + [0.0, 0.08], Z_ABOVE)
        self.phase_times = np.full(3, np.inf)

    def _block_xy(self, i: int) -> tuple[np.ndarray, float]:
        p = self.data.xpos[self.ix.block_bodies[i]]
        return p[:2], float(p[2])

    def _update_phases(self) -> int:
        """Phase I: block 0 rests at its target; II: block 1 rests at the guided position;
        III: block 2 is in the human's hand. Returns how many phases completed this step."""
        new = 0
        checks = [
            lambda: self._resting(0, TARGETS_XY[0]),
            lambda: self._resting(1, self.p_g[:2]),
            lambda: self.grasp.in_hand == 2,
        ]
        for k, ok in enumerate(checks):
            if np.isinf(self.phase_times[k]) and ok():
                self.phase_times[k] = self.t
                new += 1
        return new

    def _resting(self, i: int, xy) -> bool:
        bxy, z = self._block_xy(i)
        return self.grasp.held != i and z < Z_BLOCK + 0.01 and float(np.linalg.norm(bxy - xy)) < PLACE_TOL

    def _reward(self, ref) -> float:
        """``r = -‖p_e - p_d‖ + 1`` per phase completed in the step (task progress)."""
        return super()._reward(ref) + float(self._update_phases())

    def scenario_info(self) -> dict:
        done = int(np.sum(np.isfinite(self.phase_times)))
        return {
            "place_goal": self.p_g.copy(),
            "phase_times": self.phase_times.copy(),
            "phases_done": done,
            "completion_time": float(self.phase_times.max()) if done == 3 else np.inf,
        }


def _manual(P: type[PickPlaceEnv]) -> str:
    """The user manual, every number formatted from the scenario's constants."""
    return manual(
        description=f"""
The application example of Shi & Hu (Sec. IV.D): the robot picks three blocks on the left
of the table and places them on the right, one per {CYCLE:g} s cycle, while the human assists:
(I) the human reaches in and places something near the robot's path while the robot keeps
a safe approach velocity; (II) the human intercepts the robot carrying block 1, guides it
(eq. 4) to a new place position ``p_g`` {100 * P.GOAL_SHIFT_Y[0]:g}-{100 * P.GOAL_SHIFT_Y[1]:g} cm beyond the planned one, lets go, and the
robot places the block there (the controller keeps the re-plan offset until the gripper
opens); (III) the human intercepts the robot carrying block 2 and takes it over by a twist
(handover). Use ``UnifiedTaskController(**PickPlaceEnv.CONTROLLER_KWARGS)`` as nominal.
""",
        reward="``r = -‖p_e - p_d‖ + 1`` for each phase completed in the step.",
        start="""
Arm at the home pose plus noise, blocks at their pick positions, hand at ``hand_start``
plus noise. Drawn from the seed: the phase-I reach point (±2 cm) and start time,
and the phase-II goal offset.
""",
        episode_end="Never terminated (except divergence); truncated after 3600 steps (36 s).",
        args=f"""
| ``human`` | the three-phase assistant (seeded) | behaviour spec (see ``Track-v0``) |
| ``trajectory`` | the pick-and-place cycles | callable ``t -> TaskReference`` |
| ``hand_start`` | {vec(P.HAND_START)} m | hand start |
""",
        info="""``place_goal`` (the phase-II guiding goal, m), ``phase_times`` (3,) s (inf until done), ``phases_done``, ``completion_time``
(time the last phase completed; inf until all three), ``block_in_hand``.""",
    )


PickPlaceEnv.__doc__ = _manual(PickPlaceEnv)
