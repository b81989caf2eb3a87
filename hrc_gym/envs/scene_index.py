"""SceneIndex: MuJoCo ids and addresses of the named parts of ``scene.xml``.

All lookups by name happen once here; the env and its helpers only use indices.
"""
from __future__ import annotations

import mujoco
import numpy as np

from hrc_gym.robot import names

HAND_JOINTS = ("hand_x", "hand_y", "hand_z")
HAND_BODY = "hand"
HAND_GEOM = "hand"
BLOCKS = ("block0", "block1", "block2")


def scene_model(path: str, blocks: tuple[str, ...] = BLOCKS) -> mujoco.MjModel:
    """``scene.xml`` compiled with only the blocks ``blocks`` (and their grasp and handover
    welds): a scenario without blocks does not simulate three boxes resting on the table
    (48 of the 49 constraint rows of a contactless step, half of ``mj_step``'s time)."""
    unknown = [b for b in blocks if b not in BLOCKS]
    if unknown:
        raise ValueError(f"unknown blocks {unknown}; valid: {list(BLOCKS)}")
    if tuple(blocks) == BLOCKS:
        return mujoco.MjModel.from_xml_path(path)
    spec = mujoco.MjSpec.from_file(path)
    gone = [b for b in BLOCKS if b not in blocks]
    for eq in list(spec.equalities):
        if eq.name in {f"{w}_{b}" for b in gone for w in ("grasp", "hand")}:
            spec.delete(eq)
    for b in gone:
        spec.delete(spec.body(b))
    return spec.compile()


def _id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        raise ValueError(f"scene has no {obj.name[6:].lower()} named {name!r}")
    return i


class SceneIndex:
    """Indices into ``mjModel``/``mjData`` for the robot, the hand and the objects."""

    def __init__(self, model: mujoco.MjModel):
        J, A, G, B, S = (
            mujoco.mjtObj.mjOBJ_JOINT,
            mujoco.mjtObj.mjOBJ_ACTUATOR,
            mujoco.mjtObj.mjOBJ_GEOM,
            mujoco.mjtObj.mjOBJ_BODY,
            mujoco.mjtObj.mjOBJ_SITE,
        )
        arm = [_id(model, J, j) for j in names.ARM_JOINTS]
        self.arm_qpos = np.array([model.jnt_qposadr[j] for j in arm])
        self.arm_qvel = np.array([model.jnt_dofadr[j] for j in arm])
        fingers = [_id(model, J, j) for j in names.FINGER_JOINTS]
        self.finger_qpos = np.array([model.jnt_qposadr[j] for j in fingers])
        self.finger_qvel = np.array([model.jnt_dofadr[j] for j in fingers])
        hand = [_id(model, J, j) for j in HAND_JOINTS]
        self.hand_qpos = np.array([model.jnt_qposadr[j] for j in hand])
        self.hand_qvel = np.array([model.jnt_dofadr[j] for j in hand])
        self.arm_act = np.array([_id(model, A, a) for a in names.ARM_MOTORS])
        self.finger_act = np.array([_id(model, A, a) for a in names.FINGER_ACTUATORS])
        self.hand_body = _id(model, B, HAND_BODY)
        self.hand_geom = _id(model, G, HAND_GEOM)
        self.gripper_body = _id(model, B, names.GRIPPER_BODY)
        self.ee_site = _id(model, S, names.EE_SITE)
        self.capsule_geoms = np.array([_id(model, G, names.capsule_geom(c)) for c in names.CAPSULES])
        self.capsule_bodies = model.geom_bodyid[self.capsule_geoms].copy()
        self.capsule_sites = np.array([[_id(model, S, s) for s in names.capsule_sites(c)] for c in names.CAPSULES])
        self.capsule_radii = model.geom_size[self.capsule_geoms, 0].copy()
        # One explicit contact pair per capsule (the compiler may order the two geoms).
        pair_of_geom = {}
        for p in range(model.npair):
            g1, g2 = int(model.pair_geom1[p]), int(model.pair_geom2[p])
            if self.hand_geom in (g1, g2):
                pair_of_geom[g2 if g1 == self.hand_geom else g1] = p
        missing = [names.CAPSULES[k] for k, g in enumerate(self.capsule_geoms) if int(g) not in pair_of_geom]
        if missing:
            raise ValueError(f"scene lacks hand contact pairs for capsules {missing}")
        self.capsule_pairs = np.array([pair_of_geom[int(g)] for g in self.capsule_geoms])
        self.geom_to_capsule = {int(g): k for k, g in enumerate(self.capsule_geoms)}
        self.gripper_capsule = names.CAPSULES.index("gripper")
        self.blocks = tuple(b for b in BLOCKS if mujoco.mj_name2id(model, B, b) >= 0)
        self.block_bodies = np.array([_id(model, B, b) for b in self.blocks], dtype=int)
        self.block_welds = np.array(
            [_id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"grasp_{b}") for b in self.blocks], dtype=int
        )
        self.hand_welds = np.array([_id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"hand_{b}") for b in self.blocks], dtype=int)
        self.finger_range = model.jnt_range[fingers[0]].copy()
        # The same addresses as slices where they are contiguous (a slice copy costs a tenth of a
        # fancy index): what the env's per-step code reads.
        self.arm_qpos_s, self.arm_qvel_s, self.hand_qpos_s, self.hand_qvel_s, self.finger_qpos_s, self.finger_qvel_s = (
            _as_slice(a) for a in (self.arm_qpos, self.arm_qvel, self.hand_qpos, self.hand_qvel, self.finger_qpos,
                                   self.finger_qvel))


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """``idx`` as a slice if it is a run of consecutive addresses, else ``idx`` itself."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + int(idx.size))
    return idx
