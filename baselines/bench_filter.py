"""Benchmark: the filtered step (the hot path), per component and per QP solver.

    python baselines/bench_filter.py [--episodes 2] [--steps 300] [--dump-qps]

Scenario: Track-v0 with the EE sweeping 0.5 m in 1 s through a stopped hand, then a
hand approaching the wrist (rows active on many steps), the unified task controller as
nominal, the TV-ZCBF filter with the paper objective (eq. 30). Reports, for each solver,
filter time p50/p99 (µs) of its parts (model = RobotModel + SafetyContext, rows = T_s,
solve = eq. 30 incl. verification), filter-only steps/s (1 / mean filter time), and the
whole filtered loop's steps/s next to the bare env (same torques, no filter) measured in
the same run. Writes baselines/results/bench_filter.json; ``--dump-qps`` also writes the
real QPs to baselines/results/qp_samples.npz for bench_solvers.py.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import hrc_gym  # noqa: F401
from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.envs.track import HOME_EE
from hrc_gym.safety.qp import SOLVERS, save_samples

RESULTS = Path(__file__).parent / "results"


def scenarios():
    a, b = HOME_EE + [0, -0.25, 0], HOME_EE + [0, 0.25, 0]
    sweep = WaypointTrajectory([Waypoint(0.0, a), Waypoint(0.5, a), Waypoint(1.5, b), Waypoint(3.0, b)])
    yield dict(trajectory=sweep, human=("still", {"position": [0.45, 0.15, 0.40]}), hand_start=[0.45, 0.15, 0.40])
    yield dict(human=("approach", {"link": "wrist_2", "speed": 0.4, "start_time": 0.5}))


def run(filter_name, solver, episodes, steps, problems=None):
    rec = {k: [] for k in ("filter_time_model", "filter_time_rows", "filter_time_solve", "filter_time")}
    statuses, n, wall = {}, 0, 0.0
    for sc in scenarios():
        for ep in range(episodes):
            ctrl = UnifiedTaskController(solver=solver)
            env = gym.make("hrc_gym/Track-v0", safety_filter=filter_name, filter_kwargs={"controller": ctrl, "solver": solver}, **sc)
            _, info = env.reset(seed=ep)
            t0 = time.perf_counter()
            for _ in range(steps):
                _, _, _, _, info = env.step(ctrl(info))
                for k in rec:
                    rec[k].append(info[k])
                statuses[info["filter_status"]] = statuses.get(info["filter_status"], 0) + 1
                if problems is not None and info["filter_active"]:
                    problems.append(_filter(env).last_problem)
            wall += time.perf_counter() - t0
            n += steps
            env.close()
    out = {k: {"p50_us": float(np.percentile(v, 50) * 1e6), "p99_us": float(np.percentile(v, 99) * 1e6)} for k, v in rec.items()}
    out["filter_only_steps_per_s"] = float(1.0 / np.mean(rec["filter_time"]))
    out["filtered_loop_steps_per_s"] = n / wall
    out["statuses"] = statuses
    return out


def replay(solver, episodes, steps):
    """The filter alone (``SafetyFilter.filter_torque``) on recorded states: no env in the
    timed loop, so the numbers are the hot path itself."""
    records = []
    for sc in scenarios():
        for ep in range(episodes):
            ctrl = UnifiedTaskController(solver=solver)
            env = gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"controller": ctrl, "solver": solver}, **sc)
            _, info = env.reset(seed=ep)
            for _ in range(steps):
                tau = ctrl(info)
                records.append((dict(info), tau))
                _, _, _, _, info = env.step(tau)
            env.close()
    filt = _filter(gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf", filter_kwargs={"solver": solver, "objective": "task"}))
    filt.reset(seed=0)
    times = {k: [] for k in ("filter_time_model", "filter_time_rows", "filter_time_solve", "filter_time")}
    for info, tau in records:
        f = filt.filter_torque(tau, info)
        for k in times:
            times[k].append(f[k])
    out = {k: {"p50_us": float(np.percentile(v, 50) * 1e6), "p99_us": float(np.percentile(v, 99) * 1e6)} for k, v in times.items()}
    out["filter_only_steps_per_s"] = float(1.0 / np.mean(times["filter_time"]))
    return out


def _filter(env):
    while not hasattr(env, "last_problem"):
        env = env.env
    return env


def bare(episodes, steps):
    n, wall = 0, 0.0
    for sc in scenarios():
        for ep in range(episodes):
            ctrl = UnifiedTaskController()
            env = gym.make("hrc_gym/Track-v0", **sc)
            _, info = env.reset(seed=ep)
            torques = []
            for _ in range(steps):
                tau = ctrl(info)
                torques.append(tau)
                _, _, _, _, info = env.step(tau)
            env.reset(seed=ep)
            t0 = time.perf_counter()
            for tau in torques:
                env.step(tau)
            wall += time.perf_counter() - t0
            n += steps
            env.close()
    return n / wall


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--dump-qps", action="store_true")
    args = ap.parse_args()
    results = {"bare_env_steps_per_s": bare(args.episodes, args.steps), "solvers": {}}
    problems = [] if args.dump_qps else None
    for solver in SOLVERS:
        results["solvers"][solver] = run("tvzcbf", solver, args.episodes, args.steps, problems if solver == SOLVERS[0] else None)
    results["no_filter"] = run("none", None, args.episodes, args.steps)
    results["replay_task_objective"] = {s: replay(s, args.episodes, args.steps) for s in ("daqp", "clarabel")}
    print(f"bare env: {results['bare_env_steps_per_s']:.0f} steps/s")
    print(f"{'solver':24s} {'model p50/p99':>15s} {'rows p50/p99':>14s} {'solve p50/p99':>15s} {'filter p50/p99':>16s} {'filter/s':>9s} {'loop/s':>7s} {'loop/bare':>9s}")
    for name, r in {**results["solvers"], "none (method I)": results["no_filter"]}.items():
        f = lambda k: f"{r[k]['p50_us']:.0f}/{r[k]['p99_us']:.0f}"  # noqa: E731
        print(
            f"{name:24s} {f('filter_time_model'):>15s} {f('filter_time_rows'):>14s} {f('filter_time_solve'):>15s} {f('filter_time'):>16s} "
            f"{r['filter_only_steps_per_s']:9.0f} {r['filtered_loop_steps_per_s']:7.0f} {r['filtered_loop_steps_per_s'] / results['bare_env_steps_per_s']:9.2f}"
        )
    print("filter alone on recorded states (objective='task'), no env in the loop:")
    for name, r in results["replay_task_objective"].items():
        f = lambda k: f"{r[k]['p50_us']:.0f}/{r[k]['p99_us']:.0f}"  # noqa: E731
        print(f"{name:24s} {f('filter_time_model'):>15s} {f('filter_time_rows'):>14s} {f('filter_time_solve'):>15s} {f('filter_time'):>16s} {r['filter_only_steps_per_s']:9.0f}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_filter.json").write_text(json.dumps(results, indent=2))
    if problems:
        save_samples(RESULTS / "qp_samples.npz", problems)
        print(f"wrote {len(problems)} active-row QPs to {RESULTS / 'qp_samples.npz'}")


if __name__ == "__main__":
    main()
