"""Benchmark: the filtered step (the hot path), per component and per QP solver.

    python baselines/bench_filter.py [--episodes 3] [--steps 300] [--runs 3] [--cpu -1|N] [--dump-qps]
                                     [--pipeline-rounds 3]

Scenario: Track-v0 with the EE sweeping 0.5 m in 1 s through a stopped hand, then a hand
approaching the wrist (rows active on ~40% of the steps), the unified task controller as
nominal, the TV-ZCBF filter with the paper objective (eq. 30).

* **In the env loop**, for each solver: filter time p50/p90/p99 (µs) and its parts
  (model = RobotModel + SafetyContext, shared with the controller as on a robot; rows = T_s;
  solve = eq. 30 incl. verification), filter-only steps/s (1 / mean filter time), the
  filtered loop's steps/s next to the bare env (same torques, no filter) and the share of
  steps that called the QP backend (the rest are certified by stage 0 of the QP layer).
* **Repeated runs** of the default solver (``--runs``, default 3) on the same states:
  p99 per run and the p99 of each step's minimum over the runs (what the filter itself
  reproduces; an interruption rarely hits the same step twice).
* **Machine**: interruptions a spin loop sees on the pinned CPU (rate, length), and the
  probability that they hit a window as long as the filter's p50.
* **Reference workload**: a fixed computation whose p50 is the default filter's, timed in
  the same loop after each env step. Its p99/p50 is what the machine (VM jitter, caches
  evicted by the simulator) does to a workload that never changes; read the filter's p99
  against it.
* **Pipeline vs Pusher-v5** (``--pipeline-rounds``): steps/s of the whole loop (controller
  + filter + env) for tvzcbf and ssm with DAQP and Clarabel and method I, each round next to
  Gymnasium's Pusher-v5 with random actions in the same process (the ratio is what compares
  across machines), and the controller's own time per call.
* **Filter alone on recorded states** (``SafetyFilter.filter_torque``, no env in the timed
  loop, nothing shared): objective ``paper`` (the recorded controller steps) and ``task``
  (an arbitrary nominal torque, e.g. an RL policy); p99 per pass and of each state's
  minimum over the passes.

The process is pinned to one CPU (``--cpu``, default the last allowed one; ``-1`` = no
pinning): the target is "on one core", and on a 2-vCPU VM the first core also takes the
interrupts. Writes ``baselines/results/bench_filter.json`` and ``.md``; ``--dump-qps``
also writes the active-row QPs to ``baselines/results/qp_samples.npz`` for bench_solvers.py.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import hrc_gym  # noqa: F401
from hrc_gym.control.trajectory import Waypoint, WaypointTrajectory
from hrc_gym.control.unified import UnifiedTaskController
from hrc_gym.envs.track import HOME_EE
from hrc_gym.safety.qp import DEFAULT_SOLVER, SOLVERS
from hrc_gym.safety.qp.samples import save_samples

RESULTS = Path(__file__).parent / "results"
PARTS = ("filter_time_model", "filter_time_rows", "filter_time_solve", "filter_time")


def scenarios():
    a, b = HOME_EE + [0, -0.25, 0], HOME_EE + [0, 0.25, 0]
    sweep = WaypointTrajectory([Waypoint(0.0, a), Waypoint(0.5, a), Waypoint(1.5, b), Waypoint(3.0, b)])
    yield dict(trajectory=sweep, human=("still", {"position": [0.45, 0.15, 0.40]}), hand_start=[0.45, 0.15, 0.40])
    yield dict(human=("approach", {"link": "wrist_2", "speed": 0.4, "start_time": 0.5}))


def episodes(episodes, filter_name=None, solver=None):
    """Yield ``(env, controller, seed)`` for every scenario and episode."""
    for sc in scenarios():
        for ep in range(episodes):
            ctrl = UnifiedTaskController(solver=solver)
            kw = {} if filter_name is None else {"safety_filter": filter_name,
                                                 "filter_kwargs": {"controller": ctrl, "solver": solver, "record_timing": True}}
            yield gym.make("hrc_gym/Track-v0", **kw, **sc), ctrl, ep


def percentiles(times) -> dict:
    t = np.asarray(times) * 1e6
    return {"p50_us": float(np.percentile(t, 50)), "p90_us": float(np.percentile(t, 90)), "p99_us": float(np.percentile(t, 99))}


def in_loop(filter_name, solver, n_episodes, steps, problems=None):
    rec = {k: [] for k in PARTS}
    stages, by_stage, n, wall, taus = {}, {}, 0, 0.0, []
    _warm_up(filter_name, solver)
    for env, ctrl, seed in episodes(n_episodes, filter_name, solver):
        _, info = env.reset(seed=seed)
        t0 = time.perf_counter()
        for _ in range(steps):
            _, _, _, _, info = env.step(ctrl(info))
            for k in rec:
                rec[k].append(info[k])
            taus.append(info["tau"])
            stages[info["filter_stage"]] = stages.get(info["filter_stage"], 0) + 1
            by_stage.setdefault(info["filter_stage"], []).append(info["filter_time"])
            if problems is not None and info["filter_active"]:
                problems.append(_filter(env).last_problem)
        wall += time.perf_counter() - t0
        n += steps
        env.close()
    out = {k: percentiles(v) for k, v in rec.items()}
    out["filter_only_steps_per_s"] = float(1.0 / np.mean(rec["filter_time"]))
    out["filtered_loop_steps_per_s"] = n / wall
    out["stages"] = stages
    out["filter_time_by_stage"] = {k: percentiles(v) for k, v in by_stage.items()}
    out["backend_share"] = sum(v for k, v in stages.items() if k in ("solver", "relaxed", "fallback")) / n
    out["_per_step"] = (np.asarray(rec["filter_time"]), np.asarray(taus))  # for repeated(); not saved
    return out


def repeated(first, filter_name, solver, n_episodes, steps, runs):
    """The in-loop scenario ``runs`` times in all (``first`` is run 1). The runs see the same
    states (checked: identical torques), so each step's minimum over the runs is its
    reproducible cost: an interruption of the machine rarely hits the same step twice.
    Returns the p99 of every run and the p99 over steps of the per-step minimum."""
    times, taus = [first["_per_step"][0]], first["_per_step"][1]
    for _ in range(runs - 1):
        t, u = in_loop(filter_name, solver, n_episodes, steps)["_per_step"]
        if not np.array_equal(u, taus):
            raise RuntimeError("repeated in-loop runs saw different states: not deterministic")
        times.append(t)
    t = np.asarray(times) * 1e6
    return {"runs": runs, "p99_per_run_us": [float(np.percentile(r, 99)) for r in t],
            "p50_per_run_us": [float(np.percentile(r, 50)) for r in t],
            "per_step_min": percentiles(t.min(axis=0) * 1e-6)}


def interruptions(seconds=1.0, threshold_us=3.0):
    """What the pinned CPU does to any workload: a spin loop reading the clock for
    ``seconds``; every gap above ``threshold_us`` is time the process did not run (timer
    ticks, hypervisor exits, other tasks). Rate (1/s) and gap size percentiles (µs)."""
    clock, gaps = time.perf_counter_ns, []
    end = clock() + int(seconds * 1e9)
    last = clock()
    while last < end:
        now = clock()
        if now - last > threshold_us * 1e3:
            gaps.append(now - last)
        last = now
    g = np.asarray(gaps, dtype=float) / 1e3 if gaps else np.zeros(1)
    return {"threshold_us": threshold_us, "per_s": len(gaps) / seconds,
            **{f"gap_p{q}_us": float(np.percentile(g, q)) for q in (50, 90, 99)}, "gap_max_us": float(g.max())}


def _warm_up(filter_name, solver, steps=50):
    """One short untimed episode: loads the compiled kernels and the solver (first calls)."""
    env, ctrl, seed = next(episodes(1, filter_name, solver))
    _, info = env.reset(seed=seed)
    for _ in range(steps):
        _, _, _, _, info = env.step(ctrl(info))
    env.close()


def bare(n_episodes, steps, after_step=None):
    """Bare env steps/s on recorded torques (same torques, no filter). With ``after_step``,
    that function is timed after every env step instead (not counted in the steps/s)."""
    n, wall, extra = 0, 0.0, []
    for env, ctrl, seed in episodes(n_episodes):
        _, info = env.reset(seed=seed)
        torques = []
        for _ in range(steps):
            tau = ctrl(info)
            torques.append(tau)
            _, _, _, _, info = env.step(tau)
        env.reset(seed=seed)
        t0 = time.perf_counter()
        for tau in torques:
            env.step(tau)
            if after_step is not None:
                t1 = time.perf_counter()
                after_step()
                extra.append(time.perf_counter() - t1)
        wall += time.perf_counter() - t0 - sum(extra[-steps:]) * (after_step is not None)
        n += steps
        env.close()
    return n / wall, extra


def reference_workload(target_s: float, n_episodes: int, steps: int):
    """Times of a fixed computation (6x6 solves on fixed data) timed after each env step,
    its repeat count calibrated in that same loop so that its p50 is ``target_s``."""
    rng = np.random.default_rng(0)
    M = rng.normal(size=(6, 6)) + 6 * np.eye(6)
    b = rng.normal(size=6)
    k = 10
    for _ in range(2):  # calibrate (twice: the in-loop cost per repeat is not constant)
        _, times = bare(1, steps, lambda: [np.linalg.solve(M, b) for _ in range(k)])
        k = max(1, round(k * target_s / np.percentile(times, 50)))
    return bare(n_episodes, steps, lambda: [np.linalg.solve(M, b) for _ in range(k)])[1]


def record(n_episodes, steps):
    """Inputs of every filter step of the in-loop scenario: ``(info, τ_nom, ControllerStep)``."""
    records = []
    for env, ctrl, seed in episodes(n_episodes, "tvzcbf"):
        _, info = env.reset(seed=seed)
        for _ in range(steps):
            tau = ctrl(info)
            records.append((dict(info), tau, ctrl.last))
            _, _, _, _, info = env.step(tau)
        env.close()
    return records


def replay(records, solver, objective, repeats=3):
    """The filter alone (``SafetyFilter.filter_torque``) on recorded states: no env in the
    timed loop, nothing shared with the controller; ``repeats`` passes, times pooled."""
    stub = _Recorded()
    filt = _filter(gym.make("hrc_gym/Track-v0", safety_filter="tvzcbf",
                            filter_kwargs={"solver": solver, "objective": objective, "controller": stub,
                                                           "record_timing": True}))
    times = {k: [] for k in PARTS}
    p99, passes = [], []
    for i in range(repeats + 1):  # pass 0 warms up (first calls) and is not counted
        filt.reset(seed=0)
        run = []
        for info, tau, last in records:
            stub.last = last
            filt.robot.forget()  # nothing shared: the model is evaluated by the filter
            run.append(filt.filter_torque(tau, info))
        if i:
            passes.append([f["filter_time"] for f in run])
            p99.append(float(np.percentile(passes[-1], 99) * 1e6))
            for k in times:
                times[k].extend(f[k] for f in run)
    out = {k: percentiles(v) for k, v in times.items()}
    out["filter_only_steps_per_s"] = float(1.0 / np.mean(times["filter_time"]))
    out["p99_per_pass_us"] = p99
    out["per_state_min"] = percentiles(np.min(passes, axis=0))  # each state's minimum over the passes
    return out


class _Recorded(UnifiedTaskController):
    """Stands in for the controller: serves the recorded ``ControllerStep`` (objective "paper")."""

    def __init__(self):  # noqa: D107 - no controller state: only .robot and .last are read
        from hrc_gym.robot import RobotModel

        self.robot, self.last = RobotModel(), None

    def reset(self):
        pass


def _filter(env):
    while not hasattr(env, "last_problem"):
        env = env.env
    return env


def _pusher_steps(n: int) -> float:
    """Gymnasium's Pusher-v5 with random actions (the issue's reference): steps/s over ``n`` steps."""
    env = gym.make("Pusher-v5")
    env.reset(seed=0)
    env.action_space.seed(0)
    t0 = time.perf_counter()
    for _ in range(n):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    rate = n / (time.perf_counter() - t0)
    env.close()
    return rate


def _pipeline_steps(filter_name, solver, n_episodes, steps):
    """The paper's pipeline (controller + filter + env): steps/s and the controller's time per call."""
    n, wall, ctrl_t = 0, 0.0, []
    for env, ctrl, seed in episodes(n_episodes, filter_name, solver):
        _, info = env.reset(seed=seed)
        t0 = time.perf_counter()
        for _ in range(steps):
            t1 = time.perf_counter()
            tau = ctrl(info)
            ctrl_t.append(time.perf_counter() - t1)
            _, _, _, _, info = env.step(tau)
        wall += time.perf_counter() - t0
        n += steps
        env.close()
    return n / wall, ctrl_t


def pipeline_vs_pusher(n_episodes, steps, rounds=3):
    """Interleaved rounds in this process: Pusher-v5 (random actions), then the pipeline with
    every filter x solver; per round the pipeline's steps/s over Pusher's. Medians and ranges."""
    cases = [("tvzcbf", "daqp"), ("tvzcbf", "clarabel"), ("ssm", "daqp"), ("ssm", "clarabel"), ("none", None)]
    for f, s in cases:
        _warm_up(f, s)
    pusher, rate, ratio, ctrl_t = [], {c: [] for c in cases}, {c: [] for c in cases}, {c: [] for c in cases}
    for _ in range(rounds):
        pusher.append(_pusher_steps(2 * n_episodes * steps))
        for c in cases:
            r, t = _pipeline_steps(*c, n_episodes, steps)
            rate[c].append(r)
            ratio[c].append(r / pusher[-1])
            ctrl_t[c].extend(t)
    med = lambda v: {"median": float(np.median(v)), "min": float(np.min(v)), "max": float(np.max(v))}  # noqa: E731
    return {"pusher_steps_per_s": med(pusher), "rounds": rounds,
            "pipeline": {f"{f}, {s or '-'}": {"steps_per_s": med(rate[(f, s)]), "x_pusher": med(ratio[(f, s)]),
                                              "controller": percentiles(ctrl_t[(f, s)])} for f, s in cases}}


def pin_cpu(cpu: int) -> int | None:
    if cpu == -1 or not hasattr(os, "sched_setaffinity"):
        return None
    cpu = max(os.sched_getaffinity(0)) if cpu is None else cpu
    os.sched_setaffinity(0, {cpu})
    return cpu


def _row(name, r):
    f = lambda k: f"{r[k]['p50_us']:.0f}/{r[k]['p99_us']:.0f}"  # noqa: E731
    ft = r["filter_time"]
    return (f"| {name} | {f('filter_time_model')} | {f('filter_time_rows')} | {f('filter_time_solve')} | "
            f"{ft['p50_us']:.0f}/{ft['p90_us']:.0f}/{ft['p99_us']:.0f} | {r['filter_only_steps_per_s']:.0f} |")


def report(res) -> str:
    lines = [f"CPU: {res['cpu']}; bare env {res['bare_env_steps_per_s']:.0f} steps/s", "",
             "In the env loop (paper objective; model shared with the controller):", "",
             "| solver | model p50/p99 µs | rows p50/p99 | solve p50/p99 | filter p50/p90/p99 | filter steps/s | loop steps/s | loop/bare | backend calls |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in {**res["solvers"], "none (method I)": res["no_filter"]}.items():
        lines.append(_row(name, r) + f" {r['filtered_loop_steps_per_s']:.0f} | "
                     f"{r['filtered_loop_steps_per_s'] / res['bare_env_steps_per_s']:.2f} | {100 * r['backend_share']:.1f}% |")
    d = res["solvers"][DEFAULT_SOLVER]
    lines += ["", f"Default ({DEFAULT_SOLVER}) by QP stage (``info['filter_stage']``): " + "; ".join(
        f"{k} {d['stages'][k]} steps, {v['p50_us']:.0f}/{v['p90_us']:.0f}/{v['p99_us']:.0f} µs"
        for k, v in d["filter_time_by_stage"].items())]
    rp, mc = res["repeated"], res["machine"]
    lines += ["", f"Default, {rp['runs']} in-loop runs on the same states: filter p99 per run "
              + ", ".join(f"{v:.0f}" for v in rp["p99_per_run_us"]) + " µs; per-step minimum over the runs "
              f"p50/p90/p99 {rp['per_step_min']['p50_us']:.0f}/{rp['per_step_min']['p90_us']:.0f}/{rp['per_step_min']['p99_us']:.0f} µs",
              "", f"Machine (spin loop on the pinned CPU, 1 s): {mc['per_s']:.0f} interruptions/s longer than "
              f"{mc['threshold_us']:.0f} µs, their length p50/p90/p99/max {mc['gap_p50_us']:.0f}/{mc['gap_p90_us']:.0f}/"
              f"{mc['gap_p99_us']:.0f}/{mc['gap_max_us']:.0f} µs: a window as long as the default filter's p50 is hit "
              f"{100 * (1 - np.exp(-mc['per_s'] * d['filter_time']['p50_us'] * 1e-6)):.1f}% of the time"]
    ref = res["reference_workload"]
    lines += ["", f"Reference workload (fixed computation, p50 = the default filter's, timed after each env step): "
              f"p50/p90/p99 {ref['p50_us']:.0f}/{ref['p90_us']:.0f}/{ref['p99_us']:.0f} µs, p99/p50 {ref['p99_us'] / ref['p50_us']:.2f} "
              f"(default filter: {res['default_p99_over_p50']:.2f})", "",
              "Filter alone on recorded states (no env in the timed loop, nothing shared):", "",
              "| solver, objective | model p50/p99 µs | rows p50/p99 | solve p50/p99 | filter p50/p90/p99 (pooled) | filter steps/s | p99 per pass | per-state min p50/p99 |",
              "|---|---|---|---|---|---|---|---|"]
    for name, r in res["replay"].items():
        mn = r["per_state_min"]
        lines.append(_row(name, r) + " " + ", ".join(f"{v:.0f}" for v in r["p99_per_pass_us"]) + f" | {mn['p50_us']:.0f}/{mn['p99_us']:.0f} |")
    pp = res.get("pipeline")
    if pp:
        lines += ["", f"The paper's pipeline (UnifiedTaskController + filter + env) against Gymnasium's Pusher-v5 "
                  f"(random actions, {pp['pusher_steps_per_s']['median']:.0f} steps/s), {pp['rounds']} interleaved rounds, "
                  "median [min-max]:", "",
                  "| filter, solver | steps/s | x Pusher-v5 | controller p50/p90/p99 µs |", "|---|---|---|---|"]
        for name, r in pp["pipeline"].items():
            c, x, v = r["controller"], r["x_pusher"], r["steps_per_s"]
            lines.append(f"| {name} | {v['median']:.0f} | {x['median']:.3f} [{x['min']:.3f}-{x['max']:.3f}] | "
                         f"{c['p50_us']:.0f}/{c['p90_us']:.0f}/{c['p99_us']:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--cpu", type=int, default=None, help="CPU to pin to (default: the last allowed; -1: none)")
    ap.add_argument("--runs", type=int, default=3, help="in-loop runs of the default solver (per-step minimum)")
    ap.add_argument("--dump-qps", action="store_true")
    ap.add_argument("--solvers", nargs="+", default=None, help="in-loop solvers (default: every installed one)")
    ap.add_argument("--pipeline-rounds", type=int, default=3, help="rounds of the pipeline vs Pusher-v5 (0: skip)")
    args = ap.parse_args()
    res = {"cpu": pin_cpu(args.cpu), "solvers": {}}
    problems = [] if args.dump_qps else None
    order = [DEFAULT_SOLVER] + [s for s in (args.solvers or SOLVERS) if s != DEFAULT_SOLVER]
    for solver in order:
        res["solvers"][solver] = in_loop("tvzcbf", solver, args.episodes, args.steps, problems if solver == DEFAULT_SOLVER else None)
    res["no_filter"] = in_loop("none", None, args.episodes, args.steps)
    res["repeated"] = repeated(res["solvers"][DEFAULT_SOLVER], "tvzcbf", DEFAULT_SOLVER, args.episodes, args.steps, args.runs)
    for r in (*res["solvers"].values(), res["no_filter"]):
        r.pop("_per_step")
    res["machine"] = interruptions()
    default = res["solvers"][DEFAULT_SOLVER]["filter_time"]
    res["bare_env_steps_per_s"] = bare(args.episodes, args.steps)[0]
    res["reference_workload"] = percentiles(reference_workload(default["p50_us"] * 1e-6, args.episodes, args.steps))
    res["default_p99_over_p50"] = default["p99_us"] / default["p50_us"]
    records = record(args.episodes, args.steps)
    res["replay"] = {f"{s}, {o}": replay(records, s, o) for s in (DEFAULT_SOLVER, "clarabel") for o in ("paper", "task")}
    if args.pipeline_rounds:
        res["pipeline"] = pipeline_vs_pusher(args.episodes, args.steps, args.pipeline_rounds)
    text = report(res)
    print(text)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_filter.json").write_text(json.dumps(res, indent=2))
    (RESULTS / "bench_filter.md").write_text(text)
    if problems:
        save_samples(RESULTS / "qp_samples.npz", problems)
        print(f"wrote {len(problems)} active-row QPs to {RESULTS / 'qp_samples.npz'}")


if __name__ == "__main__":
    main()
