"""A MuJoCo-free stand-in env: reports the measurement dict the filters read, records the
torque it receives."""
from __future__ import annotations

import gymnasium as gym
import numpy as np

Q0 = np.array([-0.3007, -1.7129, 1.8115, -1.6694, -1.5708, -1.8715])


class StubEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, hand_pos=(2.0, 2.0, 2.0), hand_vel=(0.0, 0.0, 0.0), qd=None, q=None):
        high = np.array([150, 150, 150, 28, 28, 28], dtype=np.float32)  # float32 bounds: no precision warning
        self.action_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (1,))
        self.hand_pos, self.hand_vel = np.array(hand_pos, float), np.array(hand_vel, float)
        self.q = Q0.copy() if q is None else np.asarray(q, float)
        self.qd = np.zeros(6) if qd is None else np.asarray(qd, float)
        self.received: list[np.ndarray] = []

    def _info(self):
        return {
            "q": self.q.copy(),
            "qd": self.qd.copy(),
            "q_fingers": np.zeros(2),
            "qd_fingers": np.zeros(2),
            "F_h": np.zeros(3),
            "T_h": np.zeros(3),
            "hand_pos": self.hand_pos.copy(),
            "hand_vel": self.hand_vel.copy(),
            "hand_acc": np.zeros(3),
        }

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1), self._info()

    def step(self, action):
        self.received.append(np.array(action, dtype=float))
        return np.zeros(1), 0.0, False, False, self._info()
