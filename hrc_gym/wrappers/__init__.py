"""Safety filters as Gymnasium wrappers (action = nominal torque, output = filtered torque)."""
from hrc_gym.wrappers.filters import FILTERS, NoFilter, SSMFilter, TVZCBFFilter, get_filter
from hrc_gym.wrappers.safety_filter import SafetyFilter
from hrc_gym.wrappers.tracker import HumanTracker

__all__ = ["FILTERS", "HumanTracker", "NoFilter", "SSMFilter", "SafetyFilter", "TVZCBFFilter", "get_filter"]
