"""Pure-numpy safety geometry and ISO/TS 15066 velocity boundary (paper Sec. II.B)."""

from .body_regions import BODY_REGIONS, BodyRegion, get_region
from .geometry import (
    SegmentDistance,
    distance_accel,
    distance_rate,
    segment_distance,
    segment_distance_batch,
    t_dot,
)
from .iso15066 import (
    DEFAULT_DELTA,
    Boundary,
    braking_acceleration,
    braking_distance,
    effective_mass,
    smooth_positive_part,
    smooth_positive_part_prime,
    transferred_energy_limit,
    v_bar,
    v_bar_b,
    v_bar_b_exact,
    v_bar_b_prime,
    v_bar_c,
    v_bar_prime,
)

__all__ = [
    "BODY_REGIONS",
    "BodyRegion",
    "get_region",
    "SegmentDistance",
    "distance_accel",
    "distance_rate",
    "segment_distance",
    "segment_distance_batch",
    "t_dot",
    "DEFAULT_DELTA",
    "Boundary",
    "braking_acceleration",
    "braking_distance",
    "effective_mass",
    "smooth_positive_part",
    "smooth_positive_part_prime",
    "transferred_energy_limit",
    "v_bar",
    "v_bar_b",
    "v_bar_b_exact",
    "v_bar_b_prime",
    "v_bar_c",
    "v_bar_prime",
]
