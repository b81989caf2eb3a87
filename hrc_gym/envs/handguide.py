"""HandGuideEnv (``hrc_gym/HandGuide-v0``): hand-guiding to an unknown goal, then handover
(paper Fig. 7)."""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.envs.hrc_env import HRCEnv
from hrc_gym.control.gripper import GripperLogic
from hrc_gym.envs.manual import manual, vec
from hrc_gym.human import Guide, Handover, Sequence, Still

HOME_EE = np.array([0.45, 0.0, 0.30])


class HandGuideEnv(HRCEnv):
    HAND_START = np.array([0.55, 0.35, 0.40])
    BLOCKS = ("block0",)  # held by the gripper, taken by the hand
    # The nominal controller the benchmark uses here: the paper's gains, plus an exit threshold
    # of the HRC mode below ε_F so p_d keeps converging to p_g (see UnifiedTaskController).
    CONTROLLER_KWARGS = {"eps_F_exit": 0.3}
    # The default human (the docstring below is formatted from these):
    GOAL_LOW = np.array([-0.05, 0.08, 0.02])  # m: p_g - p_home drawn U(GOAL_LOW, GOAL_HIGH)
    GOAL_HIGH = np.array([0.05, 0.14, 0.08])
    START_TIME = (0.5, 1.0)  # s: the hand sets off
    K_HP, K_HD = 200.0, 30.0  # N/m, N s/m: the guiding force, eq. (4)
    GUIDE_TOL, SETTLE_TIME = 0.005, 1.0  # m, s: let go once within GUIDE_TOL for SETTLE_TIME
    TWIST = 1.0  # N m about the tool axis: the handover

    def default_trajectory(self):
        return WaypointTrajectory([Waypoint(0.0, HOME_EE, u=1.0)])  # hold the block at the home pose

    def scenario_human(self, rng: np.random.Generator):
        lo, hi = self.GOAL_LOW, self.GOAL_HIGH
        self.p_g = HOME_EE + np.array([rng.uniform(lo[i], hi[i]) for i in range(3)])
        return Sequence(
            behaviours=[
                Guide(goal=self.p_g, K_hp=self.K_HP, K_hd=self.K_HD, tol=self.GUIDE_TOL, settle_time=self.SETTLE_TIME,
                      approach_speed=0.3,
                      start_time=float(rng.uniform(*self.START_TIME)), retract_distance=0.12),
                Handover(torque=self.TWIST, approach_speed=0.2),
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


def _manual(H: type[HandGuideEnv]) -> str:
    """The user manual, every number formatted from the scenario's constants."""
    lo, hi = H.GOAL_LOW, H.GOAL_HIGH
    goal = f"(U(±{hi[0]:g}), U({lo[1]:g}, {hi[1]:g}), U({lo[2]:g}, {hi[2]:g}))"
    return manual(
        description=f"""
Hand-guiding and handover (Shi & Hu Fig. 7). The robot holds a block at its home pose.
The human's hand approaches the EE (the TV-ZCBF makes it back off, then return),
establishes contact, grasps it and guides it with ``F_h = -K_hp (p_e - p_g) - K_hd ṗ_e``
(eq. 4, ``K_hp = {H.K_HP:g}`` N/m, ``K_hd = {H.K_HD:g}`` N s/m) to a goal ``p_g`` the robot does not
know; the unified task controller moves ``p_d`` with ``ṗ_d = K_F F_h`` (eq. 28). The hand lets
go once ``‖p_e - p_g‖ < {1000 * H.GUIDE_TOL:g}`` mm has held for {H.SETTLE_TIME:g} s, retracts, comes back and
twists the gripper ({H.TWIST:g} N m
about the tool axis, above ``ε_T = {GripperLogic().eps_T:g}`` N m): the gripper opens and the block passes
to the hand. For the guiding to converge with the paper's ``ε_F = 3`` N, use
``UnifiedTaskController(**HandGuideEnv.CONTROLLER_KWARGS)``.
""",
        reward="``r = -‖p_e - p_g‖`` (m): the guiding error.",
        start=f"""
Arm at the home pose plus noise, the block in the gripper; hand at ``hand_start`` plus
noise. ``p_g = p_home + {goal}`` m and the start time ({H.START_TIME[0]:g}-{H.START_TIME[1]:g} s)
are drawn from the seed.
""",
        episode_end="Never terminated (except divergence); truncated after 1200 steps (12 s).",
        args=f"""
| ``human`` | guide to ``p_g``, then handover (seeded) | behaviour spec (see ``Track-v0``) |
| ``trajectory`` | hold the home pose, gripper closed | callable ``t -> TaskReference`` |
| ``hand_start`` | {vec(H.HAND_START)} m | hand start |
""",
        info="``p_g`` (m), ``guiding_error`` ``‖p_e - p_g‖`` (m), ``block_in_hand``, ``completion_time`` (s, when the hand took the block; inf before).",
    )


HandGuideEnv.__doc__ = _manual(HandGuideEnv)
