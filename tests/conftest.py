import os

# Headless rendering for the render tests (EGL works on machines without a display).
os.environ.setdefault("MUJOCO_GL", "egl")
