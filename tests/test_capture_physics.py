"""The capture model's pure formulas (yade_plugin/CapturePhysics.hpp), called through their Python
static methods of CaptureEngine, against closed forms written here from their physics and the
one Python home (scaledem/physics.py): where C++ and Python both need a formula (the sticking
edge), the test fails when they differ."""
import json
import math

import pytest

from conftest import run_yade
from scaledem import physics

# every test here reads what one YADE run computed (make test-fast leaves them out)
pytestmark = pytest.mark.coupled

# values at which each formula is evaluated in YADE: (name, args)
CALLS = {
    "pullIn": ("pullInTime", (0.05, 2e-6, 3e-9, 2.3e-11)),
    "pullInNoAdhesion": ("pullInTime", (0.05, 2e-6, 0.0, 2.3e-11)),
    "reduced": ("reducedMass", (2.0, 3.0)),
    "effective": ("effectiveRadius", (1e-5, 3e-5)),
    "restitution": ("bilinearRestitution", (1e3, 1e3 / 0.3 ** 2)),
    "k": ("adhesiveSpeedSquared", (3e-9, 2e-6, 2.3e-11)),
    "exit": ("bounceExitSpeed", (0.2, 0.5, 0.01)),
    "critical": ("criticalWallShear", (0.1, 3e-9, 10.0, 2.13e-4, 12.5e-6)),
    "member": ("memberMoment", (1e-5, 1e-5)),
    "lone": ("loneMoment", (1e-5,)),
    "drag": ("dragMomentAboutContact", (2.13e-4, 12.5e-6, 0.1)),
    "limit": ("rollingLimit", (0.1, 6.25e-6, 3e-9)),
}
EDGE = dict(F=3e-9, delta=2e-6, M=2.3e-11, e=0.3)   # a crystal at a wall: adhesion, range, mass, restitution


@pytest.fixture(scope="module")
def yade_values(tmp_path_factory):
    d = tmp_path_factory.mktemp("capture_physics")
    v_star = physics.sticking_edge(EDGE["F"], EDGE["delta"], EDGE["M"], EDGE["e"])
    script = d / "calls.py"
    script.write_text(
        "import json\nfrom yade import CaptureEngine as C, Vector3\n"
        f"calls = {CALLS!r}\n"
        "out = {k: getattr(C, f)(*a) for k, (f, a) in calls.items()}\n"
        f"k = C.adhesiveSpeedSquared({EDGE['F']!r}, {EDGE['delta']!r}, {EDGE['M']!r})\n"
        f"out['sticks_below'] = C.sticksOnImpact({0.999 * v_star!r}, {EDGE['e']!r}, k)\n"
        f"out['sticks_above'] = C.sticksOnImpact({1.001 * v_star!r}, {EDGE['e']!r}, k)\n"
        "v = C.rollingVelocity(1e-5, 2e4, 5e3, Vector3(2e4, 0, 0))\n"
        "out['rolling'] = [v[0], v[1], v[2]]\n"
        "out['receding_escapes'] = C.escapesReceding(-0.1, 3e-9, 2.3e-11, 2e-6, 0.0)\n"
        "out['receding_held'] = C.escapesReceding(-1e-4, 3e-9, 2.3e-11, 2e-6, 0.0)\n"
        "out['counters'] = list(C.counterNames())\n"
        f"json.dump(out, open({str(d / 'out.json')!r}, 'w'))\n")
    rc, log, _ = run_yade(str(script), timeout=120)
    assert rc == 0, log[-3000:]
    return json.load(open(d / "out.json"))


def test_the_sticking_edge_is_the_same_in_cpp_and_python(yade_values):
    """CaptureEngine sticks an arrival below physics.sticking_edge and bounces one above (within
    0.1%): the C++ test e^2 (v^2 + k) <= k and Python's v* = sqrt(2 F delta / M) sqrt(1 - e^2) / e."""
    assert yade_values["sticks_below"] is True and yade_values["sticks_above"] is False


def test_the_formulas_against_their_closed_forms(yade_values):
    """Each formula against its physics, written here: the pull-in covers the gap under constant
    acceleration F/M (gap = v t + F/(2M) t^2), a bounce keeps e of the energy above the adhesive
    well (v_out^2 = e^2 (v^2 + k) - k), at the critical shear the flow's moment momentFactor pi mu
    a^3 G_c equals the rolling limit mu_r a F_adh, a lone crystal's moment is a member's at h = a,
    rolling without slip is (10/14) a (G - G_c) along G."""
    y = yade_values
    v, gap, F, M = CALLS["pullIn"][1]
    t = y["pullIn"]
    assert v * t + 0.5 * F / M * t * t == pytest.approx(gap, rel=1e-9)
    assert y["pullInNoAdhesion"] == pytest.approx(gap / v, rel=1e-12)
    assert y["reduced"] == pytest.approx(1.2, rel=1e-12) and y["effective"] == pytest.approx(7.5e-6, rel=1e-12)
    assert y["restitution"] == pytest.approx(0.3, rel=1e-12)
    assert y["k"] == pytest.approx(2 * 3e-9 * 2e-6 / 2.3e-11, rel=1e-12)
    vn, e, k = CALLS["exit"][1]
    assert y["exit"] ** 2 == pytest.approx(e * e * (vn * vn + k) - k, rel=1e-12)
    muR, Fa, mf, mu, a = CALLS["critical"][1]
    assert mf * math.pi * mu * a ** 3 * y["critical"] == pytest.approx(muR * a * Fa, rel=1e-12)
    assert y["member"] == pytest.approx(y["lone"], rel=1e-12)
    assert y["drag"] == pytest.approx(6 * math.pi * 2.13e-4 * 12.5e-6 ** 2 * 0.1, rel=1e-12)
    assert y["limit"] == pytest.approx(0.1 * 6.25e-6 * 3e-9, rel=1e-12)
    assert y["rolling"] == pytest.approx([10 / 14 * 1e-5 * (2e4 - 5e3), 0, 0], rel=1e-12)
    # receding: adhesion stops a slow one within the range (2 F / M delta = 5.2e-4 m2/s2 here), not a fast one
    assert y["receding_escapes"] is True and y["receding_held"] is False


def test_the_checkpoint_saves_the_engines_counters(yade_values):
    """The counters a checkpoint holds come from the engine's own list (no copy in Python)."""
    from scaledem.study import checkpoint
    import inspect
    assert len(yade_values["counters"]) >= 19 and "nCaptured" in yade_values["counters"]
    assert "counterNames()" in inspect.getsource(checkpoint.Capture.counters)
