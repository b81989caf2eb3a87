"""The adversarial human (issue 11): ``hrc_gym/HumanAdversary-v0``, where the agent is the
hand, SB3 training (``hrc-gym attack``), :class:`PolicyHuman`, the behaviour that lets a
trained policy drive the hand in every other id (``human=("policy", {...})``); failure cases
and their replay, a search baseline, the evaluation.

This ``__init__`` imports nothing: :mod:`hrc_gym` imports
:mod:`hrc_gym.adversary.policy_human` (which registers the behaviour name ``"policy"``),
and that must not pull in the env, SB3 or torch.
"""
