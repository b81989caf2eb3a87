"""What a ``relaxed`` TV-ZCBF step does for the user: contacts above ``F_c`` and robot-caused steps
under a random 1.6 m/s hand, by filter status, for a given weight of the task's equality rows in
the relaxed QP (:data:`hrc_gym.safety.qp.relax.EQ_WEIGHT`; ``10`` is the weight before the
equality rows were made to yield first, ``1e-3`` the default).

Every bench scenario (Track, Approach, HandGuide, PickPlace) under ``tvzcbf`` with
``human=("random_reach", {"max_speed": 1.6})`` (the adversarial evaluation's random column), the
paper's controller as nominal (:func:`hrc_gym.bench.run_episode`). Per episode: robot-caused steps
(``cost_robot``) and steps with a robot-attributed contact above ``F_c``
(``contact_force_robot``), each by ``filter_status``; steps with any contact above ``F_c``; peak
robot-attributed and peak contact force; relaxed / fallback / recovering steps; tracking RMSE;
the largest and summed robot-caused approach violation (m/s); the largest EE speed.

    python baselines/relaxed_contacts.py --seeds 0:32 --eq-weight 10 1e-3 --jobs 2

Writes ``baselines/results/relaxed_contacts.{json,md}``. Run from a checkout with
``PYTHONPATH=$PWD`` to measure that checkout's code. The episodes are chaotic (a change of a
relaxed step's torque changes the rest of the episode), so compare sums over many episodes.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent / "results"
SCENARIOS = ("hrc_gym/Track-v0", "hrc_gym/Approach-v0", "hrc_gym/HandGuide-v0", "hrc_gym/PickPlace-v0")
HUMAN = ("random_reach", {"max_speed": 1.6})
STATUSES = ("optimal", "recovering", "relaxed", "fallback")


def _episode(args):
    import hrc_gym.safety.qp.relax as relax
    from hrc_gym.bench import run_episode

    eq_weight, env_id, seed = args
    relax.EQ_WEIGHT = float(eq_weight)  # read at every relaxed solve (this worker process only)
    rec, m, _ = run_episode(env_id, "tvzcbf", seed, human=HUMAN)
    S, F_c = rec["steps"], float(rec["meta"]["F_c"])
    st = S["filter_status"]
    robot = np.asarray(S["cost_robot"]) > 0.5
    f_r, f = np.asarray(S["contact_force_robot"]), np.asarray(S["contact_force"])
    out = {"eq_weight": float(eq_weight), "scenario": env_id.split("/")[1], "seed": int(seed), "steps": int(st.size)}
    for name, mask in (("robot_steps", robot), ("robot_force_over", f_r > F_c), ("force_over", f > F_c)):
        out[name] = {s: int(np.sum(mask & (st == s))) for s in STATUSES} | {"all": int(mask.sum())}
    out |= {"peak_force_robot": float(f_r.max()), "peak_force": float(f.max()),
            "max_violation_robot": float(np.max(S["violation_robot"])),
            "sum_violation_robot": float(np.sum(np.asarray(S["violation_robot"])[robot])),
            "max_ee_speed": float(np.max(np.linalg.norm(S["ee_vel"], axis=1)))}
    for k in ("relaxed_steps", "fallback_steps", "recovering_steps", "unflagged_robot_steps", "tracking_rmse"):
        out[k] = float(m[k])
    return out


def summarize(rows: list[dict]) -> dict:
    """Sums (counts), maxima (forces, speeds) and the mean RMSE over ``rows``."""
    def tot(key, s="all"):
        return int(sum(r[key][s] for r in rows))
    return {
        "episodes": len(rows),
        **{f"robot_steps_{s}": tot("robot_steps", s) for s in ("all", *STATUSES)},
        "robot_force_over": tot("robot_force_over"), "robot_force_over_relaxed": tot("robot_force_over", "relaxed"),
        "force_over": tot("force_over"), "force_over_relaxed": tot("force_over", "relaxed"),
        "peak_force_robot": max(r["peak_force_robot"] for r in rows), "peak_force": max(r["peak_force"] for r in rows),
        "max_violation_robot": max(r["max_violation_robot"] for r in rows),
        "sum_violation_robot": sum(r["sum_violation_robot"] for r in rows),
        "relaxed": int(sum(r["relaxed_steps"] for r in rows)), "fallback": int(sum(r["fallback_steps"] for r in rows)),
        "recovering": int(sum(r["recovering_steps"] for r in rows)),
        "unflagged_robot": int(sum(r["unflagged_robot_steps"] for r in rows)),
        "tracking_rmse": float(np.nanmean([r["tracking_rmse"] for r in rows])),
        "max_ee_speed": max(r["max_ee_speed"] for r in rows),
    }


COLUMNS = (("robot_steps_all", "robot-caused steps", "{:d}"), ("robot_steps_relaxed", "of them relaxed", "{:d}"),
           ("robot_steps_recovering", "recovering", "{:d}"), ("robot_steps_optimal", "optimal", "{:d}"),
           ("robot_force_over", "robot F > F_c", "{:d}"), ("force_over", "any F > F_c", "{:d}"),
           ("peak_force_robot", "peak robot F [N]", "{:.0f}"), ("peak_force", "peak F [N]", "{:.0f}"),
           ("sum_violation_robot", "Σ robot viol [m/s]", "{:.2f}"), ("relaxed", "relaxed", "{:d}"),
           ("fallback", "fallback", "{:d}"), ("recovering", "recovering steps", "{:d}"),
           ("tracking_rmse", "RMSE [m]", "{:.3f}"), ("max_ee_speed", "max EE speed [m/s]", "{:.2f}"))


def table(results: list[dict]) -> str:
    head = ["EQ_WEIGHT", "scenario", "episodes"] + [c[1] for c in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for w in sorted({r["eq_weight"] for r in results}, reverse=True):
        mine = [r for r in results if r["eq_weight"] == w]
        for sc in sorted({r["scenario"] for r in mine}) + ["all"]:
            rows = [r for r in mine if sc in ("all", r["scenario"])]
            s = summarize(rows)
            lines.append("| " + " | ".join([f"{w:g}", sc, str(s["episodes"])] + [f.format(s[k]) for k, _, f in COLUMNS]) + " |")
    return "\n".join(lines)


def main() -> None:
    from hrc_gym.parallel import run_jobs

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="0:16", help="START:STOP (default 0:16)")
    ap.add_argument("--eq-weight", type=float, nargs="+", default=[10.0, 1e-3])
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    lo, hi = (int(x) for x in a.seeds.split(":"))
    jobs = [(w, e, s) for w in a.eq_weight for e in reversed(SCENARIOS) for s in range(lo, hi)]
    results = run_jobs(_episode, jobs, backend="process" if a.jobs > 1 else "serial", workers=a.jobs,
                       progress="relaxed contacts")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "relaxed_contacts.json").write_text(json.dumps(results, indent=1))
    md = table(results)
    (OUT / "relaxed_contacts.md").write_text(f"Seeds {lo}..{hi - 1}, human {HUMAN}\n\n{md}\n")
    print(md)


if __name__ == "__main__":
    main()
