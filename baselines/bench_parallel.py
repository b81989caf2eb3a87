"""Scale-out of ``hrc-gym bench`` episodes: serial vs ``process`` (N) vs local ``ray`` (N).

    python baselines/bench_parallel.py [--workers 2] [--rounds 2] [--max-steps 600 | 0 for whole episodes] [--out F]

One sweep (4 scenarios x {tvzcbf, ssm, none} x 1 seed) per backend, in interleaved rounds,
each from a cold start (a new pool / a new local Ray, as ``hrc-gym bench`` does). Per run:
the wall time, and each worker's CPU time at the end of its last job (including its start-up:
imports, compiled kernels loaded, Ray's worker boot). ``speedup_wall`` = serial wall / wall;
``speedup_cpu_bound`` = serial CPU / the busiest worker's CPU — the wall speedup with one free
core per worker. On a shared VM the two differ: Linux's autogroup scheduler shares the CPU
between sessions, so a session's N workers get one session's share when other sessions are
busy. Writes baselines/results/parallel_scaling.json.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from hrc_gym import bench
from hrc_gym.parallel import run_jobs


def timed_job(task):
    """``bench._job`` plus this worker's pid and total CPU time when the job ends."""
    t0 = time.perf_counter()
    _, metrics = bench._job(task)
    return {"pid": os.getpid(), "cpu_total": time.process_time(), "wall": time.perf_counter() - t0,
            "steps": metrics["steps"]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--max-steps", type=int, default=600, help="cap per episode (0: whole episodes)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "parallel_scaling.json"))
    args = ap.parse_args()
    import gymnasium as gym

    tasks = [(bench.resolve_scenario(s), f, 0, args.max_steps or None, False) for s in bench.BY_SHORT for f in bench.DEFAULT_FILTERS]
    tasks.sort(key=lambda t: -min(gym.spec(t[0]).max_episode_steps, args.max_steps or 10**9))  # as run_bench: longest first
    runs: dict[str, list] = {"serial": [], "process": [], "ray": []}
    for r in range(args.rounds):
        for backend in runs:
            c0, t0 = time.process_time(), time.perf_counter()
            out = run_jobs(timed_job, tasks, backend=backend, workers=1 if backend == "serial" else args.workers)
            wall, cpu_parent = time.perf_counter() - t0, time.process_time() - c0
            per_worker = {}
            for o in out:
                per_worker[o["pid"]] = max(per_worker.get(o["pid"], 0.0), o["cpu_total"])
            cpu = cpu_parent if backend == "serial" else max(per_worker.values())
            runs[backend].append({"wall_s": wall, "busiest_cpu_s": cpu, "workers_used": len(per_worker),
                                  "job_wall_s": sum(o["wall"] for o in out), "steps": sum(o["steps"] for o in out),
                                  "load_avg": os.getloadavg()[0]})
            print(f"round {r}: {backend:8s} wall {wall:6.1f} s, busiest CPU {cpu:6.1f} s, load {os.getloadavg()[0]:.1f}",
                  flush=True)
    med = {b: {k: float(np.median([x[k] for x in v])) for k in ("wall_s", "busiest_cpu_s")} for b, v in runs.items()}
    summary = {b: {"speedup_wall": med["serial"]["wall_s"] / m["wall_s"],
                   "speedup_cpu_bound": med["serial"]["busiest_cpu_s"] / m["busiest_cpu_s"], **m} for b, m in med.items()}
    res = {"workers": args.workers, "episodes": len(tasks), "max_steps": args.max_steps, "cores": os.cpu_count(),
           "autogroup": Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip()
           if Path("/proc/sys/kernel/sched_autogroup_enabled").exists() else None,
           "runs": runs, "summary": summary}
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=1) + "\n")
    for b, s in summary.items():
        print(f"{b:8s} wall {s['wall_s']:6.1f} s ({s['speedup_wall']:.2f}x)  busiest-worker CPU {s['busiest_cpu_s']:6.1f} s "
              f"({s['speedup_cpu_bound']:.2f}x with a free core per worker)")


if __name__ == "__main__":
    main()
