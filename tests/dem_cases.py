"""Small DEM scenes for the contact-law tests, run inside bin/yade:
    bin/yade -n -x tests/dem_cases.py <case> out=<file.json> key=value ...
Each case prints nothing of interest and writes its measurements to the JSON file."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.study import scene_tools as st  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY as G  # noqa: E402
from scaledem.coupling.deposit_file import read_deposit_file  # noqa: E402
from yade import O, utils  # noqa: E402
import yade  # noqa: E402

case = sys.argv[1]
P = st.parse_args(dict(out="case.json", e=0.5, E=1e8, r=10e-6, rho=2795.0, v=0.1, f_adh=0.0,
                       range_pp=5e-6, range_pw=20e-6, mu_s=0.7, mu_d=0.7, pull=0.0, gap=0.0,
                       tan_ratio=1.0, steps=0, n=0, dt_frac=1e-3, seed=1, vz=0.2, freeze=False,
                       rest_duration=1e-4, rest_fraction=0.05, vx=0.5, e_wall=0.0, mu_r=0.0, mu_f=1e-2, shear_ratio=1.0,
                       angle=0.0, model="full", ring=1.2, ox=0.5, roll_time=0.0, block=0.0, morph=1.0, flux_inner=0.0,
                       arc=360.0, shear_down=0.0, bounce=0, entrance_x=0.0, entrance_len=0.0, pair=""), sys.argv[2:])
R = {}


def material(**kw):
    args = dict(E=P["E"], e=P["e"], mu_s=P["mu_s"], mu_d=P["mu_d"], f_adh=P["f_adh"],
                range_pp=P["range_pp"], range_pw=P["range_pw"], density=P["rho"], mu_r=P["mu_r"])
    args.update(kw)
    m = st.adhesive_material(**args)
    O.materials.append(m)
    return m


def contact_time(m_eff, K1, e):
    return math.pi / 2 * (math.sqrt(m_eff / K1) + math.sqrt(m_eff * e * e / K1))


def impact(wall):
    """Head-on impact at speed v; returns measured restitution and contact duration. With
    e_wall > 0 the facet has a material of its own with that restitution (e stays the sphere's)."""
    mat = material(f_adh=0.0, mu_s=0.0, mu_d=0.0)
    wall_mat = material(f_adh=0.0, mu_s=0.0, mu_d=0.0, e=P["e_wall"]) if P["e_wall"] > 0 else mat
    e = P["e_wall"] if wall and P["e_wall"] > 0 else P["e"]   # the pair's restitution
    r = P["r"]
    if wall:
        f = O.bodies.append(utils.facet([(-10 * r, -10 * r, 0), (10 * r, -10 * r, 0), (0, 10 * r, 0)], material=wall_mat, fixed=True))
        s = O.bodies.append(utils.sphere((0, 0, r * 1.0001), r, material=mat))
        O.bodies[s].state.vel = (0, 0, -P["v"])
        m_eff = O.bodies[s].state.mass
        pair = (f, s)
    else:
        a = O.bodies.append(utils.sphere((0, 0, 0), r, material=mat))
        b = O.bodies.append(utils.sphere((0, 0, 2 * r * 1.0001), r, material=mat))
        O.bodies[a].state.vel = (0, 0, P["v"] / 2)
        O.bodies[b].state.vel = (0, 0, -P["v"] / 2)
        m_eff = O.bodies[a].state.mass / 2
        pair = (a, b)
    K1 = P["E"] * r
    tc = contact_time(m_eff, K1, e)
    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"])
    O.dt = P["dt_frac"] * tc
    steps_in_contact = 0
    for _ in range(int(20 / P["dt_frac"])):
        O.step()
        i = O.interactions[pair[0], pair[1]] if O.interactions.has(pair[0], pair[1]) else None
        if i is not None and i.isReal and i.phys.normalForce.norm() > 0:  # force-free once unloaded to u0
            steps_in_contact += 1
        elif steps_in_contact:
            break
    if wall:
        v_after = O.bodies[pair[1]].state.vel[2]
    else:
        v_after = O.bodies[pair[1]].state.vel[2] - O.bodies[pair[0]].state.vel[2]
    R.update(e_measured=v_after / P["v"], e_pair=e, tc_measured=steps_in_contact * O.dt, tc_analytic=tc, dt=O.dt)


def pull_off():
    """Sphere resting on a facet under a normal pull of `pull` x F_adh: stays or leaves."""
    mat = material(mu_s=0.0, mu_d=0.0)
    r = P["r"]
    O.bodies.append(utils.facet([(-10 * r, -10 * r, 0), (10 * r, -10 * r, 0), (0, 10 * r, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, r), r, material=mat))
    m = O.bodies[s].state.mass
    F_adh = P["f_adh"] * G * m
    O.forces.setPermF(s, (0, 0, P["pull"] * F_adh))
    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"])
    tc = contact_time(m, P["E"] * r, P["e"])
    O.dt = 0.02 * tc
    # long enough to leave the range at the smallest net acceleration tested
    a_net = abs(P["pull"] - 1) * F_adh / m
    T = 4 * math.sqrt(2 * P["range_pw"] / a_net) if a_net > 0 else 200 * tc
    O.run(int(T / O.dt) + 1, True)
    R.update(gap=O.bodies[s].state.pos[2] - r, F_adh=F_adh, range_pw=P["range_pw"])


def pull_off_pp():
    """A light sphere (radius r) at rest against a fixed heavy one (radius 2r, 8 times the mass)
    under a pull of `pull` x F_adh away from it; F_adh = f_adh g min(m_i, m_j), the light one's."""
    mat = material(mu_s=0.0, mu_d=0.0)
    r = P["r"]
    big = O.bodies.append(utils.sphere((0, 0, 0), 2 * r, material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, 3 * r), r, material=mat))
    m, M = O.bodies[s].state.mass, O.bodies[big].state.mass
    F_adh = P["f_adh"] * G * min(m, M)
    O.forces.setPermF(s, (0, 0, P["pull"] * F_adh))
    O.engines = st.dem_engines(range_factor=1 + 1.5 * P["range_pp"] / (3 * r))
    tc = contact_time(m, P["E"] * r, P["e"])
    O.dt = 0.02 * tc
    a_net = abs(P["pull"] - 1) * F_adh / m
    T = 4 * math.sqrt(2 * P["range_pp"] / a_net) if a_net > 0 else 200 * tc
    O.run(int(T / O.dt) + 1, True)
    R.update(gap=O.bodies[s].state.pos[2] - 3 * r, F_adh=F_adh, range_pp=P["range_pp"], mass_ratio=M / m)


def passing_pp():
    """A light sphere moving past a fixed heavy one (radius 2r) on a straight line whose closest
    surface gap is `gap`: pulled onto it (and kept) or not deflected at all."""
    mat = material()
    r = P["r"]
    big = O.bodies.append(utils.sphere((0, 0, 0), 2 * r, material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((-6 * r, 0, 3 * r + P["gap"]), r, material=mat))
    O.bodies[s].state.vel = (P["v"], 0, 0)
    m = O.bodies[s].state.mass
    O.engines = st.dem_engines(range_factor=1 + 1.5 * P["range_pp"] / (3 * r))
    O.dt = 0.02 * contact_time(m, P["E"] * r, P["e"])
    O.run(int(12 * r / P["v"] / O.dt), True)
    b = O.bodies[s].state
    R.update(gap=(b.pos - O.bodies[big].state.pos).norm() - 3 * r, vz=b.vel[2], z=b.pos[2] - (3 * r + P["gap"]),
             range_pp=P["range_pp"])


def passing():
    """Sphere moving parallel to a facet at a surface gap `gap`: pulled onto it or not."""
    mat = material()
    r = P["r"]
    L = 200 * r
    f = O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((-L / 4, 0, r + P["gap"]), r, material=mat))
    O.bodies[s].state.vel = (P["v"], 0, 0)
    m = O.bodies[s].state.mass
    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"])
    O.dt = 0.02 * contact_time(m, P["E"] * r, P["e"])
    T = (L / 2) / P["v"]
    O.run(int(T / O.dt), True)
    R.update(z=O.bodies[s].state.pos[2] - r, vz=O.bodies[s].state.vel[2],
             in_contact=O.interactions.has(f, s) and O.interactions[f, s].geom.penetrationDepth > 0)


def capture_engine():
    """The CaptureEngine of st.dem_engines (labelled 'capture')."""
    return next(e for e in O.engines if e.label == "capture")


def capture_wall():
    """Capture model: a sphere flying at (vx, 0, -vz) towards a facet from a gap of 3 ranges,
    no gravity, no fluid: it is captured where its straight path enters the wall range, moved
    onto the wall and stays there. With vz = 0 it flies parallel at `gap` (captured only within
    the range). roll_time: CaptureEngine.rollTime; block > 0: a deposit crystal (fixed) sits on
    the wall `block` radii beyond where the pull-in alone lands it."""
    mat = material()
    r, rng = P["r"], P["range_pw"]
    L = 400 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    z0 = r + (P["gap"] if P["vz"] == 0 else 3 * rng)
    s = O.bodies.append(utils.sphere((-L / 4, 0, z0), r, material=mat))
    O.bodies[s].state.vel = (P["vx"], 0, -P["vz"])
    a = P["f_adh"] * G
    x_land = -L / 4 + (P["vx"] * (z0 - r - rng) / P["vz"] if P["vz"] > 0 else 0.0) + P["vx"] * (
        math.sqrt(P["vz"] ** 2 + 2 * a * rng) - P["vz"]) / a
    blocker = O.bodies.append(utils.sphere((x_land + P["block"] * r, 0, r), r, material=mat, fixed=True)) if P["block"] > 0 else None
    O.engines = st.dem_engines(range_factor=1 + P["range_pp"] / (2 * r), wall_range=rng, contact_model="capture",
                               verlet_dist=0.2 * r)
    capture_engine().rollTime = P["roll_time"]
    if P["entrance_len"] > 0:   # an entrance slab [entrance_x, entrance_x + entrance_len) along x
        cap = capture_engine()
        cap.entrancePoint, cap.entranceNormal, cap.entranceLength = (P["entrance_x"], 0, 0), (1, 0, 0), P["entrance_len"]
    O.dt = P["dt_frac"] * rng / max(P["vx"], P["vz"])
    O.run(int((L / 4) / P["vx"] / O.dt), True)
    b = O.bodies[s]
    # the path enters the range at z = r + rng
    x_enter = -L / 4 + (P["vx"] * (z0 - r - rng) / P["vz"] if P["vz"] > 0 else 0.0)
    R.update(z=b.state.pos[2] - r, x=b.state.pos[0], x_enter=x_enter, dynamic=b.dynamic, v=b.state.vel.norm(),
             step_path=math.hypot(P["vx"], P["vz"]) * O.dt, n_captured=capture_engine().nCaptured,
             sizes={str(k): v for k, v in capture_engine().capturedSizes().items()},
             blocker_gap=(b.state.pos - O.bodies[blocker].state.pos).norm() - 2 * r if blocker is not None else None,
             approach=capture_engine().approachSqrtMassSeen, mass=b.state.mass)


def capture_pair():
    """Capture model: two spheres (radii r and 1.5 r) approaching head-on along x with an offset
    in y, no gravity: they join when their gap falls to the range, keep the pair's momentum,
    then move as one under permanent forces F on the first and -F/2 on the second, and are
    captured together by a facet at x = x_wall."""
    mat = material()
    r, rng = P["r"], P["range_pp"]
    a = O.bodies.append(utils.sphere((0, 0, 0), r, material=mat))
    b = O.bodies.append(utils.sphere((2.5 * r + 3 * rng, 0.3 * r, 0), 1.5 * r, material=mat))
    O.bodies[a].state.vel = (P["v"], 0.2 * P["v"], 0)
    O.bodies[b].state.vel = (-P["v"], 0, 0.1 * P["v"])
    ma, mb = O.bodies[a].state.mass, O.bodies[b].state.mass
    p0 = [ma * O.bodies[a].state.vel[k] + mb * O.bodies[b].state.vel[k] for k in range(3)]
    O.engines = st.dem_engines(range_factor=1 + rng / (2.5 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    cap = capture_engine()
    O.dt = P["dt_frac"] * rng / P["v"]
    n = 0
    while cap.nJoins == 0 and n < 10 ** 6:
        O.step()
        n += 1
    A, B = O.bodies[a].state, O.bodies[b].state
    nab = (B.pos - A.pos) / (B.pos - A.pos).norm()
    dv = yade.Vector3(2 * P["v"], 0.2 * P["v"], -0.1 * P["v"])   # v_a - v_b before the join (no forces)
    R.update(approach=cap.approachSqrtMassSeen, approach_ref=abs(dv.dot(nab)) * math.sqrt(ma * mb / (ma + mb)))
    R.update(joined_after=n, gap_joined=(A.pos - B.pos).norm() - 2.5 * r, groups=[list(g) for g in cap.groups()],
             p_joined=[ma * A.vel[k] + mb * B.vel[k] for k in range(3)], p0=p0, v_a=list(A.vel), v_b=list(B.vel))
    # forces on the members: the pair accelerates as one at (F - F/2)/(ma + mb), without spin
    F = P["pull"]
    O.forces.setPermF(a, (F, 0, 0))
    O.forces.setPermF(b, (-F / 2, 0, 0))
    O.forces.setPermT(a, (0, 0, F * r))
    t = 200 * O.dt
    v1 = [A.vel[k] for k in range(3)]
    rel = A.pos - B.pos
    O.run(200, True)
    R.update(dv_a=[A.vel[k] - v1[k] for k in range(3)], dv_b=[B.vel[k] - v1[k] for k in range(3)],
             dv_ref=(F / 2) / (ma + mb) * t, rel_drift=(A.pos - B.pos - rel).norm(), spin=[A.angVel.norm(), B.angVel.norm()])
    # a wall across the pair's path, 2 ranges ahead of its leading surface
    O.forces.setPermF(a, (0, 0, 0))
    O.forces.setPermF(b, (0, 0, 0))
    O.forces.setPermT(a, (0, 0, 0))
    vx = A.vel[0]
    lead = max(A.pos[0] + r, B.pos[0] + 1.5 * r) if vx > 0 else min(A.pos[0] - r, B.pos[0] - 1.5 * r)
    xw = lead + math.copysign(2 * P["range_pw"], vx)
    L = 100 * r
    O.bodies.append(utils.facet([(xw, -L, -L), (xw, L, -L), (xw, 0, L)], material=mat, fixed=True))
    O.run(int(4 * P["range_pw"] / abs(vx) / O.dt) + 10, True)
    R.update(dynamic=[O.bodies[a].dynamic, O.bodies[b].dynamic], n_captured=cap.nCaptured,
             sizes={str(k): v for k, v in cap.capturedSizes().items()},
             wall_gap=min(abs(A.pos[0] - xw) - r, abs(B.pos[0] - xw) - 1.5 * r))
    # an erased member leaves the agglomerate; a new crystal taking its id is not a member
    c = O.bodies.append(utils.sphere((0, 10 * L, 0), r, material=mat))
    d = O.bodies.append(utils.sphere((2.5 * r, 10 * L, 0), 1.5 * r, material=mat))
    O.bodies[c].state.vel = (P["v"], 0, 0)
    O.step()
    before = [list(g) for g in cap.groups()]
    O.bodies.erase(d)
    O.step()
    R.update(groups_before_erase=before, groups_after_erase=[list(g) for g in cap.groups()])


def approach():
    """Full law (or `model`): a chain of n touching crystals along the wall normal, the lowest at
    the wall range's edge, all moving at speed v towards a facet at angle `angle` (degrees) from
    the normal, no gravity, no fluid. Writes how many are adhered at the end (within the wall
    range, or within the particle range of an adhered one) and the steps run."""
    mat = material()
    r, rpw, rpp = P["r"], P["range_pw"], P["range_pp"]
    L = 1e3 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    n = max(1, int(P["n"]))
    ids = [O.bodies.append(utils.sphere((0, 0, r + rpw + 2 * r * k), r, material=mat)) for k in range(n)]
    th = math.radians(P["angle"])
    for i in ids:
        O.bodies[i].state.vel = (P["v"] * math.sin(th), 0, -P["v"] * math.cos(th))
    model = P["model"]
    O.engines = st.dem_engines(range_factor=1 + rpp / (2 * r), wall_range=rpw, contact_model=model, verlet_dist=0.2 * r)
    if model == "capture":
        capture_engine().bounce = bool(P["bounce"])
    m = O.bodies[ids[0]].state.mass
    tc = contact_time(m, P["E"] * r, P["e"])
    vn = max(P["v"] * math.cos(th), 1e-3)
    O.dt = P["dt_frac"] * tc if model == "full" else 0.1 * min(rpp, rpw) / P["v"]
    steps = int((3 * rpw / vn + 50 * tc * n) / O.dt) + 100
    O.run(steps, True)
    z = {i: O.bodies[i].state.pos[2] - r for i in ids}
    held = {i for i in ids if z[i] <= rpw}
    grow = True
    while grow:
        grow = False
        for i in ids:
            if i not in held and any((O.bodies[i].state.pos - O.bodies[j].state.pos).norm() - 2 * r <= rpp for j in held):
                held.add(i)
                grow = True
    R.update(adhered=len(held), n=n, steps=steps, vz=[O.bodies[i].state.vel[2] for i in ids], z=list(z.values()),
             x=[O.bodies[i].state.pos[0] for i in ids])


def settle():
    """Full law or capture model: n deposit crystals (fixed spheres) on a flat facet, centres on
    a ring of radius `ring` r about the origin (n = 1: at the origin), and one crystal coming
    down on them from the wall range's edge at speed v, offset (ox, 0) r from the origin; no
    gravity, no fluid. Writes where it rests and its gaps to the wall and to each support."""
    mat = material()
    r, rpw, rpp = P["r"], P["range_pw"], P["range_pp"]
    L = 1e3 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    n = max(1, int(P["n"]))
    ring = P["ring"] * r if n > 1 else 0.0
    sup = [O.bodies.append(utils.sphere((ring * math.cos(2 * math.pi * k / n), ring * math.sin(2 * math.pi * k / n), r),
                                        r, material=mat, fixed=True)) for k in range(n)]
    s = O.bodies.append(utils.sphere((P["ox"] * r, 0, r + 0.999 * rpw), r, material=mat))
    O.bodies[s].state.vel = (0, 0, -P["v"])
    model = P["model"]
    O.engines = st.dem_engines(range_factor=1 + rpp / (2 * r), wall_range=rpw, contact_model=model, verlet_dist=0.2 * r)
    m = O.bodies[s].state.mass
    tc = contact_time(m, P["E"] * r, P["e"])
    O.dt = P["dt_frac"] * tc if model == "full" else 0.1 * min(rpp, rpw) / P["v"]
    b = O.bodies[s].state
    quiet, n_run = 0, 0
    while quiet < 2000 and n_run < int(P["steps"]):   # at rest: 2000 steps under 1e-4 m/s
        O.step()
        n_run += 1
        quiet = quiet + 1 if b.vel.norm() < 1e-4 else 0
    R.update(pos=[b.pos[k] / r for k in range(3)], wall_gap=(b.pos[2] - r) / r, steps=n_run,
             support_gaps=[((b.pos - O.bodies[j].state.pos).norm() - 2 * r) / r for j in sup], speed=b.vel.norm(),
             settled=capture_engine().nSettled if model == "capture" else None)


def bury():
    """A block of n x n x n face-centred cubic deposit crystals ((111) layers, the first on a
    flat wall), captured on that wall; CapturedDeposit with the wall layer: which it finds buried
    (and takes out of YADE), and the deposit's mass before and after."""
    import tempfile
    import numpy as np
    from scaledem.study.captured_deposit import CapturedDeposit
    mat = material()
    r, n = P["r"], max(2, int(P["n"]))
    L = 1e3 * r
    a, b, c = (-L, -L, 0), (L, -L, 0), (0, L, 0)
    wall = O.bodies.append(utils.facet([a, b, c], material=mat, fixed=True))
    O.engines = st.dem_engines(range_factor=1 + P["range_pp"] / (2 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    d = 2 * r
    e1, e2 = np.array([d, 0, 0]), np.array([d / 2, d * math.sqrt(3) / 2, 0])
    lift = np.array([d / 2, d * math.sqrt(3) / 6, d * math.sqrt(2.0 / 3.0)])   # the next (111) layer's offset
    sites = [tuple(i * e1 + j * e2 + k * lift + np.array([0, 0, r])) for k in range(n) for j in range(n) for i in range(n)]
    ids = [O.bodies.append(utils.sphere(s, r, material=mat, fixed=True)) for s in sites]
    cap = capture_engine()
    cap.setAnchors({i: wall for i in ids})
    case = tempfile.mkdtemp()
    os.makedirs(os.path.join(case, "constant"))
    dep = CapturedDeposit([[a, c, b]], P["range_pp"], layer=True, case_dir=case)   # outward: away from z > 0
    dep.setRegion("w", [wall])
    mass = sum(O.bodies[i].state.mass for i in ids)
    dep.update()
    left = [i for i in ids if O.bodies[i] is not None]
    pos = {i: np.array(s) for i, s in zip(ids, sites)}
    n_file = read_deposit_file(os.path.join(case, "constant", "depositCrystals"))[0]
    R.update(n=len(ids), left=left, buried=[i for i in ids if i not in left], mass=mass, mass_after=dep.adheredMass,
             archived_mass=dep.archivedMass, n_file=n_file, count=dep.adheredCount, sites={i: list(pos[i] / r) for i in ids})


def capture_dt():
    """Capture model: a step long enough for a crystal to cross its capture surface is refused."""
    mat = material()
    r = P["r"]
    O.bodies.append(utils.sphere((0, 0, 0), r, material=mat))
    O.bodies[0].state.vel = (P["v"], 0, 0)
    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"], contact_model="capture")
    O.dt = P["dt_frac"] * min(P["range_pp"], P["range_pw"]) / P["v"]
    try:
        O.run(2, True)
        R.update(error="")
    except Exception as ex:  # YADE raises the engine's runtime_error as RuntimeError
        R.update(error=str(ex))


def tilt_and_hold(s, th):
    """Sphere s on the flat facet, gravity tilted by th and ramped in smoothly (half-cosine over
    many contact periods, updated every step: no spring overshoot), then held for 2000 periods;
    returns (x, vx) at the start of the hold and the hold's duration."""
    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"])
    tc = contact_time(O.bodies[s].state.mass, P["E"] * P["r"], P["e"])
    O.dt = 0.05 * tc
    gvec = (G * math.sin(th), 0, -G * math.cos(th))  # the facet stays flat, gravity is tilted
    newton = [e for e in O.engines if e.label == "newton"][0]
    nramp = int(1000 * tc / O.dt)
    for k in range(nramp):
        w = 0.5 * (1 - math.cos(math.pi * (k + 1) / nramp))
        newton.gravity = (gvec[0] * w, 0, gvec[2] * w)
        O.step()
    x0, v0 = O.bodies[s].state.pos[0], O.bodies[s].state.vel[0]
    hold = 2000 * tc
    O.run(int(hold / O.dt), True)
    return x0, v0, hold


def incline():
    """Non-rotating sphere on a facet inclined at tan(angle) = tan_ratio*mu_s, gravity ramped in
    slowly (no dynamic overshoot of the tangential spring); returns its slide."""
    mat = material(f_adh=0.0)
    r = P["r"]
    th = math.atan(P["tan_ratio"] * P["mu_s"])
    L = 50 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, r), r, material=mat))
    O.bodies[s].state.blockedDOFs = "XYZ"  # a sliding block: rotation would let a sphere roll
    x0, v0, hold = tilt_and_hold(s, th)
    R.update(slide=O.bodies[s].state.pos[0] - x0, vx=O.bodies[s].state.vel[0], vx0=v0, hold=hold, r=r,
             a_expected=G * math.cos(th) * (math.tan(th) - P["mu_d"]))


def rolling():
    """Free sphere on a facet inclined at tan(angle) = tan_ratio*mu_r (gravity tilted, ramped in
    slowly as in incline()); returns its travel and its acceleration over the hold."""
    mat = material(f_adh=0.0)
    r = P["r"]
    th = math.atan(P["tan_ratio"] * P["mu_r"])
    L = 200 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((-100 * r, 0, r), r, material=mat))
    x0, v0, hold = tilt_and_hold(s, th)
    b = O.bodies[s].state
    R.update(travel=b.pos[0] - x0, vx=b.vel[0], vx0=v0, hold=hold, r=r, spin=b.angVel[1],
             a_expected=5 / 7 * G * (math.sin(th) - P["mu_r"] * math.cos(th)))


def shear_roll():
    """A sphere held on a flat facet by adhesion (no gravity) in the linear shear flow u_x = G z of
    a fluid of viscosity mu_f. The flow acts as Stokes drag 6 pi mu r (G z_c - v) at the centre and
    the torque 8 pi mu r^3 (G/2 - omega) (free-space values, as the solver's drag and rotational
    drag without wall correction). About the contact point the flow's moment is 10 pi mu r^3 G;
    the rolling limit mu_r r F_e (F_e = F_adh at rest) holds it below G_crit = mu_r F_adh /
    (10 pi mu r^2). G = shear_ratio G_crit, ramped in smoothly, then held for 20 relaxation times:
    returns the travel and the final rolling rate against the steady one,
    omega = (10 G - mu_r F_adh / (pi mu r^2)) / 14 (no slip)."""
    mat = material()
    r, mu = P["r"], P["mu_f"]
    L = 2000 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((-0.5 * L, 0, r), r, material=mat))
    b = O.bodies[s].state
    F_adh = P["f_adh"] * G * b.mass
    K1 = P["E"] * r
    b.pos = (b.pos[0], 0, r - F_adh / K1)  # at its equilibrium overlap: no impact, no vibration
    G_crit = P["mu_r"] * F_adh / (10 * math.pi * mu * r * r)
    Gs = P["shear_ratio"] * G_crit
    tc = contact_time(b.mass, K1, P["e"])
    tau = 1.4 * b.mass / (14 * math.pi * mu * r)  # (m + I/r^2) / (c + kappa/r^2), rolling without slip
    O.dt = 0.05 * tc
    nramp = int(max(500 * tc, 2 * tau) / O.dt)
    flow = {"G": 0.0}

    def fluid():
        st_ = O.bodies[s].state
        g = flow["G"]
        O.forces.addF(s, (6 * math.pi * mu * r * (g * st_.pos[2] - st_.vel[0]), 0, -6 * math.pi * mu * r * st_.vel[2]))
        w = st_.angVel
        O.forces.addT(s, (-8 * math.pi * mu * r ** 3 * w[0], 8 * math.pi * mu * r ** 3 * (g / 2 - w[1]), -8 * math.pi * mu * r ** 3 * w[2]))

    O.engines = st.dem_engines(range_factor=1.0, wall_range=P["range_pw"],
                               extra=[yade.PyRunner(iterPeriod=1, command="fluid()")])
    import __main__
    __main__.fluid = fluid
    for k in range(nramp):
        flow["G"] = Gs * 0.5 * (1 - math.cos(math.pi * (k + 1) / nramp))
        O.step()
    x0 = b.pos[0]
    hold = 20 * tau
    O.run(int(hold / O.dt), True)
    R.update(travel=b.pos[0] - x0, r=r, vx=b.vel[0], spin=b.angVel[1], G=Gs, G_crit=G_crit, tau=tau, hold=hold,
             omega_expected=max(0.0, (10 * Gs - P["mu_r"] * F_adh / (math.pi * mu * r * r)) / 14),
             omega_free=10 * Gs / 14)


def capture_shear():
    """Capture model with the rolling state: a flat wall z = 0 of two parts, upstream x < 0 with the
    shear rate G = shear_ratio G_c along +x, downstream x > 0 with shear_down G_c (shear_down < 0: no
    downstream part, the wall ends at x = 0); G_c = mu_r F_adh / (10 pi mu r^2), the full law's
    rolling limit in dem_cases.shear_roll. A crystal falls (vz) onto the upstream part 20 r before
    x = 0; block > 0: a deposit crystal (fixed) sits on the wall `block` radii downstream of the
    landing; pair = "stand" / "lie": it falls as a doublet with a second crystal on top of it
    (touching) / beside it (along y, touching, at its height). Returns where it ends, its rolling
    speed while it rolled, and the engine's counters."""
    mat = material()
    r, rng, mu = P["r"], P["range_pw"], P["mu_f"]
    L = 40 * r
    def part(x0, x1):
        return [O.bodies.append(utils.facet(v, material=mat, fixed=True)) for v in (
            [(x0, -L, 0), (x1, -L, 0), (x1, L, 0)], [(x0, -L, 0), (x1, L, 0), (x0, L, 0)])]
    up = part(-L, 0)
    down = part(0, L) if P["shear_down"] >= 0 else []
    x0 = -20 * r
    s = O.bodies.append(utils.sphere((x0, 0, r + 2 * rng), r, material=mat))
    O.bodies[s].state.vel = (0, 0, -P["vz"])
    mate = None
    if P["pair"]:
        at = {"stand": (x0, 0, 3 * r + 2 * rng), "lie": (x0, 2 * r, r + 2 * rng)}[P["pair"]]
        mate = O.bodies.append(utils.sphere(at, r, material=mat))
        O.bodies[mate].state.vel = (0, 0, -P["vz"])
    blocker = O.bodies.append(utils.sphere((x0 + P["block"] * r, 0, r), r, material=mat, fixed=True)) if P["block"] > 0 else None
    O.engines = st.dem_engines(range_factor=1 + P["range_pp"] / (2 * r), wall_range=rng, contact_model="capture",
                               verlet_dist=0.2 * r)
    cap = capture_engine()
    if mate is not None:
        cap.setGroups([[s, mate]])
    cap.fluidViscosity = mu
    G_c = cap.criticalShear(s, up[0])
    cap.setWallShear(up + down, [yade.Vector3(P["shear_ratio"] * G_c, 0, 0)] * len(up)
                     + [yade.Vector3(P["shear_down"] * G_c, 0, 0)] * len(down))
    v_roll = 10 / 14 * r * max(P["shear_ratio"] - 1, 0) * G_c
    if P["pair"]:   # an agglomerate: its G_c 0 (the step) and half of that (the run's length)
        v_roll = 10 / 14 * r * P["shear_ratio"] * G_c
    O.dt = 0.01 * rng / max(P["vz"], v_roll)
    speeds = []
    n = int((2 * rng / P["vz"] + (20 * r + 2 * r) / max(v_roll / (2 if P["pair"] else 1), 1e-30)) / O.dt) if v_roll > 0 else int(4 * rng / P["vz"] / O.dt)
    for k in range(min(n, 200000)):
        O.step()
        if s in cap.rollingIds():
            speeds.append(O.bodies[s].state.vel[0])
    b = O.bodies[s]
    R.update(x=b.state.pos[0], x0=x0, z=b.state.pos[2] - r, dynamic=b.dynamic, G_c=G_c, v_roll=v_roll, dt=O.dt,
             roll_speed=sum(speeds) / len(speeds) if speeds else 0.0, roll_steps=len(speeds),
             spin=b.state.angVel[1], starts=cap.nRollStarts, stops=cap.nRollStops, released=cap.nRollReleased,
             rolling=cap.nRolling, captured=cap.nCaptured, blocked=str(b.state.blockedDOFs),
             blocker_gap=(b.state.pos - O.bodies[blocker].state.pos).norm() - 2 * r if blocker is not None else None,
             F_adh=P["f_adh"] * G * b.state.mass,
             mate=dict(x=O.bodies[mate].state.pos[0], z=O.bodies[mate].state.pos[2] - r, y=O.bodies[mate].state.pos[1],
                       dynamic=O.bodies[mate].dynamic) if mate is not None else None)


def capture_glance():
    """Capture model with bounce and the fluid's viscosity mu_f: a crystal passes a deposit crystal
    (fixed, same radius) at speed v with impact parameter `gap` x (2 r + range_pp) (no walls, no
    gravity, no fluid forces). Returns whether it was captured and the engine's counters."""
    mat = material()
    r, rpp = P["r"], P["range_pp"]
    D = 2 * r + rpp
    dep = O.bodies.append(utils.sphere((0, 0, 0), r, material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((-3 * D, P["gap"] * D, 0), r, material=mat))
    O.bodies[s].state.vel = (P["v"], 0, 0)
    O.engines = st.dem_engines(range_factor=1 + rpp / (2 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    cap = capture_engine()
    cap.fluidViscosity, cap.bounce = P["mu_f"], True
    O.dt = 0.01 * rpp / P["v"]
    O.run(int(6 * D / P["v"] / O.dt), True)
    b = O.bodies[s]
    R.update(dynamic=b.dynamic, captured=cap.nCaptured, roll_offs=cap.nRollOffs, bounces=cap.nBounces,
             gap=(b.state.pos - O.bodies[dep].state.pos).norm() - 2 * r, x=b.state.pos[0], mass=b.state.mass)


def capture_leave():
    """Capture model with bounce: a crystal at `gap` from a deposit crystal (fixed, same radius;
    within the particle range) moving away from it at v (no gravity, no fluid; particle pairs feel
    no adhesive force in the capture model, walls do: NearestWallAdhesion). Returns whether it was
    captured."""
    mat = material()
    r, rng = P["r"], P["range_pp"]
    O.bodies.append(utils.sphere((0, 0, 0), r, material=mat, fixed=True))
    s = O.bodies.append(utils.sphere((0, 0, 2 * r + P["gap"]), r, material=mat))
    O.bodies[s].state.vel = (0, 0, P["v"])
    O.engines = st.dem_engines(range_factor=1 + rng / (2 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    capture_engine().bounce = True
    O.dt = 0.01 * rng / P["v"]
    O.run(int(2 * rng / P["v"] / O.dt), True)
    R.update(dynamic=O.bodies[s].dynamic, captured=capture_engine().nCaptured, z=O.bodies[s].state.pos[2] - 2 * r)


def inject_profile():
    """The injector alone (no walls, no gravity) fills a disc of radius 0.95 R in front of a tube of
    radius R with the Poiseuille flux profile: returns the crystals' radial positions and axial
    velocities after `steps` steps."""
    mat = material(f_adh=0.0)
    r, Rt = P["r"], 100 * P["r"]
    led = yade.MassLedger()
    m = mat.density * math.pi / 6 * (2 * r) ** 3
    # flux_inner > 0: the annulus flux_inner R..R, centres over 5% to 95% of the gap and the arc
    # 0..arc degrees from +y about the normal x (the valve's injection band)
    fi = P["flux_inner"] * Rt
    r_in, r_out = (fi + 0.05 * (Rt - fi), Rt - 0.05 * (Rt - fi)) if fi > 0 else (P["gap"] * Rt, 0.95 * Rt)
    inj = yade.CrystalInjector(massRate=P["v"] * m, diameter=2 * r, centre=(0, 0, 0), normal=(1, 0, 0),
                               outerRadius=r_out, innerRadius=r_in, depth=400 * r, velocity=(P["vx"], 0, 0),
                               fluxRadius=Rt, fluxInnerRadius=fi, arcAngle=math.radians(P["arc"]), arcStart=(0, 1, 0),
                               material=mat, ledger=led, seed=P["seed"])
    O.engines = [yade.ForceResetter(), inj]
    O.dt = 1.0
    O.run(P["steps"], True)
    bs = [b for b in O.bodies if isinstance(b.shape, yade.Sphere)]
    R.update(R=Rt, r_in=r_in, r_out=r_out, R_inner=fi, U=P["vx"], deferred=inj.deferred,
             radial=[math.hypot(b.state.pos[1], b.state.pos[2]) for b in bs], ux=[b.state.vel[0] for b in bs],
             angle=[math.degrees(math.atan2(b.state.pos[2], b.state.pos[1])) for b in bs])


def energy_box():
    """n spheres with random velocities in a closed facet box, e = 1: total energy must not grow."""
    import random
    random.seed(P["seed"])
    mat = material(e=1.0, f_adh=0.0)
    r = P["r"]
    n = P["n"]
    side = 2 * r * math.ceil(n ** (1 / 3)) * 2.0
    st.add_walls(st.box_triangles((0, 0, 0), (side, side, side)), mat)
    k = 0
    m = int(math.ceil(n ** (1 / 3)))
    for i in range(m):
        for j in range(m):
            for l in range(m):
                if k >= n:
                    break
                c = ((i + 0.5) * side / m, (j + 0.5) * side / m, (l + 0.5) * side / m)
                b = O.bodies.append(utils.sphere(c, r, material=mat))
                O.bodies[b].state.vel = tuple(random.uniform(-P["v"], P["v"]) for _ in range(3))
                k += 1
    O.engines = st.dem_engines(range_factor=1.0, wall_range=0.0)
    mass = O.bodies[-1].state.mass
    O.dt = 0.05 * contact_time(mass / 2, P["E"] * r, 1.0)

    def total():
        ek = sum(0.5 * b.state.mass * b.state.vel.squaredNorm() + 0.5 * (b.state.inertia[0] * b.state.angVel.squaredNorm())
                 for b in O.bodies if isinstance(b.shape, yade.Sphere))
        ep = 0.0
        for i in O.interactions:
            if i.isReal and i.geom.penetrationDepth > 0:
                ep += 0.5 * i.phys.normalForce.squaredNorm() / i.phys.kn
                if i.phys.ks > 0:
                    ep += 0.5 * i.phys.shearForce.squaredNorm() / i.phys.ks
        return ek + ep

    e0 = total()
    O.run(P["steps"], True)
    inside = all(all(-1e-9 <= x <= side + 1e-9 for x in b.state.pos) for b in O.bodies if isinstance(b.shape, yade.Sphere))
    R.update(E0=e0, E1=total(), inside=inside, steps=O.iter)


def robustness():
    """Settling with adhesion in a facet box with the automatic time step."""
    import random
    random.seed(P["seed"])
    mat = material()
    r = P["r"]
    side = 20 * r
    st.add_walls(st.box_triangles((0, 0, 0), (side, side, 2 * side)), mat)
    for k in range(P["n"]):
        c = tuple(random.uniform(2 * r, side - 2 * r) for _ in range(2)) + (random.uniform(2 * r, 2 * side - 2 * r),)
        O.bodies.append(utils.sphere(c, r, material=mat))
    ts = yade.AdhesiveTimeStep(automatic=True, safetyFactor=0.1)
    O.engines = [ts] + st.dem_engines(gravity=(0, 0, -G), range_factor=1 + P["range_pp"] / (2 * r), wall_range=P["range_pw"])
    O.dt = 1e-12
    O.run(P["steps"], True)
    pos = [b.state.pos for b in O.bodies if isinstance(b.shape, yade.Sphere)]
    finite = all(all(math.isfinite(x) for x in p) for p in pos)
    inside = finite and all(-r <= p[0] <= side + r and -r <= p[1] <= side + r and -r <= p[2] <= 2 * side + r for p in pos)
    R.update(finite=finite, inside=inside, dt=O.dt, dtCrit=ts.dtCrit)


def dt_check():
    """A requested O.dt above the critical step must be refused with both values named."""
    mat = material()
    O.bodies.append(utils.sphere((0, 0, 0), P["r"], material=mat))
    ts = yade.AdhesiveTimeStep(automatic=False)
    O.engines = [ts] + st.dem_engines()
    crit = ts.critical()
    O.dt = 2 * crit
    try:
        O.run(1, True)
        R.update(raised=False)
    except Exception as exc:  # YADE re-raises engine errors from O.run(wait=True)
        R.update(raised=True, message=str(exc), crit=crit)


def critical_step():
    """AdhesiveTimeStep.critical() for spheres of restitution e and, with e_wall > 0, a facet
    of restitution e_wall: the bound 2/omega_max, omega_max^2 = 4 E r/(e_min^2 m)."""
    mat = material()
    O.bodies.append(utils.sphere((0, 0, 0), P["r"], material=mat))
    if P["e_wall"] > 0:
        r = P["r"]
        O.bodies.append(utils.facet([(-10 * r, -10 * r, -2 * r), (10 * r, -10 * r, -2 * r), (0, 10 * r, -2 * r)],
                                    material=material(e=P["e_wall"]), fixed=True))
    m = O.bodies[0].state.mass
    e_min = min(P["e"], P["e_wall"]) if P["e_wall"] > 0 else P["e"]
    R.update(crit=yade.AdhesiveTimeStep(automatic=False).critical(), analytic=2 / math.sqrt(4 * P["E"] * P["r"] / (e_min ** 2 * m)))


def ledger():
    """Injection at one end of a square facet duct, gravity along it, adhesion to the walls,
    removal at the other end; some spheres are thrown out sideways through a gap in the walls
    to be lost as 'escaped'. The ledger must balance exactly."""
    mat = material(f_adh=P["f_adh"], e=0.3)
    r = P["r"]
    W, L = 20 * r, 60 * r
    # a duct open at both ends and at the top: spheres thrown upwards leave the domain box
    walls = st.add_walls(st.box_triangles((0, -W / 2, -W / 2), (L, W / 2, W / 2), faces=("y0", "y1", "z0")), mat)
    led = yade.MassLedger()
    inj = yade.CrystalInjector(massRate=P["v"], diameter=2 * r, sizeSigma=0.2, centre=(r, 0, 0), normal=(1, 0, 0),
                               outerRadius=W / 2 - 2 * r, velocity=(P["vx"], 0, P["vz"]), material=mat, ledger=led, seed=P["seed"])
    rem = yade.OutletRemover(point=(L, 0, 0), normal=(1, 0, 0), outletRadius=W, ledger=led,
                             domainMin=(-W, -W, -W), domainMax=(2 * L, W, W))
    trk = yade.DepositTracker(iterPeriod=50, freeze=P["freeze"], restDuration=P["rest_duration"], restFraction=P["rest_fraction"])
    trk.setRegion("floor_and_sides", list(walls))
    O.engines = st.dem_engines(gravity=(0, 50.0, 0), range_factor=1 + P["range_pp"] / (2 * r),
                               wall_range=P["range_pw"], extra=[inj, rem, trk], verlet_dist=0.2 * r)
    m = mat.density * math.pi / 6 * (2 * r) ** 3
    O.dt = 0.05 * contact_time(m / 2, P["E"] * r, 0.3)
    import time
    t0 = time.time()
    O.run(P["steps"], True)
    wall = time.time() - t0
    trk.update()
    speeds = sorted(O.bodies[i].state.vel.norm() for i in trk.adheredIds())
    R.update(adhered_speed_median=speeds[len(speeds) // 2] if speeds else 0.0, wall_seconds=wall, frozen=trk.nFrozen, thawed=trk.nThawed, injected=[led.injectedCount, led.injectedMass], removed=[led.removedCount, led.removedMass],
             lost=dict(zip(led.lostReasons, zip(led.lostCounts, led.lostMasses))),
             present=[led.presentCount(), led.presentMass()], adhered=[trk.adheredCount, trk.adheredMass],
             regions=dict(zip(trk.regionNames, trk.regionMass)))


def python_bodies_exit():
    """Spheres made in Python (as a resumed run restores its crystals: utils.sphere, insertAtId)
    fly through the outlet, where OutletRemover erases them in the DEM thread. Writes the ledger."""
    from yade import utils
    mat = material()
    r = P["r"]
    led = yade.MassLedger()
    ids = [O.bodies.insertAtId(utils.sphere((0.0, 3 * r * k, 0.0), r, material=mat), 10 + k) for k in range(5)]
    for i in ids:
        O.bodies[i].state.vel = (1.0, 0.0, 0.0)
    led.restore(dict(injectedCount=len(ids), injectedMass=sum(O.bodies[i].state.mass for i in ids), removedCount=0,
                     removedMass=0.0, lostReasons=[], lostCounts=[], lostMasses=[]), ids)
    rem = yade.OutletRemover(point=(5 * r, 0, 0), normal=(1, 0, 0), outletRadius=100 * r, ledger=led,
                             domainMin=(-100 * r, -100 * r, -100 * r), domainMax=(100 * r, 100 * r, 100 * r))
    O.engines = st.dem_engines(extra=[rem], verlet_dist=0.2 * r)
    O.dt = 0.1 * r
    st.run_steps(100)
    R.update(removed=[led.removedCount, led.removedMass], present=[led.presentCount(), led.presentMass()],
             n_bodies=len([b for b in O.bodies if b is not None]))


def morph_rain():
    """Capture model with the morphological factor `morph`: n crystals rain one after another at
    speed v onto a flat facet at random places of a 6r x 6r patch (no gravity, no fluid, stacked
    4r apart so none meets another in flight). Writes the counts, the ledger, and the geometry of
    the deposit: each crystal's smallest gap to the others and to the wall (over r)."""
    import numpy as np
    mat = material()
    r, rpw, rpp, n = P["r"], P["range_pw"], P["range_pp"], int(P["n"])
    L = 1e3 * r
    O.bodies.append(utils.facet([(-L, -L, 0), (L, -L, 0), (0, L, 0)], material=mat, fixed=True))
    rng = np.random.default_rng(int(P["seed"]))
    xy = rng.uniform(-3 * r, 3 * r, (n, 2))
    ids = [O.bodies.append(utils.sphere((x, y, r + 0.999 * rpw + 4 * r * k), r, material=mat)) for k, (x, y) in enumerate(xy)]
    for i in ids:
        O.bodies[i].state.vel = (0, 0, -P["v"])
    led = yade.MassLedger()
    O.engines = st.dem_engines(range_factor=1 + rpp / (2 * r), wall_range=rpw, contact_model="capture", verlet_dist=0.2 * r)
    cap = capture_engine()
    cap.morphFactor, cap.ledger, cap.seed = P["morph"], led, int(P["seed"])
    O.dt = 0.1 * min(rpp, rpw) / P["v"]
    O.run(int((4 * r * n + 2 * rpw) / P["v"] / O.dt) + 10, True)
    spheres = [b for b in O.bodies if isinstance(b.shape, yade.Sphere)]
    X = np.array([b.state.pos for b in spheres])
    D = np.linalg.norm(X[:, None] - X[None], axis=2) + np.eye(len(X)) * 1e9
    gaps = (np.minimum(D.min(axis=1) - 2 * r, X[:, 2] - r)) / r
    m = O.bodies[ids[0]].state.mass
    R.update(n=n, captured=cap.nCaptured, spheres=len(spheres), in_flight=sum(1 for b in spheres if b.dynamic),
             copies=cap.nClones, owed=cap.cloneDebt, deferred=cap.nClonesNoStart + cap.nClonesNoLanding, added_count=led.addedCount, added_mass=led.addedMass,
             crystal_mass=m, smallest_gap=float(gaps.min()), largest_gap=float(gaps.max()),
             overlap=float(-(D.min() - 2 * r) / r), lowest=float((X[:, 2].min() - r) / r),
             copy_offsets=float(np.percentile(np.hypot(X[:, 0], X[:, 1]) / r, 90)))


def seam_held_force():
    """A crystal at rest 5 deg beyond the far seam of a 45 deg sector with a permanent force and
    torque (what FoamCoupling holds between exchanges), no gravity: one step of SectorSeams."""
    mat = material(f_adh=0.0)
    r, a = P["r"], math.pi / 4
    th = a + math.radians(5)
    b = O.bodies.append(utils.sphere((100 * r * math.cos(th), 100 * r * math.sin(th), 0), r, material=mat))
    F, T = (1e-12, 2e-12, 3e-12), (4e-18, 5e-18, 6e-18)
    O.forces.setPermF(b, F)
    O.forces.setPermT(b, T)
    O.engines = [yade.ForceResetter(), yade.SectorSeams(angle=a, label="seams")]
    O.dt = 1e-9
    O.run(1, True)
    R.update(F0=F, T0=T, F=list(O.forces.permF(b)), T=list(O.forces.permT(b)), angle=a, n_crossed=O.engines[1].nCrossed)


def seam_held_image(seams=True):
    """Capture model across a seam: a held deposit crystal 1.2 r inside the far seam of a 45 deg
    sector (at radius 40 r, z = 0), a second one mid-sector, and a crystal in flight 1.2 r inside
    seam0 at the same radius moving along -z past the first one's image (surface gap 0.4 r, within
    range_pp = 0.5 r: P["range_pp"] = 5 um with r = 10 um). No gravity, no fluid. seams=False: the
    CaptureEngine is not given the SectorSeams (no images)."""
    mat = material(f_adh=1e3)
    r, a = P["r"], math.pi / 4
    R0, s = 40 * r, 1.2 * r

    def at(th, z=0.0):
        return (R0 * math.cos(th), R0 * math.sin(th), z)
    th_h, th_c = a - math.asin(s / R0), math.asin(s / R0)
    f = O.bodies.append(utils.sphere(at(th_c, 5 * r), r, material=mat))
    O.bodies[f].state.vel = (0, 0, -P["v"])
    O.engines = st.dem_engines(range_factor=1 + P["range_pp"] / (2 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    sec = yade.SectorSeams(angle=a, capture=capture_engine(), label="seams")
    O.engines = O.engines + [sec]
    cap = capture_engine()
    if seams:
        cap.seams = sec
    m = 4 / 3 * math.pi * r ** 3 * P["rho"]
    cap.setHeld([at(th_h), at(a / 2)], [r, r], [m, m], [-1, -1], mat)
    O.dt = 0.01 * P["range_pp"] / P["v"]
    O.run(int(10 * r / P["v"] / O.dt), True)
    x = O.bodies[f].state.pos
    img = at(th_h - a)
    R.update(n_held=cap.nHeld(), n_images=cap.nSeamImages(), n_captured=cap.nCaptured, dynamic=O.bodies[f].dynamic,
             to_image=math.dist(x, img), to_original=math.dist(x, at(th_h)), z=x[2], r=r)


def sector_seams():
    """A 45 deg sector about z with rotational seams (SectorSeams), no gravity, no fluid: a lone
    crystal flies tangentially from theta = 40 deg at radius 10 r and crosses the far seam (and
    again, `steps` long); an agglomerate of two crystals (joined by the capture model on the first
    step) crosses it as one. Written: where free flight puts them, brought back into the sector
    by rotations of 45 deg (the exact image), against where the engine left them."""
    import numpy as np
    mat = material()
    r, a = P["r"], math.pi / 4
    R0 = 40 * r

    def at(th, rr=R0):
        return (rr * math.cos(th), rr * math.sin(th), 0.0)
    lone = O.bodies.append(utils.sphere(at(math.radians(40)), r, material=mat))
    p1 = O.bodies.append(utils.sphere(at(math.radians(40), 2 * R0), r, material=mat))
    p2 = O.bodies.append(utils.sphere(at(math.radians(40), 2 * R0 + 2 * r + 0.5 * P["range_pp"]), r, material=mat))
    v = P["v"]
    tang = lambda th: (-v * math.sin(th), v * math.cos(th), 0.3 * v)   # noqa: E731
    for i in (lone, p1, p2):
        O.bodies[i].state.vel = tang(math.radians(40))
        O.bodies[i].state.angVel = (v / r, 0, 0.5 * v / r)
    x0 = {i: np.array(O.bodies[i].state.pos) for i in (lone, p1, p2)}
    v0 = np.array(tang(math.radians(40)))
    O.engines = st.dem_engines(range_factor=1 + P["range_pp"] / (2 * r), wall_range=P["range_pw"], contact_model="capture",
                               verlet_dist=0.2 * r)
    O.engines = O.engines + [yade.SectorSeams(angle=a, capture=capture_engine(), label="seams")]
    O.dt = 0.01 * P["range_pp"] / v
    n = int(P["steps"])
    O.run(n, True)
    t = n * O.dt

    def image(x):
        """x brought into 0 <= theta < 45 deg by rotations of 45 deg about z (and how many)."""
        th = math.atan2(x[1], x[0])
        k = math.floor(th / a)
        c, s = math.cos(-k * a), math.sin(-k * a)
        return np.array([c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]]), k
    out = {}
    for name, i in (("lone", lone), ("p1", p1), ("p2", p2)):
        b = O.bodies[i].state
        out[name] = dict(pos=list(b.pos), vel=list(b.vel), spin=list(b.angVel))
    free = {i: x0[i] + v0 * t for i in x0}
    img, k = image(free[lone])
    cm_free = 0.5 * (free[p1] + free[p2])
    _, kg = image(cm_free)
    c, s = math.cos(-kg * a), math.sin(-kg * a)
    rot = lambda x: np.array([c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]])   # noqa: E731
    cl, sl = math.cos(-k * a), math.sin(-k * a)
    turn = lambda x: [cl * x[0] - sl * x[1], sl * x[0] + cl * x[1], x[2]]   # noqa: E731
    R.update(out=out, lone_ref=list(img), lone_turns=k, vel_ref=turn(v0), spin_ref=turn([v / r, 0, 0.5 * v / r]),
             cm_ref=list(rot(cm_free)), rel_ref=list(rot(free[p2] - free[p1])), group_turns=kg, groups=[list(g) for g in capture_engine().groups()],
             n_crossed=O.engines[-1].nCrossed, mass_crossed=O.engines[-1].massCrossed,
             mass=O.bodies[lone].state.mass, v0=list(v0), t=t, a=a)


{"seam_held_image": seam_held_image, "seam_held_no_image": lambda: seam_held_image(False),
 "python_bodies_exit": python_bodies_exit, "sector_seams": sector_seams, "seam_held_force": seam_held_force, "ledger": ledger, "morph_rain": morph_rain, "impact_pp": lambda: impact(False), "impact_pw": lambda: impact(True), "pull_off": pull_off,
 "passing": passing, "incline": incline, "energy_box": energy_box, "robustness": robustness,
 "dt_check": dt_check, "critical_step": critical_step, "pull_off_pp": pull_off_pp, "passing_pp": passing_pp, "rolling": rolling, "shear_roll": shear_roll,
 "inject_profile": inject_profile, "capture_shear": capture_shear, "capture_glance": capture_glance, "capture_leave": capture_leave, "capture_wall": capture_wall, "capture_pair": capture_pair,
 "capture_dt": capture_dt, "approach": approach, "settle": settle, "bury": bury}[case]()
st.write_json(P["out"], R)
