"""HardSet: the rows every filter adds to its QP and never relaxes (beyond the paper).

The robot's joint speed and position limits (:mod:`hrc_gym.safety.limits`) and the static
scene (:mod:`hrc_gym.safety.environment`), configured by :class:`HardRows`. They are the
same for every filter (``tvzcbf``, ``ssm`` and ``none`` = method I: the robot's own limits
are not human safety, but no filter may break them either). In the QP they are marked
``QPProblem.hard``: stage 2 relaxes the human-safety rows first and these only where the
hard rows and the torque box themselves conflict (:mod:`hrc_gym.safety.qp.relax`).

Rows that no torque in the box can violate (``a - |A| τ_max > 0``) are dropped before the QP
(exact: they can be neither violated nor active), so far from every limit the QP is the
paper's eq. (30) unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_gym._trusted import trusted
from hrc_gym.errors import UnknownNameError
from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.environment import EnvironmentSet, StaticScene
from hrc_gym.safety.hard_kernel import hard_rows
from hrc_gym.safety.limits import JointPositionLimit, JointVelocityLimit


@dataclass(frozen=True)
class HardRows:
    """Which hard rows a filter adds, and their parameters.

    ``joint_velocity``: ``|q̇_j| <= qd_scale · qd_max,j`` (the model's speed limit, π rad/s on the
    UR5e; below 1 so the env's protective stop at the limit itself is not reached).
    ``joint_position``: ``q_min + q_margin <= q <= q_max - q_margin`` (rad).
    ``environment``: every capsule but ``exclude`` keeps ``env_margin`` (m) from the static
    obstacles of ``scene`` (MJCF path; default the packaged ``scene.xml``). ``env_radius``
    overrides a capsule's radius for these rows: the gripper capsule (r = 5 cm, the hand-safety
    envelope) ends 1.5 cm before the TCP, the fingertips 4 cm beyond that end along the tool
    axis, so toward the table the gripper is a 4 cm sphere-swept segment (tool down: the
    fingertips keep ``env_margin``; a grasp at the scenarios' TCP height of 3 cm stays possible).
    Not covered: open fingers tilted far from tool-down (their pad corners lie up to 6.9 cm
    from the segment's end).
    ``gamma`` (1/s): velocity-damper gain of the position-type rows; ``lam`` (1/s): their ZCBF
    gain; ``qd_lam`` (1/s): the ZCBF gain of the speed rows (``q̈ <= qd_lam (q̇_max - q̇)``; with
    the 100 Hz zero-order hold ``qd_lam · dt <= 1`` cannot overshoot to first order).
    """

    joint_velocity: bool = True
    joint_position: bool = True
    environment: bool = True
    qd_scale: float = 0.95
    q_margin: float = 0.05
    env_margin: float = 0.005
    env_radius: tuple[tuple[str, float], ...] = (("gripper", 0.04),)
    gamma: float = 10.0
    lam: float = 10.0
    qd_lam: float = 50.0
    exclude: tuple[str, ...] = ("shoulder",)
    scene: str | None = None

    def __post_init__(self) -> None:
        if not 0 < self.qd_scale <= 1:
            raise ValueError(f"HardRows.qd_scale must be in (0, 1], got {self.qd_scale}")

    @classmethod
    def off(cls) -> "HardRows":
        """No hard rows (the paper's QP exactly)."""
        return cls(joint_velocity=False, joint_position=False, environment=False)


class HardSet:
    """The hard rows of one robot (``robot``: a :class:`~hrc_gym.robot.RobotModel`)."""

    def __init__(self, config: HardRows, robot):
        self.config = c = config
        self.sets = []
        self.boxes = []  # the joint sets: boxes in q̈ (accel_bounds) for the fallback brake
        if c.joint_velocity:
            self.boxes.append(JointVelocityLimit(c.qd_scale * robot.qd_max, lam=c.qd_lam))
        if c.joint_position:
            self.boxes.append(JointPositionLimit(robot.q_min, robot.q_max, margin=c.q_margin, gamma=c.gamma, lam=c.lam))
        self.sets.extend(self.boxes)
        self.environment = None
        if c.environment:
            scene = StaticScene.from_mjcf(c.scene)
            radii = np.array(robot.capsule_radii, dtype=float)
            for name, r in c.env_radius:
                if name not in robot.capsule_names:
                    raise UnknownNameError("capsule in HardRows.env_radius", name, robot.capsule_names)
                radii[robot.capsule_names.index(name)] = float(r)
            self.environment = EnvironmentSet(scene, robot.capsule_names, radii, margin=c.env_margin,
                                              gamma=c.gamma, lam=c.lam, exclude=tuple(c.exclude))
            self.sets.append(self.environment)
        self.tau_max = np.asarray(robot.tau_max, dtype=float)
        self._empty = Rows.empty(robot.n)
        # The compiled pass (hrc_gym.safety.hard_kernel): the same rows as self.sets, pruned.
        self.labels = sum((s.labels for s in self.sets), ())
        vel = next((b for b in self.boxes if isinstance(b, JointVelocityLimit)), None)
        pos = next((b for b in self.boxes if isinstance(b, JointPositionLimit)), None)
        env = self.environment
        obs = env.scene.obstacles if env is not None else ()
        N, O = np.zeros((len(obs), 6, 3)), np.zeros((len(obs), 6))
        for i, ob in enumerate(obs):
            N[i, : len(ob.offsets)], O[i, : len(ob.offsets)] = ob.normals, ob.offsets
        none = np.zeros(0)
        self._args = (self.tau_max, none if vel is None else vel.qd_max, c.qd_lam,
                      none if pos is None else pos.q_min, none if pos is None else pos.q_max,
                      c.gamma, c.lam, np.zeros(0, np.int64) if env is None else env.keep,
                      none if env is None else env.radii, c.env_margin, N, O,
                      np.array([len(ob.offsets) for ob in obs], dtype=np.int64))
        self._n = robot.n
        M = len(self.labels)
        self._buf = (np.empty((M, robot.n)), np.empty(M), np.empty(M), np.empty(M, dtype=np.int64))
        self._labels_for: dict[bytes, tuple[str, ...]] = {}

    def rows(self, ctx: SafetyContext) -> Rows:
        """Every hard row that some torque in the box could violate (module docstring)."""
        if not self.sets:
            return self._empty
        n, rs = self._n, ctx.robot
        A, a, h, idx = self._buf
        t, qd_max, qd_lam, q_lo, q_hi, g, lam, keep, radii, margin, N, O, nf = self._args
        k = hard_rows(rs.q, rs.qd, ctx.Minv, ctx.qdd0, rs.cap_pos, rs.cap_vel, rs.cap_jac, rs.cap_dJdq, t, qd_max,
                      qd_lam, q_lo, q_hi, g, lam, keep, radii, margin, N, O, nf, A, a, h, idx)
        key = idx[:k].tobytes()
        labels = self._labels_for.get(key)
        if labels is None:  # the kept rows change rarely: one tuple per set of kept rows
            labels = self._labels_for[key] = tuple(self.labels[i] for i in idx[:k])
        return trusted(Rows, A=A[:k].copy(), a=a[:k].copy(), labels=labels, equality=False, info={"h": h[:k].copy()})

    def accel_bounds(self, ctx: SafetyContext, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``lo <= q̈ <= hi`` allowed by the joint rows (``±inf`` without any)."""
        lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        for box in self.boxes:
            l, u = box.accel_bounds(ctx)
            lo, hi = np.maximum(lo, l), np.minimum(hi, u)
        return lo, hi
