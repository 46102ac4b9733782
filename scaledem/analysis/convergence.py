"""Grid convergence of a result over three meshes refined by a constant ratio (Roache 1994;
Celik et al. 2008, ASME V&V procedure): observed order, Richardson extrapolation and the grid
convergence index of the finest mesh."""
import math


def gci(f_fine, f_mid, f_coarse, ratio, safety=1.25):
    """f on the fine, medium and coarse mesh (cell size h, r h, r^2 h). Returns dict with the
    observed order p, the extrapolated value and GCI_fine (relative, safety factor 1.25 for three
    meshes); p is None when the differences change sign (oscillatory convergence), and then
    the GCI uses p = 1 (the most cautious)."""
    if not ratio > 1:
        raise ValueError(f"refinement ratio must be > 1, got {ratio}")
    e21, e32 = f_mid - f_fine, f_coarse - f_mid
    monotone = e21 * e32 > 0 and e21 != 0
    p = math.log(e32 / e21) / math.log(ratio) if monotone else None
    q = p if p is not None and p > 0 else 1.0
    extrapolated = f_fine + (f_fine - f_mid) / (ratio ** q - 1)
    return dict(order=p, extrapolated=extrapolated, gci_fine=safety * abs(e21 / f_fine) / (ratio ** q - 1),
                monotone=monotone)
