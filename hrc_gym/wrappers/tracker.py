"""HumanTracker: the filter's view of the human, as a motion-capture system reports it.

Default: the true hand state (``info["hand_pos"]``, ``hand_vel``, ``hand_acc``). Options
to measure how perception degrades safety:

* ``latency_steps``: the report is that many control steps old (a camera pipeline;
  the paper's L515 + ArUco tracker runs at ~30 Hz with tens of ms of delay).
* ``position_noise`` / ``velocity_noise`` (m, m/s, standard deviation): white Gaussian
  noise added to the reported position and velocity, seeded.
* ``radius_margin`` (m): inflate the hand sphere (a common perception-uncertainty
  counter-measure).

The reported acceleration is the delayed true one (no noise: differentiated noise is
unusable, a real system would low-pass it).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from hrc_gym.validate import as_float
from hrc_gym.safety.context import HumanSpheres


def _spheres(x) -> np.ndarray:
    """``(S, 3)`` float64 view of a reported hand quantity (one sphere: shape ``(3,)``)."""
    if type(x) is not np.ndarray or x.dtype != np.float64:
        x = np.asarray(x, dtype=np.float64)
    return x.reshape(-1, 3)


class HumanTracker:
    def __init__(
        self,
        r_h: float = 0.05,
        *,
        latency_steps: int = 0,
        position_noise: float = 0.0,
        velocity_noise: float = 0.0,
        radius_margin: float = 0.0,
        seed: int | None = None,
    ):
        if int(latency_steps) != latency_steps or latency_steps < 0:
            raise ValueError(f"latency_steps must be a non-negative integer, got {latency_steps}")
        self.r_h, self.latency_steps = as_float(r_h, "r_h", low=0.0), int(latency_steps)
        self.position_noise = as_float(position_noise, "position_noise", low=0.0)
        self.velocity_noise = as_float(velocity_noise, "velocity_noise", low=0.0)
        self.radius_margin = as_float(radius_margin, "radius_margin", low=0.0)
        self._seed = seed
        self._passthrough = self.ideal and self.radius_margin == 0.0
        self._radii: dict[int, np.ndarray] = {}
        self.reset()

    @property
    def ideal(self) -> bool:
        return self.latency_steps == 0 and self.position_noise == 0 and self.velocity_noise == 0

    def reset(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(self._seed if seed is None else seed)
        self._buffer: deque = deque(maxlen=self.latency_steps + 1)

    def observe(self, info: dict) -> HumanSpheres:
        """Feed the env's measurement of this step; return what the tracker reports."""
        p, v, a = _spheres(info["hand_pos"]), _spheres(info["hand_vel"]), _spheres(info["hand_acc"])
        if self._passthrough:  # the default: the true state, unchanged
            r = self._radii.get(p.shape[0])
            if r is None:
                r = self._radii[p.shape[0]] = np.full(p.shape[0], self.r_h)
                r.flags.writeable = False
            return HumanSpheres.trusted(p, v, a, r)
        self._buffer.append((p, v, a))
        p, v, a = self._buffer[0]  # oldest kept sample: latency_steps old once the buffer is full
        if self.position_noise:
            p = p + self.rng.normal(0.0, self.position_noise, p.shape)
        if self.velocity_noise:
            v = v + self.rng.normal(0.0, self.velocity_noise, v.shape)
        r = np.full(p.shape[0], self.r_h + self.radius_margin)
        return HumanSpheres(p=p, v=v, a=a, r=r)
