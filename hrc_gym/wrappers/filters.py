"""The three filters of the benchmark (paper Sec. IV.C) and their registry."""
from __future__ import annotations

from typing import Unpack

import gymnasium as gym

from hrc_gym.errors import UnknownNameError

from hrc_gym.safety.barrier import Rows
from hrc_gym.safety.body_regions import BodyRegion, get_region
from hrc_gym.safety.context import SafetyContext
from hrc_gym.safety.iso15066 import Boundary
from hrc_gym.safety.ssm import SSMSet
from hrc_gym.safety.tvzcbf import TVZCBFSet
from hrc_gym.wrappers.safety_filter import FilterOptions, SafetyFilter


def _region(body_region: str | BodyRegion | None, env_region: BodyRegion | None) -> BodyRegion:
    """The filter's body region: the env's unless given; given and different is an error."""
    if body_region is None:
        return env_region if env_region is not None else get_region("hand")
    region = body_region if isinstance(body_region, BodyRegion) else get_region(body_region)
    if env_region is not None and region != env_region:
        raise ValueError(f"body_region={body_region!r} of the filter differs from the env's body region "
                         f"{env_region.name!r} (F_c {env_region.F_c} N vs {region.F_c} N): give body_region= "
                         "once, to the env (gym.make passes it on to the filter)")
    return region


class NoFilter(SafetyFilter):
    """Comparative method I: no safety set, no QP. ``τ = clip(τ_nom, -tau_max, tau_max)`` per
    joint and nothing else; with the unified task controller as nominal that is its own
    torque, the optimum of eq. (33) (``T_c`` only). Reports the same ``info`` fields
    (``filter_stage="hint"``, no ``barrier_*``)."""

    name = "none"


class TVZCBFFilter(SafetyFilter):
    """The proposed filter: the TV-ZCBF safety set ``T_s`` (eqs. 18-24) in eq. (30).

    Args (and those of :class:`SafetyFilter`, :class:`FilterOptions`): ``body_region`` (default: the
    env's ``body_region``, ``"hand"`` for an env without one, paper Table I; one that differs from
    the env's is an error: the env's safety monitor would judge another region), ``m_r`` (robot
    effective mass in eq. 8, paper 15.4 kg), ``a_b`` (eq. 11, paper 0.18 m/s²), ``eps``
    (eq. 13, 0.1), ``lam`` (eq. 19, 10 1/s).
    """

    name = "tvzcbf"

    def __init__(
        self,
        env: gym.Env,
        *,
        body_region: str | BodyRegion | None = None,
        m_r: float = 15.4,
        a_b: float = 0.18,
        eps: float = 0.1,
        lam: float = 10.0,
        **common: Unpack[FilterOptions],
    ):
        super().__init__(env, **common)
        region = _region(body_region, getattr(env.unwrapped, "region", None))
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
