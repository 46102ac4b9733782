"""The progress line's ETA (scaledem/study/outputs.Progress), on a clock that the test drives."""
import math

from scaledem.study.outputs import Progress

# make dtb (case I, default scale, seed 1, one rank, one thread) on this machine: the run loop's wall
# time [s] at each output of its series.csv, every 0.2 ms of its 2 ms (crystals filling the piece:
# the wall time grows as t^1.8 to t^3.0 between outputs)
DTB_T = [2e-4 * k for k in range(1, 11)]
DTB_WALL = [1.5, 6.0, 12.3, 25.0, 48.9, 84.0, 127.6, 183.8, 243.9, 312.2]


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def etas(t, wall, t_end, t0=0.0):
    clock = Clock()
    p = Progress(t0, t_end, clock=clock)
    out = []
    for ti, wi in zip(t, wall):
        clock.now = wi
        out.append(p.eta(ti))
    return out


def test_eta_follows_the_dtb_runs_growing_cost():
    """On make dtb's recorded wall times the ETA is within 40% of the time that was really left
    from 40% of the run on (the growth exponent itself moves between 1.8 and 3.0 over the run),
    where the rate since the start promised a quarter to a half of it."""
    for ti, wi, eta in zip(DTB_T, DTB_WALL, etas(DTB_T, DTB_WALL, DTB_T[-1])):
        left = DTB_WALL[-1] - wi
        start_rate = wi * (DTB_T[-1] - ti) / ti
        if 0.4 <= ti / DTB_T[-1] < 1:
            assert abs(eta / left - 1) < 0.4, (ti, eta, left)
            assert abs(start_rate / left - 1) > 0.5, (ti, start_rate, left)


def test_eta_is_exact_at_a_constant_cost_and_close_at_a_linearly_growing_one():
    """A constant cost per simulated second: the ETA is exact once a rate is known (nan before). A
    cost growing linearly, W = t + 30 t^2: within 20% from a quarter of the run on."""
    t = [0.1 * k for k in range(1, 20)]
    assert math.isnan(Progress(2.0, 4.0, clock=Clock()).eta(2.0))
    for k, eta in enumerate(etas([2.0 + x for x in t], [10.0 * x for x in t], 4.0, t0=2.0)):
        assert abs(eta - 10.0 * (2.0 - t[k])) < 1e-9
    t = [k / 100 for k in range(1, 100)]
    W = [x + 30 * x * x for x in t]
    for x, w, eta in zip(t, W, etas(t, W, 1.0)):
        if x >= 0.25:
            assert abs(eta / (31.0 - w) - 1) < 0.2, (x, eta, 31.0 - w)
