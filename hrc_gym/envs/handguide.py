"""HandGuideEnv (``hrc_gym/HandGuide-v0``): hand-guiding to an unknown goal, then handover
(paper Fig. 7)."""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.envs.manual import manual
from hrc_gym.human import Guide, Handover, Sequence, Still

HOME_EE = np.array([0.45, 0.0, 0.30])


class HandGuideEnv(HRCEnv):
    HAND_START = np.array([0.55, 0.35, 0.40])
    # The nominal controller the benchmark uses here: the paper's gains, plus an exit threshold
    # of the HRC mode below ε_F so p_d keeps converging to p_g (see UnifiedTaskController).
    CONTROLLER_KWARGS = {"eps_F_exit": 0.3}

    def default_trajectory(self):
        return WaypointTrajectory([Waypoint(0.0, HOME_EE, u=1.0)])  # hold the block at the home pose

    def scenario_human(self, rng: np.random.Generator):
        self.p_g = HOME_EE + np.array([rng.uniform(-0.05, 0.05), rng.uniform(0.08, 0.14), rng.uniform(0.02, 0.08)])
        return Sequence(
            behaviours=[
                Guide(goal=self.p_g, K_hp=200.0, K_hd=30.0, tol=0.005, settle_time=1.0, approach_speed=0.3,
                      start_time=float(rng.uniform(0.5, 1.0)), retract_distance=0.12),
                Handover(torque=1.0, approach_speed=0.2),
                Still(),
            ]
        )

    def scenario_reset(self, rng) -> None:
        # The block starts in the gripper: the grasp assist welds it at the first step.
        ix, d = self.ix, self.data
        b = self.model.body("block0")
        adr = self.model.jnt_qposadr[b.jntadr[0]]
        mujoco.mj_kinematics(self.model, d)
        d.qpos[adr : adr + 3] = d.site_xpos[ix.ee_site]
        if not hasattr(self, "p_g"):
            self.p_g = HOME_EE + np.array([0.0, 0.1, 0.05])
        self._t_done = np.inf

    def _reward(self, ref) -> float:
        """``r = -‖p_e - p_g‖`` (m): how well the robot follows the human's guidance."""
        return -float(np.linalg.norm(self.data.site_xpos[self.ix.ee_site] - self.p_g))

    def scenario_info(self) -> dict:
        if np.isinf(self._t_done) and self.grasp.in_hand is not None:
            self._t_done = self.t
        return {
            "p_g": self.p_g.copy(),
            "guiding_error": float(np.linalg.norm(self.data.site_xpos[self.ix.ee_site] - self.p_g)),
            "completion_time": self._t_done,
        }


HandGuideEnv.__doc__ = manual(
    description="""
Hand-guiding and handover (Shi & Hu Fig. 7). The robot holds a block at its home pose.
The human's hand approaches the EE (the TV-ZCBF makes it back off, then return),
establishes contact, grasps it and guides it with ``F_h = -K_hp (p_e - p_g) - K_hd ṗ_e``
(eq. 4, ``K_hp = 200`` N/m) to a goal ``p_g`` the robot does not know; the unified task
controller moves ``p_d`` with ``ṗ_d = K_F F_h`` (eq. 28). The hand lets go, retracts,
comes back and twists the gripper (1 N m about the tool axis, above ``ε_T = 0.6`` N m):
the gripper opens and the block passes to the hand. For the guiding to converge with the
paper's ``ε_F = 3`` N, use ``UnifiedTaskController(**HandGuideEnv.CONTROLLER_KWARGS)``.
""",
    reward="``r = -‖p_e - p_g‖`` (m): the guiding error.",
    start="""
Arm at the home pose plus noise, the block in the gripper; hand at (0.55, 0.35, 0.40) m
plus noise. ``p_g = p_home + (U(±0.05), U(0.08, 0.14), U(0.02, 0.08))`` m and the
start time (0.5-1 s) are drawn from the seed.
""",
    episode_end="Never terminated (except divergence); truncated after 1200 steps (12 s).",
    args="""
| ``human`` | guide to ``p_g``, then handover (seeded) | behaviour spec (see ``Track-v0``) |
| ``trajectory`` | hold the home pose, gripper closed | callable ``t -> TaskReference`` |
| ``hand_start`` | (0.55, 0.35, 0.40) m | hand start |
""",
    info="``p_g`` (m), ``guiding_error`` ``‖p_e - p_g‖`` (m), ``block_in_hand``, ``completion_time`` (s, when the hand took the block; inf before).",
)
