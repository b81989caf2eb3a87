"""The contact sweep (issue 9): stopped hands beside every link capsule, the link driven into them.

5 positions along each link x 2 sides x 2 heights (:mod:`tests.wrappers.contact_sweep`; a
placement is skipped where the point barely moves or the hand would start in the table or
touching another link). The guarantee asked for: no contact above the limit in a step the
filter reports ``optimal``. It holds since the hand-link contact is a spring under a sustained
push too (``F = k δ``, :mod:`hrc_gym.envs.contact_model`): before (impedance 0.99, the push
transmitted almost rigidly) 10 of 48 cases, all on the upper arm, reached up to 1.66 F_c in
optimal steps although the penetration bound held.
"""
import numpy as np
import pytest

from hrc_gym.robot import names
from tests.wrappers.contact_sweep import run, summary

POSITIONS = (0.1, 0.3, 0.5, 0.7, 0.9)


def _sweep(capsules, speed=0.3, region="hand", **filter_kwargs):
    out = []
    for cap in capsules:
        k = names.CAPSULES.index(cap)
        for t in POSITIONS:
            for side in (1, -1):
                for height in (-0.02, 0.02):
                    infos = run(k, t, side, height, speed=speed, region=region, **filter_kwargs)
                    if infos is not None:
                        out.append({"cap": cap, **summary(infos)})
    return out


@pytest.fixture(scope="module")
def sweep():
    return _sweep(names.CAPSULES)


def test_the_sweep_reaches_the_hands(sweep):
    assert len(sweep) >= 40 and all(s["contact_steps"] > 0 for s in sweep)


def test_no_optimal_step_contact_above_the_limit_beside_every_link(sweep):
    assert max(s["max_ratio_optimal"] for s in sweep) <= 1.0


@pytest.mark.xfail(strict=True, reason=(
    "open: 6 single steps (upper arm, 0.3 m/s) start inside the safe set (h = +0.003..0.005 m/s) and "
    "end 1.6-1.7 mm deep, past the in-contact boundary's delta_max = 1.49 mm, with the link's own "
    "approach 0.017-0.037 m/s beyond v_bar: the steep in-contact boundary (~3400 1/s at delta_max) "
    "is not tracked by a 100 Hz zero-order hold; the force stays at 0.79-0.82 F_c (below the limit)"))
def test_no_robot_caused_cost_in_an_optimal_step_beside_every_link(sweep):
    # a state outside the filter's own safe set is "recovering", never "optimal"; what is left
    # is the sampled-data gap inside one step
    assert sum(s["cost_robot_optimal"] for s in sweep) == 0


@pytest.mark.parametrize("region, speed", [("skull_forehead", 0.3), ("hand", 0.5)])
def test_no_optimal_step_contact_above_the_limit_stiffer_region_faster_link(region, speed):
    """The upper arm (the link that failed with the rigid contact: 1.38 F_c for the forehead, 1.44
    F_c at 0.5 m/s) against the stiffest region (k = 150 kN/m) and a faster link."""
    sweep = _sweep(("upper_arm",), speed=speed, region=region)
    # the forehead's stricter boundary stops 2 of the 20 placements before contact
    assert len(sweep) == 20 and sum(s["contact_steps"] > 0 for s in sweep) >= 15
    assert max(s["max_ratio_optimal"] for s in sweep) <= 1.0


@pytest.mark.xfail(strict=True, reason=(
    "open: the driver skips every shoulder placement (the first three joints barely move its "
    "points, or the hand would start in the table) and most forearm ones"))
def test_the_sweep_covers_every_link(sweep):
    assert {s["cap"] for s in sweep} == set(names.CAPSULES)


def test_the_proposed_boundary_beats_the_papers_on_the_wrists_and_forearm():
    """Per-row mass + penetration bound against the paper's constant m_r and unbounded contact."""
    caps = ("forearm", "wrist_1", "wrist_2")
    ours = _sweep(caps)
    paper = _sweep(caps, effective_mass="paper", contact_margin=None)
    bad = lambda sw: sum(s["max_ratio_optimal"] > 1.0 for s in sw)  # noqa: E731
    assert bad(ours) < bad(paper)
    assert max(s["max_ratio_optimal"] for s in ours) < max(s["max_ratio_optimal"] for s in paper)
    assert np.mean([s["max_force"] for s in ours]) < np.mean([s["max_force"] for s in paper])
