"""GraspAssist: the documented weld assist behind the gripper command ``u``.

MuJoCo friction grasps of small blocks with a torque-controlled arm are fragile, so
the grasp is made reliable by a weld: when ``u = 1`` (close) and a block lies between
the finger pads (its centre within ``capture_radius`` of the TCP), the block is
welded to the gripper in its current relative pose; when ``u = 0`` the weld is
released and the block falls under gravity/contact. The fingers still close and
open physically (position actuators), so the picture and the finger contacts are real.
Handover: if the gripper opens while the human's hand holds the EE, the released block
is welded to the hand (the human takes it) and follows the hand from then on; like the hand
sphere itself it then no longer collides with the robot's fingers or the table.
"""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.envs.scene_index import SceneIndex


class GraspAssist:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, index: SceneIndex, capture_radius: float = 0.03):
        self.model, self.data, self.ix = model, data, index
        self.capture_radius = float(capture_radius)
        self.held: int | None = None  # index into index.blocks
        self.in_hand: int | None = None
        self._block_geoms = [int(model.body_geomadr[b]) for b in index.block_bodies]
        self._collide = [(int(model.geom_contype[g]), int(model.geom_conaffinity[g])) for g in self._block_geoms]

    def reset(self) -> None:
        self.held = None
        self.in_hand = None
        self.data.eq_active[self.ix.block_welds] = 0
        self.data.eq_active[self.ix.hand_welds] = 0
        for g, (ct, ca) in zip(self._block_geoms, self._collide):
            self.model.geom_contype[g], self.model.geom_conaffinity[g] = ct, ca

    def _weld(self, eq: int, body1: int, body2: int) -> None:
        """Activate weld ``eq`` holding ``body2`` in its current pose relative to ``body1``."""
        model, data = self.model, self.data
        # weld data: anchor(3), relpose pos(3), relpose quat(4), torquescale(1)
        R1 = data.xmat[body1].reshape(3, 3)
        model.eq_data[eq, 3:6] = R1.T @ (data.xpos[body2] - data.xpos[body1])
        q_conj = np.zeros(4)
        mujoco.mju_negQuat(q_conj, data.xquat[body1])
        rel_quat = np.zeros(4)
        mujoco.mju_mulQuat(rel_quat, q_conj, data.xquat[body2])
        model.eq_data[eq, 6:10] = rel_quat
        data.eq_active[eq] = 1

    def update(self, u: float, hand_holding: bool = False) -> None:
        """Apply gripper command ``u`` (1 closed, 0 open) to fingers and weld."""
        ix, data = self.ix, self.data
        opening = ix.finger_range[1] if u < 0.5 else ix.finger_range[0]
        data.ctrl[ix.finger_act] = opening
        if u < 0.5:
            if self.held is not None:
                data.eq_active[ix.block_welds[self.held]] = 0
                if hand_holding:  # handover: the human takes the block
                    self._weld(int(ix.hand_welds[self.held]), ix.hand_body, int(ix.block_bodies[self.held]))
                    g = self._block_geoms[self.held]
                    self.model.geom_contype[g] = self.model.geom_conaffinity[g] = 0
                    self.in_hand = self.held
                self.held = None
            return
        if self.held is not None or len(ix.blocks) == 0:
            return
        p_e = data.site_xpos[ix.ee_site]
        dist = np.linalg.norm(data.xpos[ix.block_bodies] - p_e, axis=1)
        j = int(np.argmin(dist))
        if dist[j] > self.capture_radius or j == self.in_hand:
            return
        self._weld(int(ix.block_welds[j]), ix.gripper_body, int(ix.block_bodies[j]))
        self.held = j

    @property
    def payload(self) -> float:
        """Mass (kg) of the block held by the gripper (0 if none): what a robot is told."""
        return 0.0 if self.held is None else float(self.model.body_subtreemass[self.ix.block_bodies[self.held]])

    @property
    def holding(self) -> bool:
        return self.held is not None
