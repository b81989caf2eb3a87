"""Adversarial humans: failure cases and their replay, a search baseline, the evaluation.

(H6a's half — ``HumanAdversary-v0``, PolicyHuman, training — lives beside these modules.)
"""
