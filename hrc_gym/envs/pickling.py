"""PicklableRenderer: pickling and deep-copying of a Gymnasium ``MujocoEnv``.

``MjModel``/``MjData`` pickle; the renderer does not once it has opened an OpenGL context.
The mixin drops it and rebuilds it, unopened, with the same camera and frame size, so a
pickled or deep-copied env (``copy.deepcopy``, ``SubprocVecEnv``, ``env.spec`` copies)
continues exactly as the original: same observations, rewards and ``info``.
"""
from __future__ import annotations

from typing import Any


class PicklableRenderer:
    """Mixin for a ``MujocoEnv`` subclass (listed before ``MujocoEnv``)."""

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        r = state.pop("mujoco_renderer")
        state["_renderer_args"] = (r.default_cam_config, r.width, r.height, r.max_geom, r.camera_id, r._vopt)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

        cam, width, height, max_geom, camera_id, vopt = state.pop("_renderer_args")
        self.__dict__.update(state)
        self.mujoco_renderer = MujocoRenderer(self.model, self.data, cam, width, height, max_geom, camera_id, None, vopt)
