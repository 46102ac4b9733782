"""Calibration of one scene parameter against a target (issue 15): the profile of an outcome
(the DTB's growth exponent B) against the parameter, measured with several seeds at each
value, and the value where the profile meets the target, with a 95% interval that carries the
seeds' spread through the profile. The parameter is read on a log scale (ranges and adhesion
span decades); between measured values the profile is taken as a power law (linear in
log-log) where outcome and target are positive, else linear in log(parameter).
    from scaledem.analysis.calibrate import interval95, solve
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


def rate_as_B(c, t_fit):
    """The B that the seed's fit with A fixed on 0..t_fit (scaledem/analysis/fit.fit_B_fixed_A) gives a
    slow linear rise at relative rate c (dp = A (1 + c t), c t_fit << 1; linear in c, so a falling
    dp reads as a negative B): how a run too short to reach t_fit, and the seed's own B, are compared
    as rates (B = 1.05e-3 on 27 s is c = 3.2e-3 /s)."""
    from scaledem.analysis.fit import fit_B_fixed_A
    t = np.linspace(1e-3 * t_fit, t_fit, 2701)
    eps = 1e-6 / t_fit
    return c * fit_B_fixed_A(t, 1.0 + eps * t, 1.0)["B"] / eps


def growth_B(t_dep, dp, A, t_fit, late=0.4):
    """A run's growth read as the seed's B, with A its own clean dp: the fit of A t^(B t) on t_dep in
    (0, t_fit] where the run reaches t_fit ("fit"); a shorter run's relative rate c (the slope of dp
    over its last `late` fraction of t_dep, over A: past the piece's filling) as rate_as_B(c)
    ("late rate": assumes the rise stays linear to t_fit). Returns dict(B, reading, rate_per_s, R2):
    R2 of the fit (None for a late rate), the shape's check: a dp that steps up within a transit and
    stays meets the seed's B with an offset of about 6% and R2 about -282 (README, Calibration)."""
    from scaledem.analysis.fit import fit_B_fixed_A
    t, y = np.asarray(t_dep, float), np.asarray(dp, float)
    if not A > 0 or len(t) < 3:
        raise ValueError(f"growth_B: need A > 0 (got {A}) and at least 3 rows (got {len(t)})")
    if t[-1] >= t_fit:
        m = t <= t_fit
        f = fit_B_fixed_A(t[m], y[m], A)
        return dict(B=f["B"], reading="fit", rate_per_s=None, R2=f["R2"])
    m = t >= (1 - late) * t[-1]
    if m.sum() < 3:
        raise ValueError(f"growth_B: the last {late:g} of the run holds {m.sum()} rows (at least 3 are needed)")
    c = float(np.polyfit(t[m], y[m], 1)[0]) / A
    return dict(B=float(rate_as_B(c, t_fit)), reading="late rate", rate_per_s=c, R2=None)


def events_for_interval(tolerance, seeds, confidence=0.95):
    """Counted events per seed (each seed's count Poisson) for which the interval of the mean over
    `seeds` (Student t, as interval95) has an expected half-width of `tolerance` of the mean: its
    rms half-width is t sigma / sqrt(seeds) with sigma = sqrt(N) / N. An outcome that grows by
    discrete events (crystals coming to rest) cannot be read closer than this from fewer events,
    whatever the run's accelerations (a factor on each event's effect, as M, does not add events)."""
    if not (tolerance > 0 and seeds >= 2 and 0 < confidence < 1):
        raise ValueError(f"events_for_interval: tolerance > 0, seeds >= 2, 0 < confidence < 1 (got {tolerance}, "
                         f"{seeds}, {confidence})")
    t = stats.t.ppf(0.5 + confidence / 2, seeds - 1)
    return float((t / tolerance) ** 2 / seeds)
