"""The adversaries' learning curves from their TensorBoard logs (one run per filter).

    python baselines/plot_adversary_learning.py     # after python baselines/train_adversary.py

Reads ``baselines/results/adversary/<filter>_approach/tb`` (SB3's ``rollout/ep_rew_mean`` and the
training callback's ``adversary/robot_violation_episode_share``) and writes
``docs/adversary/learning_curves.png``.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "baselines" / "results" / "adversary"
OUT = ROOT / "docs" / "adversary" / "learning_curves.png"
TAGS = (("rollout/ep_rew_mean", "mean episode reward (robot-caused harm paid)"),
        ("adversary/robot_violation_episode_share", "share of the training episodes so far with a robot-caused violation"))


def main() -> int:
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for filt in ("none", "ssm", "tvzcbf"):
        logs = sorted((RUNS / f"{filt}_approach" / "tb").glob("*/events.out.tfevents.*"))
        if not logs:
            print(f"no TensorBoard log for {filt}: run baselines/train_adversary.py first")
            continue
        ea = EventAccumulator(str(logs[-1]))
        ea.Reload()
        for ax, (tag, label) in zip(axes, TAGS):
            if tag in ea.Tags()["scalars"]:
                ev = ea.Scalars(tag)
                ax.plot([e.step for e in ev], [e.value for e in ev], label=f"against {filt}")
            ax.set_xlabel("env steps")
            ax.set_title(label, fontsize=9)
    axes[0].legend()
    fig.suptitle("PPO adversaries on Approach-v0 (HumanLimits: 1.6 m/s, 12 m/s²)", fontsize=10)
    fig.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"figure: {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
