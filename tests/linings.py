"""Crystal linings of a straight tube along x, for the deposit tests (tests/deposit_cases.py,
test_deposit.py): one place for the geometry the Brinkman references are compared with."""
import math


def shell_lining(R, L, d, layers):
    """Centres of `layers` shells of crystals of diameter d lining a tube of radius R and length L:
    shell k at radius R - d/2 - k d (the outer shell touches the circle of the tube's area: its
    crest is the wall), spacing d around and along, every other ring turned by half a spacing.
    Returns [(x, y, z), ...], ring by ring from x = d/2."""
    out = []
    for k in range(int(layers)):
        rho = R - d / 2 - k * d
        n_t = int(2 * math.pi * rho / d)
        for j in range(int(L / d)):
            x = (j + 0.5) * d
            th0 = 0.5 * (j % 2) * 2 * math.pi / n_t
            out += [(x, rho * math.cos(th0 + 2 * math.pi * i / n_t), rho * math.sin(th0 + 2 * math.pi * i / n_t))
                    for i in range(n_t)]
    return out
