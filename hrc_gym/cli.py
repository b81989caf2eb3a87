"""The ``hrc-gym`` command.

  hrc-gym bench             every scenario x {tvzcbf, ssm, none} x 2 seeds: table, JSON/CSV, figures
  hrc-gym render SCENARIO   an MP4 (or GIF) of one episode, headless
  hrc-gym demo              a short scripted Track-v0 rollout ending in a hand-robot contact
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


def _bench(args: argparse.Namespace) -> int:
    from hrc_gym import bench

    out = Path(args.out)
    results = bench.run_bench(args.scenarios, args.filters, range(args.seeds), jobs=args.jobs, max_steps=args.max_steps)
    paths = bench.write_outputs(results, out)
    print(bench.format_table(bench.summary_rows(results)))
    figs = [] if args.no_figures else bench.write_figures(results, out)
    print(f"\nper-episode metrics: {paths['json']} and {paths['csv']}; table: {paths['summary']}")
    for f in figs:
        print(f"figure: {f}")
    return 0


def _render(args: argparse.Namespace) -> int:
    import imageio.v2 as imageio

    from hrc_gym import bench

    env_id = bench.resolve_scenario(args.scenario)
    _, metrics, frames = bench.run_episode(env_id, args.filter, args.seed, max_steps=args.steps, render=True)
    out = Path(args.out or f"results/{bench.SHORT[env_id].lower()}_{args.filter}.mp4")
    out.parent.mkdir(parents=True, exist_ok=True)
    fps = 25  # every 4th 10 ms control step: real time
    if out.suffix == ".gif":
        imageio.mimsave(out, frames, duration=1.0 / fps)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=8)
    print(f"{len(frames)} frames -> {out}; peak contact force {metrics['peak_contact_force']:.1f} N, cost steps {metrics['cost_steps']:.0f}")
    return 0


def _demo(args: argparse.Namespace) -> int:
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
    import imageio.v2 as imageio

    imageio.imwrite(out, frame)
    print(f"peak contact force {peak:.1f} N; image written to {out}")
    env.close()
    return 0


def build_parser() -> argparse.ArgumentParser:
    from hrc_gym.bench import DEFAULT_FILTERS, SHORT, default_jobs
    from hrc_gym.wrappers import FILTERS

    p = argparse.ArgumentParser(prog="hrc-gym", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("bench", help="scenarios x filters x seeds: metrics table, JSON/CSV, figures")
    b.add_argument("--scenarios", nargs="+", default=list(SHORT.values()), help=f"default: all ({', '.join(SHORT.values())})")
    b.add_argument("--filters", nargs="+", default=list(DEFAULT_FILTERS), choices=sorted(FILTERS))
    b.add_argument("--seeds", type=int, default=2, help="seeds 0..N-1 per (scenario, filter) (default 2)")
    b.add_argument("--jobs", type=int, default=default_jobs(), help="worker processes (default: cores, max 4)")
    b.add_argument("--max-steps", type=int, default=None, help="cap episode length (default: the scenario's)")
    b.add_argument("--out", default="results/bench", help="output folder (default results/bench)")
    b.add_argument("--no-figures", action="store_true")
    b.set_defaults(func=_bench)
    r = sub.add_parser("render", help="an MP4/GIF of one episode (headless, MUJOCO_GL=egl)")
    r.add_argument("scenario", help=f"one of {', '.join(SHORT.values())}")
    r.add_argument("--filter", default="tvzcbf", choices=sorted(FILTERS))
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--steps", type=int, default=None, help="control steps (default: the whole episode)")
    r.add_argument("--out", default=None, help="file .mp4 or .gif (default results/<scenario>_<filter>.mp4)")
    r.set_defaults(func=_render)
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
