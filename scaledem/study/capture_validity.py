"""When the capture model may stand in for the full contact law (issue 12, item 2): the margins
by which adhesion beats what could undo a capture, a priori from the scene and measured in a run.

  energy  the approach speed at which the full law lets a body bounce out of the adhesive
          range, v_esc sqrt(1 - e^2)/e with v_esc = sqrt(2 F_adh delta / M) (adhesion pulls it in
          over delta, the impact keeps e of the speed, adhesion must then stop it within delta;
          M the body's mass held by one contact, so it falls as 1/sqrt(N) for N crystals), over
          its approach speed along the capture's normal: the smallest over the captures and
          joins of the run (CaptureEngine.approachSqrtMassSeen; a join counts its relative speed
          and reduced mass; delta the smaller range). A priori: the peak Poiseuille speed 2U;
  force   F_adh over the largest sustained fluid force on a held crystal;
  moment  the rolling limit mu_r a F_adh over the drag's moment about the contact point
          (0 without rolling resistance: a held crystal then rolls with the flow, which the
          capture model does not do).

The capture model is refused below THRESHOLD of a margin. The energy threshold comes from the
full law's sticking in bench/capture_vs_full.json (chains of 1-8 crystals shot at a wall along
the normal and at 60 degrees): one crystal sticks up to 1.0 x the edge and bounces out at 1.4,
chains of 2 and 4 stick up to 1.4, but a chain of 8 along the normal breaks up from 0.5 (its
far members fly off their neighbours) and sticks at 0.3: a margin of at least 1/0.3 = 3.3 is
sticking in every case measured, rounded up to 4. Force and moment: 2, the factor-of-two
uncertainty of the estimates (drag in dense cells, moment arm)."""
import math

from scaledem.physics import sticking_edge, wall_drag
from scaledem.study import scene_file

THRESHOLD = {"energy": 4.0, "force": 2.0, "moment": 2.0}
MARGINS = tuple(THRESHOLD)


def margins(S, speed_sqrt_mass, drag, torque):
    """The three margins for the largest v sqrt(M) of a body in flight [m/s kg^0.5] and the fluid
    force [N] and torque [N m] on a held crystal. Returns {name: margin} with 'limiting'."""
    c, k = S["crystals"], S["contact"]
    F_adh, a = scene_file.adhesion_force(S), c["d"] / 2
    e = min(k["e_pp"], k["e_pw"])
    delta = min(x for x in (k["range_pp"], k["range_pw"]) if x > 0)
    out = dict(energy=sticking_edge(F_adh, delta, 1.0, e) / max(speed_sqrt_mass, 1e-300),
               force=F_adh / max(drag, 1e-300),
               moment=k["mu_r"] * a * F_adh / max(drag * a + torque, 1e-300))
    out["limiting"] = min(MARGINS, key=lambda n: out[n] / THRESHOLD[n])
    return out


def a_priori(S, mean_velocity, diameter, n_agglomerate=1):
    """Margins from the scene alone: relative speed the peak Poiseuille velocity 2U, wall shear
    rate 8U/D, held mass n_agglomerate crystals."""
    G = 8 * mean_velocity / diameter
    F, T = wall_drag(S["fluid"]["mu"], S["crystals"]["d"] / 2, G)
    return margins(S, 2 * mean_velocity * math.sqrt(n_agglomerate * scene_file.crystal_mass(S)), F, T)


def check(S, m, when):
    """Raises ValueError naming the failing margin when one is below THRESHOLD."""
    # with sticking = "edges" the model bounces and rolls what these margins would refuse
    modelled = ("energy", "moment") if scene_file.sticking(S) == "edges" else ()
    bad = {n: m[n] for n in MARGINS if m[n] < THRESHOLD[n] and n not in modelled}
    if bad:
        n = min(bad, key=lambda k: bad[k] / THRESHOLD[k])
        hint = " (needs [contact] mu_r > 0)" if n == "moment" and S["contact"]["mu_r"] == 0 else ""
        raise ValueError(f"[contact] model = \"capture\" is not valid {when}: the {n} margin is {bad[n]:.3g}, "
                         f"below the limit {THRESHOLD[n]:g}{hint} (scaledem/study/capture_validity.py)")
