"""Defaults of the regime map (dimensionless: lengths a_cr, time k t / a_cr^2)."""

#: defaults of the study (dimensionless: a_cr, k t / a_cr^2)
A0_MIN, A0_MAX, POINTS, T_MAX, TOL = 0.3, 50.0, 25, 40.0, 0.01
#: part of the run keys: bump it when the settle strategy of :func:`map_run` changes
STRATEGY = "extend-v3"
#: FE spot-checks: target a0 (the nearest map points are used; the first point showing
#: each threshold's feature is added), mesh level (level 1: 2-40 s per check, measured)
FE_TARGETS, FE_LEVEL = (1.0, 3.0), 1
