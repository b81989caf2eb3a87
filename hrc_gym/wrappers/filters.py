"""The three filters of the benchmark (paper Sec. IV.C) and their registry."""
from __future__ import annotations

import gymnasium as gym

from hrc_gym.errors import UnknownNameError
from typing import Unpack

from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.body_regions import BodyRegion, get_region
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.iso15066 import Boundary
from hrc_gym.safety.ssm import SSMSet
from hrc_gym.safety.tvzcbf import TVZCBFSet
from hrc_gym.wrappers.safety_filter import FilterOptions, SafetyFilter


class NoFilter(SafetyFilter):
    """Comparative method I: no safety set. With the unified task controller as nominal the
    QP is eq. (33) (``T_c`` only), i.e. the controller's own torque; any other nominal
    torque passes unchanged (clipped to the limits) unless it would break a hard row (joint
    speed/range, the table: :class:`~hrc_gym.safety.hard_set.HardRows`, on for every filter;
    ``hard_rows=HardRows.off()`` for the paper's method I exactly). Reports the same ``info``
    fields."""

    name = "none"


class TVZCBFFilter(SafetyFilter):
    """The proposed filter: the TV-ZCBF safety set ``T_s`` (eqs. 18-24) in eq. (30).

    Args (and those of :class:`SafetyFilter`, :class:`FilterOptions`): ``body_region`` (default ``"hand"``, paper Table I), ``m_r`` (robot
    effective mass in eq. 8, paper 15.4 kg), ``a_b`` (eq. 11, paper 0.18 m/s²), ``eps``
    (eq. 13, 0.1), ``lam`` (eq. 19, 10 1/s).
    """

    name = "tvzcbf"

    def __init__(
        self,
        env: gym.Env,
        *,
        body_region: str | BodyRegion = "hand",
        m_r: float = 15.4,
        a_b: float = 0.18,
        eps: float = 0.1,
        lam: float = 10.0,
        **common: Unpack[FilterOptions],
    ):
        super().__init__(env, **common)
        region = body_region if isinstance(body_region, BodyRegion) else get_region(body_region)
        self.boundary = Boundary.from_region(region, m_r=m_r, a_b=a_b, eps=eps)
        self.set = TVZCBFSet(self.boundary, self.robot.capsule_names, self.robot.capsule_radii, lam=lam)

    def safety_rows(self, ctx: SafetyContext) -> Rows:
        return self.set.rows(ctx)


class SSMFilter(SafetyFilter):
    """Comparative method II: speed-and-separation monitoring as a zeroing barrier on the
    EE speed (:class:`~hrc_gym.safety.ssm.SSMSet`; paper ramp 0.5 m/s at d >= 0.7 m down
    to 0 at d = 0.2 m)."""

    name = "ssm"

    def __init__(
        self,
        env: gym.Env,
        *,
        v_max: float = 0.5,
        d_full: float = 0.7,
        d_stop: float = 0.2,
        lam: float = 10.0,
        form: str = "polytope",
        **common: Unpack[FilterOptions],
    ):
        super().__init__(env, **common)
        self.set = SSMSet(self.robot.capsule_radii, v_max=v_max, d_full=d_full, d_stop=d_stop, lam=lam, form=form)

    def safety_rows(self, ctx: SafetyContext) -> Rows:
        return self.set.rows(ctx)


FILTERS: dict[str, type[SafetyFilter]] = {"tvzcbf": TVZCBFFilter, "ssm": SSMFilter, "none": NoFilter}


def get_filter(name: str) -> type[SafetyFilter]:
    if name not in FILTERS:
        raise UnknownNameError("safety filter", name, FILTERS)
    return FILTERS[name]
