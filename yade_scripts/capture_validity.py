"""When the capture model may stand in for the full contact law (issue 12, item 2): the margins
by which adhesion beats what could undo a capture, a priori from the scene and measured in a run.

  energy  the approach speed at which the full law lets a crystal bounce out of the adhesive
          range, v_esc sqrt(1 - e^2)/e with v_esc = sqrt(2 F_adh delta / M) (adhesion pulls it in
          over delta, the impact keeps e of the speed, adhesion must then stop it within delta;
          M the largest agglomerate held by one contact, so it falls as 1/sqrt(N)), over the
          largest relative speed;
  force   F_adh over the largest sustained fluid force on a held crystal;
  moment  the rolling limit mu_r a F_adh over the drag's moment about the contact point
          (0 without rolling resistance: a held crystal then rolls with the flow, which the
          capture model does not do).

The capture model is refused below THRESHOLD on any margin. The energy edge is measured with
the full law in bench/capture_vs_full.py (sticking probability against approach speed)."""
import math

from yade_scripts import scene_file

THRESHOLD = 2.0   # fluctuating speeds and the a priori estimates' factor-of-two uncertainty
MARGINS = ("energy", "force", "moment")


def sticking_edge(F_adh, delta, M, e):
    """Approach speed at the range's edge above which a body of mass M bounces out [m/s]."""
    return math.sqrt(2 * F_adh * delta / M) * math.sqrt(1 - e * e) / e


def wall_drag(mu, a, G):
    """Force and torque of a shear flow G on a sphere resting on a wall (Goldman, Cox & Brenner
    1967; the one formula is tests/references.sphere_on_wall_in_shear, repeated here because the
    study must not import the tests)."""
    return 1.7005 * 6 * math.pi * mu * a * a * G, 0.944 * 4 * math.pi * mu * a ** 3 * G


def margins(S, v_rel, M, drag, torque):
    """The three margins for a relative speed v_rel [m/s], a held mass M [kg], and the fluid force
    [N] and torque [N m] on a held crystal. Returns {name: margin} with 'limiting'."""
    c, k = S["crystals"], S["contact"]
    F_adh, a = scene_file.adhesion_force(S), c["d"] / 2
    e = min(k["e_pp"], k["e_pw"])
    delta = min(x for x in (k["range_pp"], k["range_pw"]) if x > 0)
    out = dict(energy=sticking_edge(F_adh, delta, M, e) / max(v_rel, 1e-300),
               force=F_adh / max(drag, 1e-300),
               moment=k["mu_r"] * a * F_adh / max(drag * a + torque, 1e-300))
    out["limiting"] = min(MARGINS, key=out.get)
    return out


def a_priori(S, mean_velocity, diameter, n_agglomerate=1):
    """Margins from the scene alone: relative speed the peak Poiseuille velocity 2U, wall shear
    rate 8U/D, held mass n_agglomerate crystals."""
    G = 8 * mean_velocity / diameter
    F, T = wall_drag(S["fluid"]["mu"], S["crystals"]["d"] / 2, G)
    return margins(S, 2 * mean_velocity, n_agglomerate * scene_file.crystal_mass(S), F, T)


def check(S, m, when):
    """Raises ValueError naming the failing margin when one is below THRESHOLD."""
    bad = {n: m[n] for n in MARGINS if m[n] < THRESHOLD}
    if bad:
        n = min(bad, key=bad.get)
        hint = " (needs [contact] mu_r > 0)" if n == "moment" and S["contact"]["mu_r"] == 0 else ""
        raise ValueError(f"[contact] model = \"capture\" is not valid {when}: the {n} margin is {bad[n]:.3g}, "
                         f"below the limit {THRESHOLD:g}{hint} (yade_scripts/capture_validity.py)")
