"""The progress line's ETA (scaledem/study/outputs.Progress), on a clock that the test drives."""
import math

from scaledem.study.outputs import Progress


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_eta_follows_a_growing_cost_per_simulated_second():
    """A run whose cost per simulated second grows linearly (crystals filling the piece: wall
    time W(t) = a t + b t^2): at a tenth of the run the ETA from the rate since the start is
    W(1) - W(0.1) off by the growth; the recent rate's must be within 20% of the true remaining
    time from a quarter of the run on (the window's lag; the start rate misses by 2-6x there)."""
    a, b, t_end = 1.0, 30.0, 1.0
    W = lambda t: a * t + b * t * t
    clock = Clock()
    p = Progress(0.0, t_end, clock=clock)
    for k in range(1, 100):
        t = k / 100
        clock.now = W(t)
        eta = p.eta(t)
        true = W(t_end) - W(t)
        start_rate = W(t) * (t_end - t) / t
        if t >= 0.25:
            assert abs(eta / true - 1) < 0.2, (t, eta, true)
            assert abs(start_rate / true - 1) > 0.5 or t > 0.8
    assert p.eta(1.0) == 0.0


def test_eta_is_unknown_before_a_rate_and_exact_at_a_constant_cost():
    clock = Clock()
    p = Progress(2.0, 4.0, clock=clock)
    assert math.isnan(p.eta(2.0))
    for k in range(1, 20):
        clock.now = 10.0 * k
        assert abs(p.eta(2.0 + 0.1 * k) - 10.0 * (20 - k)) < 1e-9
