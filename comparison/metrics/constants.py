"""Thresholds, the event kinds, the region and event types and the tolerance registry
shared by the metrics (dimensionless: a_cr, k t / a_cr^2).
"""

B_EPS = 1e-9  # b above this [a_cr] counts as an open annulus
T_TINY = 0.05  # T counts as tiny below this fraction of the reference's peak
N_R = 401  # points of the common radial grid
MIN_SHARED = 10  # shared time levels needed to compare on them alone

#: the event kinds of the solvers' ``stats["events"]`` contract, in the order used to sort
#: simultaneous events at the same radius
EVENT_KINDS = (
    "centre-opens",
    "centre-closes",
    "ring-separates",
    "contact-appears",
    "interval-vanishes",
    "merge",
)
Region = tuple[tuple[float, float], ...]
Event = tuple[float, str, float]

#: tolerance key -> (metric group, metric name)
CHECKS: dict[str, tuple[str, str]] = {
    "radius_rel": ("radius", "max_rel"),
    "radius_rms_rel": ("radius", "rms_rel"),
    "inner_radius_abs": ("inner_radius", "max_abs"),
    "temperature_rel": ("temperature", "max_rel"),
    "pressure_rel_l2": ("pressure", "max_rel_l2"),
    "pressure_peak_rel": ("pressure", "max_abs_peak_rel"),
    "approach_abs": ("approach", "max_abs_increment"),
    "region_count": ("regions", "count_mismatch"),
    "edge_abs": ("regions", "edge_max_abs"),
    "event_time_steps": ("regions", "event_max_steps"),
}
