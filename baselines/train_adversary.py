"""Train the committed adversaries: one PPO policy per filter on one scenario, one after another.

    python baselines/train_adversary.py [--steps 80000] [--scenario approach] [--workers 1] [--filters none ssm tvzcbf] [--limits iso|slow]
    python baselines/train_adversary.py --reevaluate    # only re-run the final evaluation of the committed ones

Each run is ``hrc-gym attack --filter F --scenario S --steps N --seed 0 --out baselines/results/adversary/F_S``
(:func:`hrc_gym.adversary.train.train`); the final model and its record (command, steps, wall
time, machine, final evaluation) are copied to ``hrc_gym/adversary/policies/F_S.zip/.json``,
the policies ``PolicyHuman`` loads by name. ``--limits slow`` trains within
``HumanLimits.slow()`` (0.25 m/s, 2.5 m/s²; ``hrc-gym attack --limits slow``) and names the
outputs ``F_S_slow``; the record's ``limits`` holds the bounds, which ``PolicyHuman`` keeps. The checkpoints, evaluations and TensorBoard logs
stay in ``baselines/results/adversary/`` (not committed).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

from hrc_gym.adversary.limits import HumanLimits
from hrc_gym.adversary.train import evaluate_model, summarize, train
from hrc_gym.adversary.trust import POLICY_DIR, load_policy

ROOT = Path(__file__).resolve().parent


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=80_000)
    p.add_argument("--scenario", default="approach")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--filters", nargs="+", default=["none", "ssm", "tvzcbf"])
    p.add_argument("--limits", default="iso", choices=("iso", "slow"),
                   help="the human's limits: ISO 13855 (1.6 m/s) or slow (0.25 m/s, outputs named <filter>_<scenario>_slow)")
    p.add_argument("--reevaluate", action="store_true", help="re-run the final evaluation of the committed policies")
    args = p.parse_args()
    limits = HumanLimits.named(args.limits)
    suffix = "" if args.limits == "iso" else f"_{args.limits}"
    for f in args.filters:
        name = f"{f}_{args.scenario}{suffix}"
        if args.reevaluate:
            rec = json.loads((POLICY_DIR / f"{name}.json").read_text())
            episodes = evaluate_model(load_policy(name), f, args.scenario, rec["final_eval"]["seeds"],
                                      HumanLimits(**rec["limits"]))
            rec["final_eval"] = summarize(episodes)
            (POLICY_DIR / f"{name}.json").write_text(json.dumps(rec, indent=2) + "\n")
            ev = rec["final_eval"]
            print(f"{name}: robot-caused violation in {ev['robot_violation_rate']:.2f} of the episodes "
                  f"({ev['unprovoked_robot_violation_rate']:.2f} outside the knock-on window)", flush=True)
            continue
        out = ROOT / "results" / "adversary" / name
        command = (f"hrc-gym attack --filter {f} --scenario {args.scenario} --steps {args.steps} --seed {args.seed} "
                   f"--out {out.relative_to(ROOT.parent)} --workers {args.workers} --limits {args.limits}")
        print(command, flush=True)
        rec = train(f, args.scenario, args.steps, args.seed, out, workers=args.workers, command=command,
                    limits=limits, progress_bar=False)
        rec["load_average_1min_at_end"] = os.getloadavg()[0]
        rec["driver"] = "python baselines/train_adversary.py " + " ".join(sys.argv[1:])
        shutil.copy(out / "model.zip", POLICY_DIR / f"{name}.zip")
        (POLICY_DIR / f"{name}.json").write_text(json.dumps(rec, indent=2) + "\n")
        ev = rec["final_eval"]
        print(f"{name}: {rec['wall_time_s']:.0f} s, {rec['env_steps_per_s']:.0f} steps/s, eval reward "
              f"{ev['mean_reward']:.2f}, robot-violation rate {ev['robot_violation_rate']:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
