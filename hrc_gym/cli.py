"""The ``hrc-gym`` command.

Subcommands:
  demo    a short scripted Track-v0 rollout: the hand approaches the gripper and
          touches it; prints distances and contact forces, writes a rendered PNG.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _demo(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    import gymnasium as gym

    import hrc_gym  # noqa: F401
    from hrc_gym.control.computed_torque import ComputedTorqueTracker

    human = ("approach", {"link": args.link, "speed": args.speed, "start_time": 0.5})
    env = gym.make("hrc_gym/Track-v0", human=human, render_mode="rgb_array", width=640, height=480)
    policy = ComputedTorqueTracker()
    _, info = env.reset(seed=args.seed)
    names = env.unwrapped.capsule_names
    print(f"{'t [s]':>6} {'min d [m]':>10} {'nearest':>10} {'contact [N]':>12} {'|F_h| [N]':>10} {'track err [m]':>14}")
    peak, frame = 0.0, None
    for k in range(args.steps):
        _, reward, term, trunc, info = env.step(policy(info))
        peak = max(peak, info["contact_force"])
        if info["contact_force"] > 0 and frame is None:
            frame = env.render()
        if k % 25 == 0 or k == args.steps - 1:
            i = int(np.argmin(info["distances"]))
            print(
                f"{info['time']:6.2f} {info['distances'][i]:10.3f} {names[i]:>10} {info['contact_force']:12.1f} "
                f"{np.linalg.norm(info['F_h']):10.1f} {-reward:14.4f}"
            )
        if term or trunc:
            break
    frame = env.render() if frame is None else frame
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(out, frame)
    print(f"peak contact force {peak:.1f} N; image written to {out}")
    env.close()
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hrc-gym", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="scripted Track-v0 rollout with a hand-robot contact; writes a PNG")
    d.add_argument("--link", default="ee", help="capsule the hand approaches, or ee (default: ee)")
    d.add_argument("--speed", type=float, default=0.3, help="hand approach speed, m/s (default 0.3)")
    d.add_argument("--steps", type=int, default=300, help="control steps of 10 ms (default 300)")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--out", default="results/demo.png", help="image file (default results/demo.png)")
    d.set_defaults(func=_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
