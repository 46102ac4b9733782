"""Issue 4 (started): our solver against analytical flows.

Hagen-Poiseuille: dp = 128 mu Q L / (pi D^4) for developed laminar flow in a straight pipe.
"""
import csv
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from references import BRENNER_1961, cd_morsi_alexander, drag_on_held_sphere, ergun_gradient, faxen_parallel

sys.path.insert(0, REPO)
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.foamio import case as foam_case  # noqa: E402
from scaledem.geometry.tube import Straight, Tube  # noqa: E402
from scaledem.foamio import foam_fields  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY as G  # noqa: E402

# every test here starts YADE or the fluid solver (make test-fast leaves them out)
pytestmark = pytest.mark.coupled


def read_dp(case):
    c = foam_fields.read_csv(os.path.join(case, "postProcessing", "pressureDrop.csv"))
    return c["time"], c["dp_Pa"]


def run_fluid_alone(case, timeout=300):
    p = subprocess.run([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout)
    assert p.returncode == 0, p.stdout[-3000:]
    return read_dp(case)


def test_clean_pipe_pressure_drop_is_hagen_poiseuille(tmp_path):
    rho, mu, U, D, L = 934.8, 2.13e-4, 0.3, 0.5e-3, 6e-3   # DTB case I fluid, Re = 615
    dx = 0.1e-3
    tube = Tube(Straight(L), D / 2, n_core=8, n_ring=6, cell_length=dx)
    case = yadefoam.prepare_case("conduit", str(tmp_path / "hp"), tube, yadefoam.case_values(
        rho=rho, mu=mu, initial_U=tube.poiseuille(tube.cell_centres(), U), inlet_U=lambda t: t.inlet_profile(U),
        end_time=4e-3, fluid_dt=1e-4, write_interval=1000, tol=1e-10, force_models={"MorsiAlexanderDrag": {}}))
    t, dp = run_fluid_alone(case)
    # Q: the flow rate the mesh really carries (the profile sampled at the inlet faces); the
    # inlet p is its first cells' value (zeroGradient), half a cell downstream of the face
    Q = float((tube.inlet_profile(U)[:, 0] * tube.inlet_face_areas).sum())
    dp_hp = 128 * mu * Q * (L - dx / 2) / (np.pi * D ** 4)
    # steady: the last steps agree with each other, and with Hagen-Poiseuille within 2%
    assert abs(dp[-1] - dp[-5]) < 1e-3 * dp_hp, dp[-5:]
    assert abs(dp[-1] - dp_hp) < 0.02 * dp_hp, f"dp = {dp[-1]:.4g} Pa, Hagen-Poiseuille {dp_hp:.4g} Pa"


def test_wall_shear_rate_of_the_developed_pipe_flow_is_poiseuilles(tmp_path):
    """scaledem/coupling/wall_shear.py (what the capture model's rolling criterion reads) on the developed
    laminar pipe flow: the wall shear rate 4 U / R (U = Q / (pi R^2), Q the flow the mesh carries),
    along the axis. Its first-cell estimate is low by y / (2 R) for the parabola (y the wall cell
    centre's distance): each face within that plus 2% (the solved flow's own error, as the dp
    test above). Every wall element (triangles of the same wall) takes its nearest face's value."""
    from scaledem.coupling import wall_shear
    rho, mu, U, D, L = 934.8, 2.13e-4, 0.3, 0.5e-3, 6e-3
    tube = Tube(Straight(L), D / 2, n_core=8, n_ring=6, cell_length=0.1e-3)
    case = yadefoam.prepare_case("conduit", str(tmp_path / "ws"), tube, yadefoam.case_values(
        rho=rho, mu=mu, initial_U=tube.poiseuille(tube.cell_centres(), U), inlet_U=lambda t: t.inlet_profile(U),
        end_time=4e-3, fluid_dt=1e-4, write_interval=40, tol=1e-10, force_models={"MorsiAlexanderDrag": {}}))
    run_fluid_alone(case)
    x, g = wall_shear.face_shear(case, foam_case.latest_time(case), mu / rho)
    R = D / 2
    Q = float((tube.inlet_profile(U)[:, 0] * tube.inlet_face_areas).sum())
    G_wall = 4 * Q / (np.pi * R ** 2) / R
    pts, faces, owner, neighbour, patches = wall_shear.read_polymesh(os.path.join(case, "constant", "polyMesh"))  # noqa: F841
    centres, _ = wall_shear.cell_centres_and_volumes(pts, faces, owner, neighbour)
    mesh = os.path.join(case, "constant", "polyMesh")
    owners = np.concatenate([owner[patches[p][0]:patches[p][0] + patches[p][1]] for p in wall_shear.wall_patches(mesh)])
    y = R - np.hypot(centres[owners, 1], centres[owners, 2])   # the wall cells' centres (the tube's axis is x)
    developed = (x[:, 0] > 2e-3) & (x[:, 0] < L - 0.5e-3)   # entrance and outlet cells aside
    Gn = np.linalg.norm(g, axis=1)
    assert np.all(np.abs(g[developed, 0]) > 0.999 * Gn[developed]), "not along the axis"
    err = np.abs(Gn[developed] / G_wall - 1)
    bias = y[developed] / (2 * R)
    print("wall shear: error", err.max(), "first-cell bias", bias.max())
    assert np.all(err < bias + 0.02), (err.max(), bias.max(), G_wall)
    tris = np.array([[p, p + (0, 1e-6, 0), p + (0, 0, 1e-6)] for p in x[developed][:5]])
    assert np.allclose(wall_shear.element_shear(case, foam_case.latest_time(case), mu / rho, tris), g[developed][:5])


def test_spinning_particle_decays_as_stokes_rotational_drag(tmp_path):
    """Quiescent fluid, torque T = -pi mu d^3 omega: omega = omega0 exp(-t/tau),
    tau = I/(pi mu d^3) = rho_p d^2 / (60 mu)."""
    from conftest import run_scene
    res, _ = run_scene("pipe_skeleton", str(tmp_path / "spin"),
                       ["U_mean=0.0", "spin=1000.0", "force_models=rotationalDrag", "fluid_steps=150"], timeout=300)
    P = res["params"]
    tau = P["rho_p"] * P["d_p"] ** 2 / (60 * P["mu_f"])
    t = np.array(res["t"])
    w = np.array(res["angvel"])[:, 0, 2]
    keep = t <= 2 * tau
    assert keep.sum() > 20 and t[-1] > 2 * tau
    err = np.abs(w[keep] - 1000.0 * np.exp(-t[keep] / tau)).max() / 1000.0
    assert err < 0.03, f"spin-down deviates from Stokes rotational drag by {100 * err:.2f}% of omega0"


def test_particles_outside_the_mesh_are_counted_not_fatal(tmp_path):
    from conftest import run_scene
    out = tmp_path / "outside"
    res, _ = run_scene("pipe_skeleton", str(out), ["outside=2", "fluid_steps=20"], timeout=300)
    rows = list(csv.DictReader(open(out / "case" / "postProcessing" / "coupling.csv")))
    assert len(rows) == 20
    assert all(int(r["n_lost"]) == 2 for r in rows[1:]), [r["n_lost"] for r in rows]
    assert all(int(r["n_particles"]) == 5 for r in rows[1:])


def test_particles_can_leave_the_coupling_and_come_back(tmp_path):
    """Every particle out of FoamCoupling's list for 5 fluid steps, then back: the exchanges with
    an empty fluid box must not leave a stale message (YADE patch 0005; without it the solver
    reads an empty particle message when they return and stops)."""
    from conftest import run_scene
    out = tmp_path / "leave"
    run_scene("pipe_skeleton", str(out), ["leave=5", "fluid_steps=15"], timeout=300)
    n = [int(r["n_particles"]) for r in csv.DictReader(open(out / "case" / "postProcessing" / "coupling.csv"))]
    assert n == [5] * 5 + [0] * 5 + [5] * 5, n


# --- oracles from the literature (independent of the C++ models) ----------------------------
def run_fluid_case(case, out, args, timeout=300):
    from conftest import run_yade
    rc, log, _ = run_yade(os.path.join(REPO, "tests", "fluid_cases.py"), [case, f"out={out}", *args], timeout)
    assert rc == 0, log[-4000:]
    import json
    with open(os.path.join(out, "result.json")) as fh:
        return json.load(fh)


# every Morsi-Alexander breakpoint from both sides (1e-6 apart) and a Reynolds number inside each range
MA_RE = [1e-3, 0.05, 0.5, 5, 50, 500, 3000, 7000, 2e4] + [b * (1 + s * 1e-6) for b in (0.1, 1, 10, 100, 1000, 5000, 1e4)
                                                     for s in (-1, 1)]
# voidage closures: diameters in 3 cm cells giving eps = 0.70 and 0.79 (Ergun side of Gidaspow),
# 0.84, 0.98 and ~1 (Wen-Yu side); Re 1e3 to 2.5e4
VOIDAGE_D = [2.5e-2, 2.2e-2, 2.0e-2, 1.0e-2, 1.0e-3]


@pytest.mark.parametrize("law,voidage", [("MorsiAlexanderDrag", "none"), ("SchillerNaumannDrag", "none"),
                                         ("MorsiAlexanderDrag", "DiFelice"), ("MorsiAlexanderDrag", "Gidaspow"),
                                         ("MorsiAlexanderDrag", "GidaspowBlended")])
def test_drag_models_equal_their_published_forms_on_every_branch(tmp_path, law, voidage):
    """Held spheres, one per 3 cm cell (centreCell: eps = 1 - V_p/V_cell exactly), in a uniform
    1 m/s flow of water: the force each receives at the first exchange (the flow not yet
    disturbed) equals the published drag form (tests/references.py) to 1e-9, on both sides of
    every table breakpoint (so the force jumps there exactly as the table does: 0.4% at Re 1e3,
    2.4% at 1e4) and on both branches of Gidaspow and Schiller-Naumann."""
    ds = [Re * 1e-6 for Re in MA_RE] if voidage == "none" else VOIDAGE_D
    n = len(ds)
    res = run_fluid_case("probe", str(tmp_path / "probe"), [
        f"diameters={','.join(repr(x) for x in ds)}", f"nx={n}", "ny=3", "nz=3", f"lx={0.03 * n!r}", "ly=0.09",
        "lz=0.09", "U_in=1.0", "gravity=0.0", "wall=slip", f"forces={law}", f"voidage={voidage}",
        "void_fraction=centreCell", "fluid_steps=2", "dem_sub=1", "fluid_dt=1e-4"])
    F = np.array(res["F_each"])
    k = int(np.argmax(np.abs(F).sum(axis=(1, 2)) > 0))   # the first exchange that returned forces
    V_cell = 0.03 ** 3
    for i, d in enumerate(ds):
        eps = 1 - np.pi * d ** 3 / 6 / V_cell
        ref = drag_on_held_sphere(law, voidage, d, 1.0, 1000.0, 1e-3, eps)
        assert abs(F[k, i, 0] - ref) < 1e-9 * ref, f"d = {d:.4g} (Re {1e3 * d / 1e-3:.6g}, eps {eps:.3f}): {F[k, i, 0]:.10g} N, published {ref:.10g} N"
        assert abs(F[k, i, 1]) + abs(F[k, i, 2]) < 1e-12 * ref


@pytest.mark.parametrize("U_in", [1e-7, 4.6e-5, 1.0, 4.6])
def test_gidaspow_jumps_at_its_switch_as_published_and_the_blended_closure_does_not(tmp_path, U_in):
    """Held spheres at alpha_f = 0.8 (1 -+ 1e-6), particle Reynolds numbers 2e-3, 1, 2e4 and 1e5: the
    switched closure's force jumps across the switch by its two published forms' ratio (1.12 to 4,
    by Re: coupling/scalePimpleFoam/forceModels/drag.H), to 1e-9; the blended one (Lu Huilin &
    Gidaspow 2003) changes by less than 1e-3 (its slope over 2e-6 of alpha_f is 2e-4)."""
    V_cell = 0.03 ** 3
    eps = [0.8 - 1e-6, 0.8 + 1e-6]
    ds = [(6 * (1 - e) * V_cell / np.pi) ** (1 / 3) for e in eps]
    F = {}
    for voidage in ("Gidaspow", "GidaspowBlended"):
        res = run_fluid_case("probe", str(tmp_path / voidage), [
            f"diameters={','.join(repr(x) for x in ds)}", "nx=2", "ny=3", "nz=3", "lx=0.06", "ly=0.09", "lz=0.09",
            f"U_in={U_in!r}", "gravity=0.0", "wall=slip", "forces=MorsiAlexanderDrag", f"voidage={voidage}",
            "void_fraction=centreCell", "fluid_steps=2", "dem_sub=1", "fluid_dt=1e-4"])
        Fe = np.array(res["F_each"])
        F[voidage] = Fe[int(np.argmax(np.abs(Fe).sum(axis=(1, 2)) > 0)), :, 0]
    ref = [drag_on_held_sphere("MorsiAlexanderDrag", "Gidaspow", d, U_in, 1000.0, 1e-3, e) for d, e in zip(ds, eps)]
    jump = F["Gidaspow"][0] / F["Gidaspow"][1]
    assert abs(jump / (ref[0] / ref[1]) - 1) < 1e-9 and jump > 1.05, (jump, ref[0] / ref[1])
    assert abs(F["GidaspowBlended"][0] / F["GidaspowBlended"][1] - 1) < 1e-3, F["GidaspowBlended"]


BRENNER_ALPHA = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]


@pytest.mark.parametrize("direction", ["along", "shear", "normal"])
def test_wall_corrected_drag_is_faxen_goldman_and_brenner(tmp_path, direction):
    """1 mm spheres at h/a = cosh(alpha) from the y = 0 wall (Brenner's table points) and one at
    h/a = 1.05, inside minGap = 0.1, in water, one-way, drag wallCorrection FaxenBrenner, the
    fluid velocity interpolated to the centre (cellPoint). The force over the free drag:
    along: sphere moved along the wall at 1 mm/s in still water: Faxen's series (to 1e-8, a formula);
    shear: sphere held in the shear flow u = G y (0.1 1/s): Goldman, Cox & Brenner (1967)'s far
           field 1 + 9/16 a/h at u(h) (to 1e-6: the interpolation of a linear field is exact);
    normal: sphere moved towards the wall at 0.1 mm/s: Brenner (1961)'s tabulated exact values
           (to 1e-4, the table's five digits).
    The sphere inside minGap gets the translation factors at h/a = 1.1 (across: Cox & Brenner
    1967's lubrication asymptote, to 1%); the shear factor, finite at contact, its own."""
    a, G = 0.5e-3, 0.1
    hs = [np.cosh(al) for al in BRENNER_ALPHA] + [1.05]
    n = len(hs)
    u_in, v, wall = {"along": (0.0, "1e-3,0,0", "noSlip"), "shear": (G * 0.01, "0,0,0", "noSlip"),
                     "normal": (0.0, "0,-1e-4,0", "noSlip")}[direction]
    res = run_fluid_case("probe", str(tmp_path / "probe"), [
        f"diameters={','.join([repr(2 * a)] * n)}", f"heights={','.join(repr(h * a) for h in hs)}", f"v_p={v}",
        f"nx={n}", "ny=10", "nz=9", f"lx={3e-3 * n!r}", "ly=0.02", "lz=0.018", f"U_in={u_in!r}",
        f"shear={G if direction == 'shear' else 0.0!r}", "gravity=0.0", f"wall={wall}", "forces=MorsiAlexanderDrag",
        "voidage=none", "wall_correction=FaxenBrenner", "min_gap=0.1", "interpolation=cellPoint",
        "two_way=0", "void_fraction=centreCell", "fluid_steps=2", "dem_sub=1", "fluid_dt=1e-4"])
    F = np.array(res["F_each"])
    k = int(np.argmax(np.abs(F).sum(axis=(1, 2)) > 0))
    axis = 1 if direction == "normal" else 0
    for i, h in enumerate(hs):
        speed = {"along": 1e-3, "shear": G * h * a, "normal": 1e-4}[direction]
        free = drag_on_held_sphere("MorsiAlexanderDrag", "none", 2 * a, speed, 1000.0, 1e-3, 1.0)
        ratio = abs(F[k, i, axis]) / free
        hh = max(h, 1.1)
        if direction == "along":
            ref, tol = faxen_parallel(hh), 1e-8
        elif direction == "shear":
            ref, tol = 1 + 9 / 16 / max(h, 1.0), 1e-6   # finite at contact: not floored
        elif i < len(BRENNER_1961):
            ref, tol = BRENNER_1961[i][1], 1e-4
        else:  # inside minGap: Cox & Brenner's a/gap + ln(a/gap)/5 + 0.971 at gap 0.1 a (0.3% below exact)
            ref, tol = 10 + 0.2 * np.log(10) + 0.971, 0.01
        assert abs(ratio - ref) < tol * ref, f"h/a = {h:.5f}: {ratio:.8g} x free drag, reference {ref:.8g}"
        others = [F[k, i, j] for j in range(3) if j != axis]
        assert max(abs(x) for x in others) < 1e-9 * abs(F[k, i, axis]), F[k, i]


# target Re: (fluid dt, fluid steps) so that the run lasts ~8 relaxation times, and the sphere's d
# and the fluid's mu where they are not 1 mm and 1e-3 Pa s (the box scaled to keep cells 10 d).
# The ends of issue 17's particle Reynolds range, coupled: 1e-3 (a 0.1 mm sphere in a fluid 10x
# water's viscosity, 1.18 times the fluid's density) and 1e5 (a 40 mm sphere of 6.9 times the
# fluid's density at 2.5 m/s in a 10 m column: tanh approach, 0.33 s time constant)
SETTLING = {0.5: (2e-3, 300, 1e-3, 1e-3, []), 5: (2e-3, 200, 1e-3, 1e-3, []), 50: (1e-3, 250, 1e-3, 1e-3, []),
            1e-3: (5e-6, 200, 1e-4, 1e-2, ["lx=6e-3", "ly=3e-3", "lz=3e-3"]),
            1e5: (1e-2, 250, 0.04, 1e-3, ["lx=10.0", "ly=1.2", "lz=1.2", "nx=25"])}


@pytest.mark.parametrize("Re", sorted(SETTLING))
def test_settling_sphere_reaches_morsi_alexander_terminal_velocity(tmp_path, Re, report):
    """(rho_p - rho_f) g V = 0.5 rho_f Cd(Re) (pi d^2/4) v_t^2 with v_t = Re nu / d: the density
    giving the target Re comes from the published Cd table, not from our solver. Cells are 10 d
    wide so the particle's own wake barely moves its cell (unresolved coupling)."""
    dt, steps, d, mu, box = SETTLING[Re]
    rho, g = 1000.0, G
    vt = Re * mu / (rho * d)
    rho_p = rho + 0.75 * rho * cd_morsi_alexander(Re) * vt ** 2 / (g * d)
    res = run_fluid_case("settling", str(tmp_path / "s"), [f"rho_p={rho_p!r}", f"fluid_dt={dt}", f"fluid_steps={steps}",
                                                           f"d_p={d!r}", f"mu_f={mu!r}", *box])
    v = -np.array(res["vel"])[:, 0]
    assert np.isfinite(v).all()
    # every step's continuity residual at round-off (the bound of tests/test_extremes.py)
    cont = foam_fields.read_csv(str(tmp_path / "s" / "case" / "postProcessing" / "coupling.csv"))["continuity_local"]
    assert len(cont) == steps and np.all(cont < 1e-6), cont.max()
    tail = v[int(0.9 * len(v)):]
    assert tail.std() < 0.003 * vt, "not settled: v still changes"
    err = abs(tail.mean() - vt) / vt
    report(f"Re {Re:g}: terminal velocity {100 * err:.2f}% from Morsi-Alexander's (rho_p {rho_p:.6g})")
    assert err < 0.03, f"Re {Re}: v = {tail.mean():.5g} m/s, Morsi-Alexander terminal {vt:.5g} m/s ({100 * err:.2f}%)"


def settling_relaxation_time(rho_p, Re, rho=1000.0, mu=1e-3, d=1e-3):
    """m / beta at the terminal velocity of Re (Morsi-Alexander), beta = 3 pi mu d Cd Re / 24."""
    return rho_p * np.pi / 6 * d ** 3 / (np.pi / 8 * mu * d * cd_morsi_alexander(Re) * Re)


@pytest.mark.parametrize("coupling,ratio", [("relaxed", 3.0), ("held", 0.2)])
def test_drag_coupling_reaches_the_terminal_velocity_at_its_exchange_interval(tmp_path, coupling, ratio):
    """Settling at Re 5 (drag and pressure gradient; the density from the published Cd table, as
    above) with the exchange interval a multiple of the sphere's relaxation time m/beta: the
    relaxed drag (applied every DEM step, semi-implicitly) at 3 m/beta with one DEM step per
    exchange, the held force at 0.2. Both within 3% of the Morsi-Alexander terminal velocity. The
    held force at 3 m/beta is an explicit step of 3 relaxation times: it overshoots and diverges
    (bench/drag_relaxation.json); so would an explicit per-step drag at a DEM step of 3 m/beta."""
    Re, rho, mu, d, g = 5.0, 1000.0, 1e-3, 1e-3, G
    vt = Re * mu / (rho * d)
    rho_p = rho + 0.75 * rho * cd_morsi_alexander(Re) * vt ** 2 / (g * d)
    tau = settling_relaxation_time(rho_p, Re)
    dt = ratio * tau
    steps = int(np.ceil(12 * tau / dt))
    res = run_fluid_case("settling", str(tmp_path / "s"), [
        f"rho_p={rho_p!r}", f"fluid_dt={dt!r}", f"fluid_steps={steps}", "forces=MorsiAlexanderDrag,pressureGradient",
        f"drag_coupling={coupling}", "dem_sub=1"])
    v = -np.array(res["vel"])[:, 0]
    tail = v[int(0.75 * len(v)):]
    err = abs(tail.mean() - vt) / vt
    assert tail.std() < 0.003 * vt and err < 0.03, \
        f"{coupling} at {ratio} m/beta: v = {tail.mean():.5g} +- {tail.std():.2g} m/s, terminal {vt:.5g} m/s"


def test_settling_transient_follows_virtual_mass_ode(tmp_path):
    """From rest: (m + C_vm rho_f V) dv/dt = (rho_p - rho_f) V g - F_drag(v), C_vm = 0.5. The
    coupled run follows this ODE; the same ODE without added mass is measurably different."""
    from scipy.integrate import solve_ivp
    rho, mu, d, g, rho_p = 1000.0, 1e-3, 1e-3, G, 1200.0
    V = np.pi / 6 * d ** 3
    res = run_fluid_case("settling", str(tmp_path / "vm"), [f"rho_p={rho_p}", "fluid_dt=1e-3", "fluid_steps=150"])
    t = np.array(res["t"])
    v = -np.array(res["vel"])[:, 0]

    def ode(cvm):
        def f(_, y):
            Re = max(y[0] * d * rho / mu, 1e-12)
            drag = np.pi / 8 * mu * d * cd_morsi_alexander(Re) * Re * y[0]
            return [((rho_p - rho) * V * g - drag) / ((rho_p + cvm * rho) * V)]
        return solve_ivp(f, (0, t[-1]), [0.0], t_eval=t, rtol=1e-9, atol=1e-12).y[0]

    vt = v[-1]
    err_vm = np.abs(v - ode(0.5)).max() / vt
    err_no = np.abs(v - ode(0.0)).max() / vt
    assert err_vm < 0.03, f"coupled run deviates {100 * err_vm:.2f}% of v_t from the virtual-mass ODE"
    assert err_no > 2 * err_vm, f"without added mass the ODE is as close ({100 * err_no:.2f}%): test cannot tell"


@pytest.mark.parametrize("forces,factor", [("virtualMass", 0.5), ("pressureGradient,virtualMass", 1.5)])
def test_held_sphere_in_accelerating_flow_feels_one_and_a_half_displaced_masses(tmp_path, forces, factor):
    """A sphere held in a uniformly accelerating plug flow (slip duct, inlet U_in + a t, one-way)
    feels (1 + C_m) rho_f V_p a with C_m = 1/2 (Taylor 1928; Auton, Hunt & Prud'homme 1988):
    rho_f V_p a from the pressure gradient that accelerates the fluid and C_m rho_f V_p DU_f/Dt
    from the added mass; virtual mass alone gives C_m rho_f V_p a. DU_f/Dt is here the time
    derivative only (U . grad U = 0). Tolerance 1e-3: the linear ramp is exact on a uniform mesh;
    what is left is the inlet's disturbance of an accelerating flow (zeroGradient p), 2e-3 two cells
    from the inlet after 40 steps, below 1e-4 at the probe four cells in."""
    a, rho = 0.5, 1000.0
    res = run_fluid_case("fixed", str(tmp_path / "acc"), [
        f"forces={forces}", "two_way=0", "wall=slip", "gravity=0.0", "U_in=0.01", f"accel={a}", "x0=0.75",
        "void_fraction=centreCell", "fluid_steps=40", "dem_sub=1", "fluid_dt=1e-3"])
    F = np.array(res["F"])[1:, 0]     # the first exchange has no previous field to differentiate
    expected = factor * rho * res["V_p"] * a
    err = np.abs(F / expected - 1).max()
    assert err < 1e-3, f"{forces}: F = {F.min():.6g}..{F.max():.6g} N, (1 + C_m) rho V a = {expected:.6g} N"


BED = dict(rho=1000.0, mu=1e-3, d=0.5e-3, fcc=1.561, nx=8, ny=3)


def run_bed(out, Re_s, voidage="Gidaspow", n_procs=1, extra=()):
    """Fixed FCC bed filling a slip-walled duct; returns (eps, U_s, dp series, hydro force on the bed, A, L_eff)."""
    b = BED
    a = b["fcc"] * b["d"]
    eps = 1 - 4 * np.pi / 6 * b["d"] ** 3 / a ** 3      # lattice geometry
    h = 2 * a                                            # cell = 2 lattice constants: uniform alpha
    nx, ny = b["nx"], b["ny"]
    Us = Re_s * b["mu"] / (b["rho"] * b["d"])
    U_in = Us                # clear fluid enters (alpha_f = 1 on the inlet): the inlet U is superficial
    res = run_fluid_case("packed_bed", out, [
        f"d_p={b['d']}", f"fcc={b['fcc']}", f"lx={nx * h!r}", f"ly={ny * h!r}", f"lz={ny * h!r}", f"nx={nx}", f"ny={ny}",
        f"nz={ny}", f"U_in={U_in!r}", "wall=slip", "gravity=0.0", "forces=MorsiAlexanderDrag,pressureGradient",
        f"voidage={voidage}", f"fluid_dt={0.5 * h * eps / U_in!r}", "fluid_steps=15", "dem_sub=1", f"n_procs={n_procs}",
        *extra])
    assert res["n_particles"] + res["n_deposit"] == 4 * (2 * nx) * (2 * ny) ** 2
    _, dp = read_dp(os.path.join(out, "case"))
    return eps, Us, dp, res["F"][-1][0], (ny * h) ** 2, nx * h - h / 2   # inlet p: first cell, half a cell in


@pytest.mark.parametrize("Re_s,coupling", [(0.5, "held"), (5, "held"), (20, "held"), (50, "held"), (5, "relaxed")])
def test_fixed_packed_bed_pressure_drop_is_ergun(tmp_path, Re_s, coupling):
    """A fixed FCC bed (eps = 0.449) filling a slip-walled duct, Gidaspow closure (Ergun below
    alpha_f = 0.8): the assembly of the closure into the coupled solver (not a validation of
    Ergun: for that see bench/closures_vs_ergun.json against Beetstra et al. 2007). The fluid's
    pressure gradient equals Ergun's at the superficial velocity to the discretisation error: the
    bed's inlet half cell (h/2 of the length L over which dp is read), where clear fluid enters
    and the interstitial velocity that the inertial term depends on is not yet uniform, so
    tolerance = (h / 2L) x the inertial share of Ergun + 1e-3 (solver and steadiness). The fluid
    force on the particles (drag + pressure gradient) balances dp * A. Relaxed drag coupling: the
    drag applied each DEM step and its mean fed back, the same numbers."""
    eps, Us, dp, F, A, L = run_bed(str(tmp_path / "bed"), Re_s, extra=[f"drag_coupling={coupling}"])
    assert abs(dp[-1] - dp[-3]) < 1e-4 * dp[-1], "not steady"
    ergun = ergun_gradient(eps, Us, BED["rho"], BED["mu"], BED["d"])
    inertial = ergun - ergun_gradient(eps, Us, 0.0, BED["mu"], BED["d"])
    h = 2 * BED["fcc"] * BED["d"]
    tol = h / (2 * L) * inertial / ergun + 1e-3
    grad = dp[-1] / L
    assert abs(grad - ergun) < tol * ergun, \
        f"Re_s {Re_s}: dp/L = {grad:.5g} Pa/m, Ergun {ergun:.5g} Pa/m (tolerance {100 * tol:.2f}%)"
    # momentum balance of the duct (slip walls carry nothing): particles carry dp * A
    assert abs(F - dp[-1] * A) < 0.01 * dp[-1] * A, f"particle force {F:.5g} N vs dp*A {dp[-1] * A:.5g} N"


def test_serial_and_two_rank_pressure_drop_agree(tmp_path):
    """Same bed on 1 and 2 fluid ranks (linear solvers to 1e-12 absolute, foam_cases/conduit/system/
    fvSolution): particles straddling the processor boundary, the kernel solved across it."""
    _, _, dp1, F1, _, _ = run_bed(str(tmp_path / "np1"), 5)
    _, _, dp2, F2, _, _ = run_bed(str(tmp_path / "np2"), 5, n_procs=2)
    assert len(dp1) == len(dp2)
    rel = np.abs(dp2 - dp1).max() / abs(dp1[-1])
    assert rel < 1e-5, f"serial vs 2 ranks: dp differs by {rel:.2e} relative"
    assert abs(F2 - F1) < 1e-5 * abs(F1), (F1, F2)


def _kernel_run(tmp_path, name, n, pos, extra=(), h=1e-3):
    out = tmp_path / name
    L = n * h
    res = run_fluid_case("fixed", str(out), [
        f"lx={L!r}", f"ly={L!r}", f"lz={L!r}", f"nx={n}", f"ny={n}", f"nz={n}", "d_p=0.2e-3",
        f"x0={pos[0]}", f"y0={pos[1]}", f"z0={pos[2]}", "gravity=0.0", "forces=MorsiAlexanderDrag",
        "fluid_steps=2", "dem_sub=1", *extra])
    case = out / "case"
    alpha = foam_fields.read_internal_field(str(case / foam_case.latest_time(str(case)) / "alphap"))
    return res, np.asarray(alpha)


@pytest.mark.parametrize("h", [1e-3, 0.5e-3])
def test_void_fraction_kernel_conserves_volume_with_width_from_cell_size(tmp_path, h):
    """The diffusion kernel (1 - D lap) alpha = alpha_host, D = b^2/2, has per-axis variance 2D =
    b^2 exactly on a uniform lattice (second derivative of its Fourier symbol 1/(1 + D k^2)), with
    b = widthFactor * cell size: halving the cells halves the width. Its integral is the particle
    volume."""
    n = 16   # the particle sits 7.5 cells from the walls: the kernel's tail is not truncated
    res, a = _kernel_run(tmp_path, "k", n, [(n // 2 + 0.5) / n] * 3, h=h)
    V = h ** 3
    x = np.array(res["cell_centres"])
    total = (a * V).sum()
    assert abs(total - res["V_p"]) < 1e-7 * res["V_p"], f"integral {total:.6g} vs particle volume {res['V_p']:.6g}"
    c = np.array(res["centres"][0])
    var = ((x - c) ** 2 * (a * V)[:, None]).sum(0) / total
    assert np.allclose(var, h ** 2, rtol=0.01, atol=0), f"variance per axis {var} vs b^2 = {h ** 2}"


def test_void_fraction_kernel_puts_no_volume_outside_the_fluid(tmp_path):
    res, a = _kernel_run(tmp_path, "corner", 10, [0.05, 0.05, 0.05])
    total = (a * 1e-9).sum()
    assert abs(total - res["V_p"]) < 1e-7 * res["V_p"], f"corner particle: {total:.6g} in the fluid of {res['V_p']:.6g}"
    assert a.min() >= -1e-12


def test_over_packed_cells_are_floored_and_reported(tmp_path):
    """200 spheres of 0.2 mm in one 1 mm cell: alpha_p = 0.84 > 1 - alphaMin (0.8)."""
    res, a = _kernel_run(tmp_path, "packed", 10, [0.55] * 3, ["n_clump=200", "void_fraction=centreCell"])
    assert abs(a.max() - 200 * res["V_p"] / 1e-9) < 1e-9
    rows = foam_fields.read_csv(str(tmp_path / "packed" / "case" / "postProcessing" / "coupling.csv"))
    assert rows["n_overpacked"][-1] == 1
    alphaf = foam_fields.read_internal_field(str(tmp_path / "packed" / "case" / foam_case.latest_time(
        str(tmp_path / "packed" / "case")) / "alphaf"))
    assert abs(np.min(alphaf) - 0.2) < 1e-12


def test_realizable_ke_pipe_matches_stock_pimplefoam(tmp_path):
    """Turbulent straight pipe, Re = 2e4, realizable k-epsilon with wall functions (first cell
    y+ ~ 60). The developed pressure gradient (second half of a 40 D pipe) of our solver equals
    stock pimpleFoam's on the same case within 1%, and it is turbulent: above 4 times the laminar
    32 mu U / D^2 (Blasius, f = 0.316 Re^-0.25, gives 8.3 times). Known gap, not claimed: this
    coarse 4 x 4 + 2-ring section with wall functions is 16% below Blasius (measured), stock
    pimpleFoam alike, so the case validates our solver against OpenFOAM's, not the RANS model."""
    import shutil
    rho, nu, U, D, L = 1000.0, 1e-6, 1.0, 20e-3, 0.8
    tube = Tube(Straight(L), D / 2, n_core=4, n_ring=2, cell_length=10e-3)
    case = yadefoam.prepare_case("conduit", str(tmp_path / "ke"), tube, yadefoam.case_values(
        rho=rho, mu=nu * rho, initial_U=(U, 0, 0), inlet_U=(U, 0, 0), end_time=2.4, fluid_dt=4e-3, write_interval=600,
        flow="realizableKE", U_ref=U, turbulence_intensity=0.05, turbulence_length=0.07 * D))
    stock = str(tmp_path / "stock")
    shutil.copytree(case, stock)
    from conftest import side_by_side
    side_by_side(lambda run: run(), (lambda: run_fluid_alone(case, timeout=600),      # ours and stock pimpleFoam at once
                                     lambda: foam_case.foam_run(["pimpleFoam"], stock)))   # Debian OpenFOAM v1912 (/usr/bin)
    x = tube.cell_centres()[:, 0]
    m = (x > 0.5 * L) & (x < 0.95 * L)

    def gradient(c):
        p = rho * foam_fields.read_internal_field(os.path.join(c, foam_case.latest_time(c), "p"))
        return -np.polyfit(x[m], p[m], 1)[0]

    ours, ref = gradient(case), gradient(stock)
    assert abs(ours - ref) < 0.01 * ref, f"ours {ours:.4g} Pa/m, stock pimpleFoam {ref:.4g} Pa/m"
    laminar = 32 * nu * rho * U / D ** 2
    assert ours > 4 * laminar, f"dp/L = {ours:.4g} Pa/m: not turbulent (laminar {laminar:.4g} Pa/m)"


def _start_long_settling(out):
    """A coupled run that would last minutes; returns (process, case dir) once the fluid steps."""
    import time
    from conftest import YADE
    proc = subprocess.Popen([YADE, "-n", "-x", os.path.join(REPO, "tests", "fluid_cases.py"), "settling", f"out={out}",
                             "fluid_steps=1000000"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    case = os.path.join(out, "case")
    csv_path = os.path.join(case, "postProcessing", "coupling.csv")
    t0 = time.time()
    while time.time() - t0 < 120:
        if os.path.exists(csv_path) and sum(1 for _ in open(csv_path)) > 5:
            return proc, case
        assert proc.poll() is None, proc.stdout.read()[-3000:]
        time.sleep(0.2)
    proc.kill()
    pytest.fail("coupled run did not start stepping within 120 s")


def _gone(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] == "Z"
    except FileNotFoundError:
        return True


@pytest.mark.parametrize("victim", ["fluid", "yade"])
def test_a_crash_on_either_side_ends_the_other_within_seconds(tmp_path, victim):
    import signal
    import time
    proc, case = _start_long_settling(str(tmp_path / victim))
    fluid_pid = int(open(os.path.join(case, ".fluid.0.pid")).read())
    yade_pid = int(open(os.path.join(case, ".yade.pid")).read())
    rows_before = sum(1 for _ in open(os.path.join(case, "postProcessing", "coupling.csv")))
    os.kill(fluid_pid if victim == "fluid" else yade_pid, signal.SIGKILL)
    t0 = time.time()
    other = yade_pid if victim == "fluid" else fluid_pid
    while not _gone(other) and time.time() - t0 < 15:
        time.sleep(0.1)
    elapsed = time.time() - t0
    if proc.poll() is None:
        proc.wait(timeout=15)
    assert _gone(other), f"{'YADE' if victim == 'fluid' else 'the fluid solver'} still running 15 s after the crash"
    assert elapsed < 5, f"the other side took {elapsed:.1f} s to exit"
    assert proc.returncode != 0
    # what was written before the crash is still there
    assert sum(1 for _ in open(os.path.join(case, "postProcessing", "coupling.csv"))) >= rows_before


def saffman_mei(d, rho, mu, ur, shear):
    """Saffman (1965) lift 1.615 d^2 sqrt(mu rho) u_r sqrt(G), Mei (1992) correction."""
    nu = mu / rho
    Rep, Rew = ur * d / nu, shear * d ** 2 / nu
    b = 0.5 * Rew / Rep
    f = (1 - 0.3314 * b ** 0.5) * np.exp(-0.1 * Rep) + 0.3314 * b ** 0.5 if Rep <= 40 else 0.0524 * (b * Rep) ** 0.5
    return 1.615 * d ** 2 * (mu * rho) ** 0.5 * ur * shear ** 0.5 * f


@pytest.mark.parametrize("U0", [0.01, 0.05])
def test_saffman_mei_lift_on_a_sphere_held_in_shear_flow(tmp_path, U0):
    """A sphere held still at a cell centre in u_x = U0 + G (y - ly/2), G = 5/s (Re_p = 10.5 and
    52.5: both branches of Mei's factor): lift along +y (towards the faster fluid, the lagging
    particle's side) with the magnitude of Saffman-Mei within 3%."""
    d, rho, mu, G = 1e-3, 1000.0, 1e-3, 5.0
    res = run_fluid_case("fixed", str(tmp_path / "lift"), [
        "lx=20e-3", "ly=10e-3", "lz=10e-3", "nx=20", "ny=10", "nz=10", f"d_p={d}", "x0=0.525", "y0=0.55", "z0=0.55",
        f"U_in={U0}", f"shear={G}", "wall=slip", "gravity=0.0", "forces=SaffmanMeiLift", "fluid_steps=3", "dem_sub=1",
        "fluid_dt=1e-3"])
    F = np.array(res["F"][0])   # first exchange: the undisturbed shear flow (its reaction then perturbs the cell)
    ur = U0 + G * (0.55 - 0.5) * 10e-3
    expect = saffman_mei(d, rho, mu, ur, G)
    assert F[1] > 0 and abs(F[0]) < 1e-3 * F[1] and abs(F[2]) < 1e-3 * F[1], F
    assert abs(F[1] - expect) < 0.03 * expect, f"lift {F[1]:.4g} N, Saffman-Mei {expect:.4g} N"


def test_rotational_drag_spins_a_sphere_up_to_half_the_fluid_vorticity(tmp_path):
    """A sphere free to spin (translations held) in a shear flow, u_x = U0 + G (y - ly/2) at the
    start (U0 = 0.05 m/s, G = 5/s): rotationalDrag's torque pi mu d^3 (curl(u)/2 - omega) spins
    it from rest up to half the local vorticity, with time constant rho_p d^2/(60 mu) = 0.033 s.
    After 8 time constants omega_z equals half the vorticity of the fluid's own final field at
    the sphere's cell (central differences, which is what Gauss-linear curl gives on this uniform
    mesh; the shear there has drifted 3% by then) within 1%. A torque with curl(u) instead of
    curl(u)/2 would end near -G, one without the fluid's rotation at 0."""
    d, rho_p, mu, G = 1e-3, 2000.0, 1e-3, 5.0
    out = tmp_path / "spin"
    res = run_fluid_case("fixed", str(out), [
        "lx=20e-3", "ly=10e-3", "lz=10e-3", "nx=20", "ny=10", "nz=10", f"d_p={d}", f"rho_p={rho_p}", "x0=0.525",
        "y0=0.55", "z0=0.55", "U_in=0.05", f"shear={G}", "wall=slip", "gravity=0.0", "forces=rotationalDrag", f"mu_f={mu}",
        "spin_free=1", "fluid_steps=270", "dem_sub=1", "fluid_dt=1e-3"], timeout=600)
    w = np.array(res["angVel"])[-1]
    case = str(out / "case")
    U = foam_fields.read_internal_field(os.path.join(case, foam_case.latest_time(case), "U"))
    c = np.array(res["cell_centres"])

    def u(i, j, k):
        return U[np.argmin(((c - (np.array([i, j, k]) + 0.5) * 1e-3) ** 2).sum(1))]
    curl_z = (u(11, 5, 5)[1] - u(9, 5, 5)[1]) / 2e-3 - (u(10, 6, 5)[0] - u(10, 4, 5)[0]) / 2e-3
    assert -1.1 * G < curl_z < -0.9 * G, curl_z   # still the shear flow
    assert abs(w[2] - curl_z / 2) < 0.01 * abs(curl_z / 2), (w, curl_z)
    assert abs(w[0]) + abs(w[1]) < 1e-3 * G / 2, w


@pytest.mark.parametrize("two_way,coupling,deposit", [(True, "held", 0.0), (False, "held", 0.0), (True, "relaxed", 0.5)])
def test_fluid_momentum_balance_closes_only_when_two_way(tmp_path, two_way, coupling, deposit):
    """Control volume: the fluid in the slip-walled duct around a held FCC bed (eps = 0.449,
    Re_s = 0.5, centreCell, steady, no gravity). x-momentum of the fluid (model A: the fluid
    carries -alpha_f grad p, the particles get -V_p grad p and the drag D):
        0 = (p_in - p_out) A - tau_w A_w - (J_out - J_in) - D + sum_p V_p grad p
          = dp A - 0 - (J_out - J_in) - F_YADE,
    because sum_c alpha_p V_c grad p_c = sum_p V_p grad p_c with centreCell, so the pressure
    gradient force that model A does not feed back cancels the part of -alpha_f grad p that is
    missing from -grad p: F_YADE, the drag plus pressure-gradient force YADE received, equals
    dp A minus the momentum flux out minus in, J_out - J_in = rho U_s^2 A (1/eps - 1) for plug
    flow. Tolerance: that flux itself (5e-5 of dp A), the size of the plug-flow estimate's error.
    A one-way run (twoWay false: the fluid does not feel the bed) breaks the balance. With the
    downstream half of the bed as deposit crystals of the fluid (not YADE bodies) and the drag
    relaxed, F_YADE + the fluid's force on the deposit closes it, and F_YADE alone is half short."""
    out = str(tmp_path / "bed")
    eps, Us, dp, F, A, L = run_bed(out, 0.5, extra=[
        "void_fraction=centreCell", f"two_way={int(two_way)}", f"drag_coupling={coupling}", f"deposit_part={deposit}"])
    flux = BED["rho"] * Us ** 2 * A * (1 / eps - 1)
    import json
    res = json.load(open(os.path.join(out, "result.json")))
    if deposit:
        assert res["n_deposit"] > 0.4 * (res["n_deposit"] + res["n_particles"])
        assert abs(F - (dp[-1] * A - flux)) > 0.3 * dp[-1] * A, "YADE's bodies alone balance: the deposit is not felt"
        F += res["F_deposit"][0]
    residual = abs(F - (dp[-1] * A - flux))
    if two_way:
        assert abs(dp[-1] - dp[-3]) < 1e-6 * dp[-1], "not steady"
        assert residual < flux, f"F_YADE {F:.8g} N, dp A - flux {dp[-1] * A - flux:.8g} N (flux {flux:.3g} N)"
    else:
        assert residual > 100 * flux, f"one-way run balances: F_YADE {F:.8g} N, dp A {dp[-1] * A:.8g} N"


# --- turbulent dispersion (issue 16: the crystals' walk in a RAS flow) -------------------------
def _frozen_turbulence_walk(tmp_path, name, steps_per_T, n_T, dem_dt=2e-4, **extra):
    """Tracers (50 um, tau_p = 0.14 ms: 1/300 of T_L) at the centre of a box of
    fluid at rest whose k and epsilon are frozen (fvOptions); returns (t, msd per component, D, T_L)
    with D = nu_t/Sc_t from the solver's own nu_t and T_L = D/(2k/3). DEM step 1.4 tau_p (the relaxed
    drag is implicit; 5e-5 s gave the same msd ratios to 3 digits: -1.1%, +2.0%, -0.6%)."""
    k, eps, sct = 1e-4, 1e-3, 0.9
    T_guess = 0.25 * k ** 2 / eps / sct / (2 * k / 3)   # realizable k-epsilon at rest: C_mu = 1/A0 = 0.25
    dt = T_guess / steps_per_T
    sub = max(1, int(round(dt / dem_dt)))
    args = [f"k={k!r}", f"epsilon={eps!r}", f"sct={sct!r}", "dispersion=LangevinRAS", "d_p=5e-5", "rho_p=1000.0",
            "gravity=0.0", "forces=MorsiAlexanderDrag", "drag_coupling=relaxed", "two_way=0", "U_in=0.0",
            "nx=12", "ny=6", "nz=6", "n_side=16", f"fluid_dt={dt!r}", f"dem_sub={sub}",
            f"fluid_steps={int(round(n_T * steps_per_T))}"] + [f"{a}={v}" for a, v in extra.items()]
    res = run_fluid_case("dispersion", str(tmp_path / name), args, timeout=600)
    case = tmp_path / name / "case"
    last = max((d for d in os.listdir(case) if d.replace(".", "").replace("e-", "").isdigit() and float(d) > 0), key=float)
    nut = foam_fields.read_internal_field(str(case / last / "nut"))
    kf = foam_fields.read_internal_field(str(case / last / "k"))
    assert np.allclose(kf, k, rtol=1e-9), "the fvOptions constraint did not freeze k"
    D = float(np.mean(nut)) / sct
    assert np.allclose(nut, np.mean(nut), rtol=1e-6), "nu_t is not uniform: the reference needs it uniform"
    return np.array(res["t"]), np.array(res["msd"]), D, D / (2 * k / 3)


def taylor_msd(t, D, T):
    """Taylor (1921): a velocity with variance sigma^2 and exponential autocorrelation exp(-t/T)
    gives a mean squared displacement 2 D [t - T (1 - exp(-t/T))] per component, D = sigma^2 T."""
    return 2 * D * (t - T * (1 - np.exp(-t / T)))


@pytest.mark.parametrize("steps_per_T", [10.0, 0.5])
def test_dispersion_is_taylors_at_any_fluid_step(tmp_path, steps_per_T):
    """LangevinRAS in frozen homogeneous turbulence: the tracers' mean squared displacement follows
    Taylor's curve with the turbulence model's diffusivity nu_t/Sc_t, with the fluid step at
    T_L/10 (the ballistic start resolved) and at 2 T_L (the walk's fluctuation held for two
    Lagrangian times: the exact interval mean keeps it right; holding the value at the step's
    start gives D x 1.31 there). 4096 tracers, 3 components: the sample variance's relative
    standard error is sqrt(2/12288) = 1.3%; tolerance 5% (3.9 standard errors)."""
    t, msd, D, T = _frozen_turbulence_walk(tmp_path, f"walk{steps_per_T:g}", steps_per_T, 12.0)
    ref = taylor_msd(t, D, T)
    got = msd.mean(axis=1)
    assert t[-1] > 10 * T
    if steps_per_T > 1:   # the ballistic start: sigma^2 t^2 at t << T (tests sigma, not only D)
        i = np.searchsorted(t, 0.5 * T)
        assert abs(got[i] / ref[i] - 1) < 0.05, f"at t = {t[i] / T:.2f} T_L: msd {got[i]:.4g}, Taylor {ref[i]:.4g}"
    err = got[-1] / ref[-1] - 1
    assert abs(err) < 0.05, f"after {t[-1] / T:.1f} T_L: msd {got[-1]:.4g} m2, Taylor {ref[-1]:.4g} m2 ({100 * err:+.1f}%)"
    # isotropic: each component on its own (standard error 2.2%, 4 of them)
    assert np.all(np.abs(msd[-1] / ref[-1] - 1) < 0.09), msd[-1] / ref[-1]


def _inhomogeneous_walk(tmp_path, drift, eps, steps_per_T, n_T, dem_dt, seed=1, n_long=64):
    """Tracers spread evenly along a box of fluid at rest whose frozen k varies along x as
    k0 (1 + 0.6 sin(2 pi x / 20 mm)), epsilon uniform (so sigma varies 2x, T_L 4x, D 16x), for
    n_T mean Lagrangian times T0; returns (result, lambda)."""
    k0, sct, lam = 1.35e-3, 0.9, 0.02
    T0 = 0.25 * 1.5 / sct * k0 / eps   # T_L = D/sigma^2 = C_mu k^2/(Sc_t eps) / (2k/3), C_mu = 0.25 at rest
    dt, t_end = T0 / steps_per_T, n_T * T0
    args = [f"k={k0!r}", f"epsilon={eps!r}", f"sct={sct!r}", "k_wave=0.6", f"k_period={lam!r}", f"drift={drift}",
            "dispersion=LangevinRAS", "d_p=5e-5", "rho_p=1000.0", "gravity=0.0", "forces=MorsiAlexanderDrag",
            "drag_coupling=relaxed", "two_way=0", "U_in=0.0", "lx=0.1", "ly=0.08", "lz=0.08",
            "nx=250", "ny=4", "nz=4", f"n_long={n_long}", "n_side=16", f"fluid_dt={dt!r}",
            f"dem_sub={max(1, int(round(dt / dem_dt)))}", f"fluid_steps={int(round(t_end / dt))}", f"walk_seed={seed}"]
    name = f"{drift}{seed}"
    res = run_fluid_case("dispersion", str(tmp_path / name), args, timeout=900)
    case = tmp_path / name / "case"
    last = max((d for d in os.listdir(case) if d.replace(".", "").replace("e-", "").isdigit() and float(d) > 0), key=float)
    x = np.array(res["cell_centres"])[:, 0]
    k_ref = k0 * (1 + 0.6 * np.sin(2 * np.pi * x / lam))
    assert np.allclose(foam_fields.read_internal_field(str(case / last / "k")), k_ref, rtol=1e-6), "k is not frozen"
    nut = foam_fields.read_internal_field(str(case / last / "nut"))
    assert np.allclose(nut, 0.25 * k_ref ** 2 / eps, rtol=1e-3), "nu_t is not C_mu k^2/epsilon (C_mu = 0.25 at rest)"
    return res, lam


# (epsilon, fluid steps per mean T_L, run length in T_L, DEM step): a = dt/T_L 0.07-0.26 with the
# walk's rms step per fluid step 0.10 of k's length lambda/(2 pi), and a = 0.65-2.6 with steps of
# 0.22 (T_L 4x shorter). Tracers 1/700 of T_L, DEM step 29 tau_p (the relaxed drag is implicit:
# the tracer takes the fluid velocity seen, which changes once per fluid step; pooled ratios at
# 3 tau_p 0.976 / 0.975, uncorrected 1.51 / 2.1; at 29 tau_p 0.976 / 0.975, 1.55 / 2.16; at a 0.1
# tau_p/3 gave 3 tau_p's ratios to 3 digits).
# Steps of 0.84 (a 0.65-2.6 at the first epsilon) over-correct: 0.84 (README).
WELL_MIXED_CASES = {"a 0.1": (5.625e-3, 10.0, 4.0, 4e-3), "a 1": (0.0211, 1.0, 40.0, 4e-3)}


@pytest.mark.parametrize("case", list(WELL_MIXED_CASES))
def test_dispersion_keeps_uniform_tracers_uniform_where_turbulence_varies(tmp_path, case, report):
    """Thomson's (1987) well-mixed condition: tracers spread evenly stay even whatever k and
    nu_t do. Frozen k varying 4x along x (sigma 2x, T_L 4x, D 16x): after 4-40 mean T_L (the
    tracers cross the bands: rms displacement checked > a quarter period) the count in the
    low-k half of the middle two periods over the count in the high-k half (from the same start
    counts) stays 1 within 3 Poisson standard errors with the wellMixed drift; the uncorrected
    walk, in the same run, collects tracers in the low-k half (more than 5 standard errors:
    the test can see the effect it guards against). wellMixed pools 2 seeds (16384 tracers each;
    measured at a 0.1: 0.951 and 1.001, SE 0.022 each, the uncorrected walk 1.51; at a 1: 0.973 and
    0.978, uncorrected 2.1). The uncorrected walk's effect is 20-50 of its standard errors, so it
    runs a quarter of the tracers (SE about 0.05: still 10 or more). The valve's walk runs at
    a < 0.2 with steps of 0.02 cell."""
    L = np.array([0.1, 0.08, 0.08])

    def counts(p, keep, lam):
        x = p[keep, 0]
        mid = (x >= 0.03) & (x < 0.07)
        low = np.sin(2 * np.pi * x / lam) < 0
        return np.array([np.sum(mid & low), np.sum(mid & ~low)])
    ratio = {}
    for drift, seeds, n_long in (("wellMixed", (1, 2), 64), ("none", (1,), 16)):
        start, end = np.zeros(2), np.zeros(2)
        for seed in seeds:
            res, lam = _inhomogeneous_walk(tmp_path, drift, *WELL_MIXED_CASES[case], seed=seed, n_long=n_long)
            p0, p1 = np.array(res["centres"]), np.array(res["pos_all"])
            inside = np.all((p1 > 0) & (p1 < L), axis=1)   # a tracer that left the mesh lost its fluid
            rms = np.sqrt(np.mean((p1[inside, 0] - p0[inside, 0]) ** 2))
            assert rms > lam / 4, f"{drift}: tracers moved {1e3 * rms:.2f} mm rms: they did not cross the bands"
            start += counts(p0, np.ones(len(p0), bool), lam)
            end += counts(p1, inside, lam)
        lo1, hi1 = end
        r = (lo1 / hi1) / (start[0] / start[1])
        se = np.sqrt(1 / lo1 + 1 / hi1)
        ratio[drift] = (r, se, lo1, hi1)
        report(f"{drift}: low/high count ratio {r:.3f} (SE {se:.3f})")
    r, se, lo, hi = ratio["wellMixed"]
    assert abs(r - 1) < 3 * se, f"wellMixed: low/high count ratio {r:.3f} (SE {se:.3f}; {lo} vs {hi})"
    r, se, lo, hi = ratio["none"]
    assert r - 1 > 5 * se, f"drift none: ratio {r:.3f} (SE {se:.3f}): the uncorrected walk should collect in low k"
