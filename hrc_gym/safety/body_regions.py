"""Body-region collision parameters (``F_c``, ``k``, ``m_h``) for eqs. (7)-(9), and the contact types.

``"paper_hand"`` (alias ``"hand"``) are the values of Shi & Hu, Table I, the suite's
default. The other regions carry the commonly cited values of ISO/TS 15066:2016,
Annex A: quasi-static maximum permissible force ``F_c`` from Table A.2 (transient
contact allows 2x that value) and effective spring constant ``k`` and effective body
mass ``m_h`` from Table A.3. Where Table A.2 lists several locations of one region,
the value used is the one stated in the region's ``source``. Units are SI:
``F_c`` in N, ``k`` in N/m (Table A.3 gives N/mm; multiplied by 1000), ``m_h`` in kg.

Contact types (ISO/TS 15066 Sec. 5.5.5, Annex A). A contact is *transient* when the body
part is free to recoil (an impact, at most 0.5 s): the limit is the transient force
``F_transient`` (Table A.2: twice the quasi-static value) and the two-body effective mass
``m_e = (1/m_h + 1/m_r)^-1`` (eq. 8). It is *quasi-static* when the body part cannot recoil
(clamped, e.g. a hand pinned against the table, or a contact that lasts longer than 0.5 s):
the limit is the quasi-static ``F_c`` and the human's effective mass is infinite,
``m_e = m_r``. The paper's boundary (Table I: ``F_c = 140`` N with ``m_h = 5.6`` kg) is a
transient-contact model (a free 5.6 kg arm recoils) held to the hand's *quasi-static* force,
i.e. conservative by the standard's factor 2; ``"paper_hand"`` therefore has
``F_transient = F_c = 140`` N, while the ISO regions carry ``F_transient = 2 F_c``.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import UnknownNameError

__all__ = ["BodyRegion", "BODY_REGIONS", "CONTACT_TYPES", "TRANSIENT_DURATION", "check_contact_type", "get_region"]

CONTACT_TYPES = ("transient", "quasi_static")
TRANSIENT_DURATION = 0.5  # s: a longer contact is quasi-static (ISO/TS 15066)


def check_contact_type(contact_type: str) -> str:
    """``contact_type`` if it is one of :data:`CONTACT_TYPES`, else :class:`UnknownNameError`."""
    if contact_type not in CONTACT_TYPES:
        raise UnknownNameError("contact_type", contact_type, CONTACT_TYPES)
    return contact_type


@dataclass(frozen=True)
class BodyRegion:
    """Collision parameters of one human body region.

    ``F_c``: maximum (quasi-static) contact force, N; ``k``: effective spring
    constant, N/m; ``m_h``: effective mass of the body region, kg; ``source``:
    where the numbers come from; ``F_transient``: maximum transient contact force, N
    (default ``2 F_c``, Table A.2).
    """

    name: str
    F_c: float
    k: float
    m_h: float
    source: str
    F_transient: float | None = None

    def __post_init__(self) -> None:
        if self.F_transient is None:
            object.__setattr__(self, "F_transient", 2.0 * self.F_c)
        for field in ("F_c", "k", "m_h", "F_transient"):
            if not getattr(self, field) > 0:
                raise ValueError(f"BodyRegion.{field} must be > 0, got {getattr(self, field)!r}")
        if self.F_transient < self.F_c:
            raise ValueError(f"BodyRegion.F_transient ({self.F_transient}) must be >= F_c ({self.F_c})")

    def force_limit(self, contact_type: str) -> float:
        """The limit force of a contact of this type: ``F_transient`` or ``F_c`` (N)."""
        return self.F_transient if check_contact_type(contact_type) == "transient" else self.F_c

    def inv_mass(self, contact_type: str) -> float:
        """``1/m_h`` of the human side of eq. (8) for this contact type: ``1/m_h`` if the body
        part may recoil (transient), ``0`` if it cannot (quasi-static: ``m_h -> inf``), 1/kg."""
        return 1.0 / self.m_h if check_contact_type(contact_type) == "transient" else 0.0


_PAPER = "Shi & Hu, Table I (the paper's defaults for the hand)"
_ISO = (
    "ISO/TS 15066:2016 Annex A, commonly cited values: F_c = quasi-static maximum "
    "permissible force, Table A.2 ({loc}; transient contact allows 2x); k and m_h "
    "from Table A.3 ({row})"
)


def _iso(name: str, F_c: float, k_n_per_mm: float, m_h: float, loc: str, row: str, head: bool = False) -> BodyRegion:
    F_t = float(F_c) if head else 2.0 * float(F_c)
    return BodyRegion(name, float(F_c), 1000.0 * k_n_per_mm, float(m_h), _ISO.format(loc=loc, row=row), F_transient=F_t)


BODY_REGIONS: dict[str, BodyRegion] = {
    "paper_hand": BodyRegion("paper_hand", 140.0, 75000.0, 5.6, _PAPER, F_transient=140.0),
    "hand": BodyRegion("hand", 140.0, 75000.0, 5.6, _PAPER + "; alias of 'paper_hand'", F_transient=140.0),
    # Head regions: no transient allowance taken (F_transient = F_c), a conservative choice.
    "skull_forehead": _iso("skull_forehead", 130, 150, 4.4, "forehead", "skull and forehead", head=True),
    "face": _iso("face", 65, 75, 4.4, "masticatory muscle", "face", head=True),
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
