"""Calibration of one scene parameter against a target (issue 15): the profile of an outcome
(the DTB's growth exponent B) against the parameter, measured with several seeds at each
value, and the value where the profile meets the target, with a 95% interval that carries the
seeds' spread through the profile. The parameter is read on a log scale (ranges and adhesion
span decades); between measured values the profile is taken as a power law (linear in
log-log) where outcome and target are positive, else linear in log(parameter).
    from postproc.calibrate import interval95, solve
    p, (lo, hi) = solve(values, {value: [B per seed]}, target)"""
import math

import numpy as np
from scipy import stats


def interval95(samples):
    """Mean and the half-width of its 95% interval (Student t over the seeds)."""
    x = np.asarray(samples, float)
    if x.size < 2:
        raise ValueError("interval95: at least 2 seeds are needed for an interval")
    return float(x.mean()), float(stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))


def _crossing(ps, ys, target):
    """Crossing of ys(ps) with target between measured values, or None (ps increasing)."""
    lp = np.log(ps)
    if target > 0 and np.all(ys > 0):
        ys, target = np.log(ys), math.log(target)
    for i in range(len(ps) - 1):
        a, b = ys[i] - target, ys[i + 1] - target
        if a == 0:
            return float(ps[i])
        if a * b < 0:
            return float(math.exp(lp[i] + (lp[i + 1] - lp[i]) * a / (a - b)))
    return float(ps[-1]) if ys[-1] == target else None


def solve(profile, target):
    """profile: {parameter value: [outcome per seed]} (at least 2 values); target: the outcome
    wanted. Returns (value, (low, high), monotone): the crossing of the seed mean and of the mean
    -+ its 95% half-width (an end is None where that edge does not cross within the profile).
    Raises ValueError if the mean does not cross the target within the measured values (widen the
    profile: extrapolating a calibration is not a calibration)."""
    ps = np.array(sorted(profile), float)
    if len(ps) < 2 or ps[0] <= 0:
        raise ValueError("solve: need at least 2 positive parameter values")
    mean, half = np.array([interval95(profile[p]) for p in sorted(profile)]).T
    p = _crossing(ps, mean, target)
    if p is None:
        raise ValueError(f"solve: the profile ({mean.min():.4g} to {mean.max():.4g}) does not reach the target "
                         f"{target:.4g} between {ps[0]:g} and {ps[-1]:g}")
    # a rising profile meets the target at a lower value where the band's upper edge does
    rising = mean[-1] > mean[0]
    upper, lower = _crossing(ps, mean + half, target), _crossing(ps, mean - half, target)
    lo, hi = (upper, lower) if rising else (lower, upper)
    monotone = bool(np.all(np.diff(mean) > 0) or np.all(np.diff(mean) < 0))
    return p, (lo, hi), monotone
