"""TVZCBFFilter's robot-own-approach rows (``robot_rows``, :mod:`hrc_gym.safety.tvzcbf`) in the
closed loop against the committed learned adversary (``learned:ssm``, HandGuide, seed 2 of
``hrc-gym evaluate``): without them the hand accelerates away, the robot follows it on the
relative row's credit, the hand turns and the robot is left approaching by itself faster than
v̄ in a step the filter called ``optimal`` (the upper arm: v_r -0.23 -> -0.38 m/s, v̄ = -0.36)."""
import pytest

pytest.importorskip("stable_baselines3")

from hrc_gym.bench import run_episode  # noqa: E402

HUMAN = ("policy", {"path": "ssm_approach"})  # as the learned:ssm column builds it (adversary/evaluate.py)


@pytest.mark.parametrize("robot_rows", [True, False])
def test_learned_adversary_finds_no_unflagged_robot_step(robot_rows):
    _, metrics, _ = run_episode("hrc_gym/HandGuide-v0", "tvzcbf", 2, human=HUMAN, filter_kwargs={"robot_rows": robot_rows})
    if robot_rows:
        assert metrics["unflagged_robot_steps"] == 0
    else:  # the fault the rows remove: one robot-caused step called optimal
        assert metrics["unflagged_robot_steps"] >= 1
