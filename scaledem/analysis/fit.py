"""The seed's pressure-rise law f(t) = A t^(B t) (f(0+) = A, the clean-tube pressure drop):
least-squares fit with R^2, and extrapolation to lab time scales."""
import numpy as np
from scipy.optimize import curve_fit


def power_time(t, A, B):
    t = np.asarray(t, float)
    return A * np.exp(B * t * np.log(np.where(t > 0, t, 1.0)))


def fit_power_time(t, y):
    """Least squares of y(t) against A t^(B t) (t > 0). Returns dict(A, B, R2, sigma_A, sigma_B).
    The start values come from the linear fit of ln y = ln A + B (t ln t)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    m = (t > 0) & np.isfinite(y) & (y > 0)
    if m.sum() < 3:
        raise ValueError(f"fit_power_time: need at least 3 points with t > 0 and y > 0, got {m.sum()}")
    t, y = t[m], y[m]
    X = np.stack([np.ones_like(t), t * np.log(t)], 1)
    c0, *_ = np.linalg.lstsq(X, np.log(y), rcond=None)
    (A, B), cov = curve_fit(power_time, t, y, p0=(np.exp(c0[0]), c0[1]))
    res = y - power_time(t, A, B)
    R2 = 1 - (res ** 2).sum() / ((y - y.mean()) ** 2).sum()
    sA, sB = np.sqrt(np.diag(cov))
    return dict(A=float(A), B=float(B), R2=float(R2), sigma_A=float(sA), sigma_B=float(sB))


def fit_B_fixed_A(t, y, A):
    """B of y = A t^(B t) with A given (issue 15: A is the run's own clean dp): least squares of
    ln(y/A) = B (t ln t) through the origin. Returns dict(B, R2) (R2 of y, as fit_power_time's)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    m = (t > 0) & np.isfinite(y) & (y > 0) & (t != 1.0)
    if m.sum() < 2:
        raise ValueError(f"fit_B_fixed_A: need at least 2 points with t > 0, t != 1 and y > 0, got {m.sum()}")
    x, z = t[m] * np.log(t[m]), np.log(y[m] / A)
    B = float((x * z).sum() / (x * x).sum())
    res = y[m] - power_time(t[m], A, B)
    R2 = 1 - (res ** 2).sum() / ((y[m] - y[m].mean()) ** 2).sum()
    return dict(B=B, R2=float(R2))
