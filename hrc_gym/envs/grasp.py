"""GraspAssist: the documented weld assist behind the gripper command ``u``.

MuJoCo friction grasps of small blocks with a torque-controlled arm are fragile, so
the grasp is made reliable by a weld: when ``u = 1`` (close) and a block lies between
the finger pads (its centre within ``capture_radius`` of the TCP), the block is
welded to the gripper in its current relative pose; when ``u = 0`` the weld is
released and the block falls under gravity/contact. The fingers still close and
open physically (position actuators), so the picture and the finger contacts are real.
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

    def reset(self) -> None:
        self.held = None
        self.data.eq_active[self.ix.block_welds] = 0

    def update(self, u: float) -> None:
        """Apply gripper command ``u`` (1 closed, 0 open) to fingers and weld."""
        ix, model, data = self.ix, self.model, self.data
        opening = ix.finger_range[1] if u < 0.5 else ix.finger_range[0]
        data.ctrl[ix.finger_act] = opening
        if u < 0.5:
            if self.held is not None:
                data.eq_active[ix.block_welds[self.held]] = 0
                self.held = None
            return
        if self.held is not None or len(ix.blocks) == 0:
            return
        p_e = data.site_xpos[ix.ee_site]
        dist = np.linalg.norm(data.xpos[ix.block_bodies] - p_e, axis=1)
        j = int(np.argmin(dist))
        if dist[j] > self.capture_radius:
            return
        eq = int(ix.block_welds[j])
        # weld data: anchor(3), relpose pos(3), relpose quat(4), torquescale(1);
        # relpose = pose of body2 (block) in body1 (gripper).
        g, b = ix.gripper_body, int(ix.block_bodies[j])
        R_g = data.xmat[g].reshape(3, 3)
        rel_pos = R_g.T @ (data.xpos[b] - data.xpos[g])
        q_conj = np.zeros(4)
        mujoco.mju_negQuat(q_conj, data.xquat[g])
        rel_quat = np.zeros(4)
        mujoco.mju_mulQuat(rel_quat, q_conj, data.xquat[b])
        model.eq_data[eq, 3:6] = rel_pos
        model.eq_data[eq, 6:10] = rel_quat
        data.eq_active[eq] = 1
        self.held = j

    @property
    def holding(self) -> bool:
        return self.held is not None
