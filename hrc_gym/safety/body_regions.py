"""Body-region collision parameters (``F_c``, ``k``, ``m_h``) for eqs. (7)-(9).

``"paper_hand"`` (alias ``"hand"``) are the values of Shi & Hu, Table I, the suite's
default. The other regions carry the commonly cited values of ISO/TS 15066:2016,
Annex A: quasi-static maximum permissible force ``F_c`` from Table A.2 (transient
contact allows 2x that value) and effective spring constant ``k`` and effective body
mass ``m_h`` from Table A.3. Where Table A.2 lists several locations of one region,
the value used is the one stated in the region's ``source``. Units are SI:
``F_c`` in N, ``k`` in N/m (Table A.3 gives N/mm; multiplied by 1000), ``m_h`` in kg.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import UnknownNameError

__all__ = ["BodyRegion", "BODY_REGIONS", "get_region"]


@dataclass(frozen=True)
class BodyRegion:
    """Collision parameters of one human body region.

    ``F_c``: maximum (quasi-static) contact force, N; ``k``: effective spring
    constant, N/m; ``m_h``: effective mass of the body region, kg; ``source``:
    where the numbers come from.
    """

    name: str
    F_c: float
    k: float
    m_h: float
    source: str

    def __post_init__(self) -> None:
        for field in ("F_c", "k", "m_h"):
            if not getattr(self, field) > 0:
                raise ValueError(f"BodyRegion.{field} must be > 0, got {getattr(self, field)!r}")


_PAPER = "Shi & Hu, Table I (the paper's defaults for the hand)"
_ISO = (
    "ISO/TS 15066:2016 Annex A, commonly cited values: F_c = quasi-static maximum "
    "permissible force, Table A.2 ({loc}; transient contact allows 2x); k and m_h "
    "from Table A.3 ({row})"
)


def _iso(name: str, F_c: float, k_n_per_mm: float, m_h: float, loc: str, row: str) -> BodyRegion:
    return BodyRegion(name, float(F_c), 1000.0 * k_n_per_mm, float(m_h), _ISO.format(loc=loc, row=row))


BODY_REGIONS: dict[str, BodyRegion] = {
    "paper_hand": BodyRegion("paper_hand", 140.0, 75000.0, 5.6, _PAPER),
    "hand": BodyRegion("hand", 140.0, 75000.0, 5.6, _PAPER + "; alias of 'paper_hand'"),
    "skull_forehead": _iso("skull_forehead", 130, 150, 4.4, "forehead", "skull and forehead"),
    "face": _iso("face", 65, 75, 4.4, "masticatory muscle", "face"),
    "neck": _iso("neck", 150, 50, 1.2, "neck muscle", "neck"),
    "back_shoulders": _iso("back_shoulders", 210, 35, 40, "shoulder joint", "back and shoulders"),
    "chest": _iso("chest", 140, 25, 40, "sternum", "chest"),
    "abdomen": _iso("abdomen", 110, 10, 40, "abdominal muscle", "abdomen"),
    "pelvis": _iso("pelvis", 180, 25, 40, "pelvic bone", "pelvis"),
    "upper_arm_elbow": _iso("upper_arm_elbow", 150, 30, 3, "deltoid muscle", "upper arms and elbow joints"),
    "lower_arm_wrist": _iso("lower_arm_wrist", 160, 40, 2, "radial bone / forearm muscle", "lower arms and wrist joints"),
    "hand_finger": _iso("hand_finger", 140, 75, 0.6, "finger pads, palm", "hands and fingers"),
    "thigh_knee": _iso("thigh_knee", 220, 50, 75, "thigh muscle, kneecap", "thighs and knees"),
    "lower_leg": _iso("lower_leg", 130, 60, 75, "middle of shin, calf muscle", "lower legs"),
}


def get_region(name: str) -> BodyRegion:
    """Look up a body region by key; raises :class:`UnknownNameError` listing valid keys."""
    try:
        return BODY_REGIONS[name]
    except (KeyError, TypeError):
        raise UnknownNameError("body region", name, BODY_REGIONS) from None
