"""Issue 16, item 1: the valve mock-up's geometry (scaledem/geometry/valve.py, SPEC.md section 3b), meshed
by gmsh for OpenFOAM (gmshToFoam, the seams a rotational cyclic pair) and as YADE facets from the
same wall faces, against the dimensions of the SPEC's table."""
import math
import os
import sys

import numpy as np
import pytest

from conftest import REPO

sys.path.insert(0, REPO)
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.foamio import case as foam_case  # noqa: E402
from scaledem.geometry.valve import Valve, coarsened  # noqa: E402
from scaledem.study import scene_file  # noqa: E402

pytest.importorskip("gmsh", reason="python3-gmsh (toolchain/packages.txt) is not installed")

MM = 1e-3
Q_PRINTED = 14.4 / 86400   # m3/s: the seed's 14.4 m3/day
SSV = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml"))
G = SSV["geometry"]["valve"]
R_CASING, R_HOUSING, R_BORE, R_DUCT, R_PORT = 110.25 * MM, 88.9 * MM, 55.0 * MM, 62.15 * MM, 16.0 * MM


@pytest.fixture(scope="module")
def sector(tmp_path_factory):
    case = str(tmp_path_factory.mktemp("valve_sector"))
    v = Valve(G, flow_rate=Q_PRINTED)
    v.write_polymesh(os.path.join(case, "constant", "polyMesh"))
    return v, case, foam_case.check_mesh(case)


@pytest.mark.coupled
def test_valve_sector_mesh_passes_checkmesh_with_rotational_cyclic_seams(sector):
    """The 45 deg sector: checkMesh passes, the two seams are one cyclic pair with a rotational
    transform whose points match (to 1e-9 m: meshed as rotated copies), and the mesh's volume is
    the SPEC geometry's (annulus, bore from the sump to the ledge, duct, two ports through the
    sleeve wall: 1.0 L per sector, SPEC.md 3b) within 0.5% (curved walls faceted at 3-6 mm cells
    lose about (h/R)^2). A missing port, a closed ledge step or a seam left as a wall fails it."""
    v, case, log = sector
    assert "Mesh OK." in log
    boundary = open(os.path.join(case, "constant", "polyMesh", "boundary")).read()
    assert boundary.count("type            cyclic;") == 2 and "transform       rotational;" in boundary
    match = float(log.split("Coupled point location match (average ")[1].split(")")[0])
    assert match < 1e-9, match
    total = float(log.split("Total volume = ")[1].split(".  ")[0].rstrip("."))
    f = 45 / 360
    ref = (f * math.pi * ((R_CASING ** 2 - R_HOUSING ** 2) * 0.250 + R_BORE ** 2 * (0.190 - 0.060) + R_DUCT ** 2 * (0.450 - 0.190))
           + 2 * math.pi * R_PORT ** 2 * (R_HOUSING - R_BORE))
    assert abs(total - ref) < 5e-3 * ref, (total, ref)
    assert abs(ref - 8.1e-3 / 8) < 0.03 * 8.1e-3 / 8   # the SPEC's rounded 1.0 L per sector (8.1 L whole)


def test_valve_wall_regions_are_the_spec_surfaces(sector):
    """The YADE facets are the fluid mesh's wall faces (as many, same area) and carry the SPEC's
    regions, each with the area of the surfaces it names (within 10%: faceting, and the trim
    band's edges): trim = the two port bores (2 pi r_p x wall thickness each) and the 5 mm bands
    around their four edges on the bore and housing walls; ledge = the step's face and the duct
    wall 20 mm above it; sump = the bore's bottom and its wall up to z = 84 mm. The facets point
    out of the fluid: 0.5 mm behind each facet's centre is fluid and 0.5 mm in front is not, from
    the dimensions (the facets are off the curved walls by their sagitta, < 0.1 mm; those within
    0.5 mm of an edge may see the other side, 1% of them allowed), so a wall facing the wrong way
    (the housing's are 20% of them) fails it."""
    v, case, _ = sector
    tris, region, names = v.wall_regions()
    region = np.array(region)
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    area = 0.5 * np.linalg.norm(n, axis=1)
    boundary = open(os.path.join(case, "constant", "polyMesh", "boundary")).read()
    n_wall = int(boundary.split("wall\n")[1].split("nFaces")[1].split(";")[0])
    assert len(tris) == n_wall
    assert set(region) == set(names)
    f = 45 / 360
    t = R_HOUSING - R_BORE
    band = math.pi * ((R_PORT + 5 * MM) ** 2 - R_PORT ** 2)
    ref = dict(trim=2 * (2 * math.pi * R_PORT * t + 2 * band),
               ledge=f * (math.pi * (R_DUCT ** 2 - R_BORE ** 2) + 2 * math.pi * R_DUCT * 0.020),
               sump=f * (math.pi * R_BORE ** 2 + 2 * math.pi * R_BORE * (0.084 - 0.060)))
    for name, a in ref.items():
        got = area[region == name].sum()
        assert abs(got - a) < 0.10 * a, (name, got, a)
    c = tris.mean(axis=1)
    unit = n / np.linalg.norm(n, axis=1)[:, None]
    ok = v._inside(c - 0.5 * MM * unit) & ~v._inside(c + 0.5 * MM * unit)
    assert ok.mean() > 0.99, (ok.mean(), c[~ok][:5])


def test_the_sliding_gap_band_is_the_port_walls_around_the_sleeve_od(sector):
    """scaledem/analysis/actuation's band: the port-wall facets within +-5 mm of r = sleeve_od/2 have the
    area of two port bores' strips, 2 x 2 pi r_p x 10 mm (within 15%: the band's two edges cut 3 mm
    facets), all in the trim region; a band taken at the housing's radius (half of it outside the
    port) or one that also takes the bore's or housing's walls fails it."""
    v, _, _ = sector
    tris, region, _ = v.wall_regions()
    band = v.sliding_gap_facets(tris, 5 * MM)
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    ref = 2 * 2 * math.pi * R_PORT * 10 * MM
    assert abs(area[band].sum() - ref) < 0.15 * ref, (area[band].sum(), ref)
    assert set(np.array(region)[band]) == {"trim"}
    r = np.hypot(*tris[band].mean(axis=1)[:, :2].T)
    assert np.all(np.abs(r - G["sleeve_od"] / 2) < 5 * MM)


@pytest.mark.coupled
def test_the_whole_valve_is_eight_sectors(tmp_path):
    """sector = 360: the whole valve (16 ports, no seams), coarse: checkMesh passes and its
    volume is 8 sectors' within 1% (the coarse check of the 8-fold symmetry's geometry)."""
    case = str(tmp_path / "whole")
    v = Valve(dict(G, sector=360.0, cell_size=0.012, port_cell_size=0.006))
    v.write_polymesh(os.path.join(case, "constant", "polyMesh"))
    log = foam_case.check_mesh(case)
    assert "cyclic" not in open(os.path.join(case, "constant", "polyMesh", "boundary")).read()
    total = float(log.split("Total volume = ")[1].split(".  ")[0].rstrip("."))
    assert abs(total - 8 * Valve(G).nominal_volume()) < 0.01 * total, (total, 8 * Valve(G).nominal_volume())


@pytest.mark.parametrize("key, value, words", [("bore_diameter", -0.1, "bore_diameter"),
                                               ("sector", 50.0, "sector"),
                                               ("duct_id", 0.2, "duct_id"),
                                               ("port_size", 0.03, "unknown keys"),
                                               ("port_angle0", 5.0, "port_angle0 = 5 deg puts a port across"),
                                               ("cell_size", 1e-4, "the mesh would have at least")])
def test_bad_valve_dimensions_are_refused_by_name(key, value, words):
    with pytest.raises(ValueError, match=words):
        Valve(dict(G, **{key: value}))


def test_two_valves_in_one_process_keep_their_own_meshes(sector):
    """gmsh has one current model per process: a valve meshed after another must not become the
    first one's mesh (its wall triangles were read from whichever model was meshed last)."""
    v = sector[0]
    before = v.wall_triangles()
    coarse = Valve(coarsened(G, 3.0))
    assert len(coarse.wall_triangles()) < 0.8 * len(before)
    assert np.array_equal(v.wall_triangles(), before)


def test_annular_inlet_profile_is_the_developed_laminar_one(sector):
    """Entrance 1 carries the developed laminar annular profile (Bird, Stewart & Lightfoot 2.4):
    zero on both walls, the mean over the ring the flow rate's, the maximum at r_max =
    R sqrt((1 - k^2) / (2 ln(1/k))); on the mesh's inlet faces it carries the sector's share of
    Q within 1% (faceting of the ring). A Poiseuille pipe profile, or a plug, fails one of them."""
    from scaledem.geometry.valve import annular_profile
    U = 0.0125
    r = np.linspace(R_HOUSING, R_CASING, 200001)
    u = annular_profile(r, R_HOUSING, R_CASING, U)
    assert abs(u[0]) < 1e-12 * U and abs(u[-1]) < 1e-12 * U
    mean = np.trapz(u * r, r) / np.trapz(r, r)
    assert abs(mean - U) < 1e-6 * U, mean
    k = R_HOUSING / R_CASING
    r_max = R_CASING * math.sqrt((1 - k * k) / (2 * math.log(1 / k)))
    assert abs(r[np.argmax(u)] - r_max) < 1e-4 * (R_CASING - R_HOUSING), (r[np.argmax(u)], r_max)
    v, _, log = sector
    flux = (v.inlet_velocity()[:, 2] * v.inlet_face_areas).sum()
    assert abs(flux - Q_PRINTED / 8) < 0.01 * Q_PRINTED / 8, flux
    total = float(log.split("Total volume = ")[1].split(".  ")[0].rstrip("."))
    assert abs(v.cell_centres().shape[0] - v.n_cells) == 0 and abs(v._cells["volumes"].sum() - total) < 1e-5 * total   # checkMesh prints 6 digits


def test_ssv_scene_file_holds_seed_table_2():
    """yade_scripts/scenes/ssv.toml against SPEC.md 3 / 3b's derived numbers: 16 ports of 32 mm
    (0.01287 m2), annular gap 21.35 mm, Q = 14.4 m3/day (1.67e-4 m3/s, 0.0125 m/s at entrance 1),
    crystals of 7.6e-12 kg held by F_adh = 7.4e-7 N, 1.34e-5 kg/s (about 1.8e6 crystals/s)."""
    v = Valve(G, flow_rate=scene_file.flow_rate(SSV))
    ports = 16 * math.pi * (G["port_diameter"] / 2) ** 2
    assert 2 * G["ports_per_row"] == 16 and abs(ports - 0.01287) < 1e-5
    assert abs((G["casing_id"] - G["housing_od"]) / 2 - 21.35e-3) < 1e-6
    assert abs(scene_file.flow_rate(SSV) - 1.667e-4) < 1e-7 and abs(v.mean_velocity - 0.0125) < 1e-4
    m = scene_file.crystal_mass(SSV)
    assert abs(m - 7.6e-12) < 0.05e-12 and abs(scene_file.adhesion_force(SSV) - 7.4e-7) < 0.05e-7
    rate = scene_file.solid_mass_rate(SSV, v.volume)
    assert rate == 1.34e-5 and abs(rate / m - 1.77e6) < 0.02e6


@pytest.mark.coupled
def test_a_crystal_and_an_agglomerate_cross_the_sector_seams_as_rotated_images(tmp_path):
    """SectorSeams (the DEM side of the sector's rotational periodicity): a crystal in free flight
    across a 45 deg sector's seam, twice, ends where free flight in the whole valve puts it,
    rotated back into the sector (the exact image: the valve is 8-fold symmetric), with its
    velocity and spin rotated alike, to 1e-9; an agglomerate of two crosses as one body (both
    members rotated when their centre of mass crosses, still one agglomerate). Rotating by the
    wrong sign, forgetting the velocity or moving members one by one fails it."""
    import json
    from conftest import run_yade
    out = tmp_path / "seams.json"
    # 40 r from the axis at 40 deg, 0.1 m/s along the tangent: 1.5 ms of flight crosses twice
    rc, log, _ = run_yade(os.path.join(REPO, "tests", "dem_cases.py"),
                          ["sector_seams", f"out={out}", "v=0.1", "r=10e-6", "range_pp=5e-6", "steps=300000"], 300)
    assert rc == 0, log[-3000:]
    R = json.loads(out.read_text())
    o = R["out"]
    scale = 40 * 10e-6
    assert R["lone_turns"] >= 2, R["lone_turns"]
    assert np.allclose(o["lone"]["pos"], R["lone_ref"], atol=1e-9 * scale, rtol=0), (o["lone"]["pos"], R["lone_ref"])
    assert np.allclose(o["lone"]["vel"], R["vel_ref"], atol=1e-9 * 0.1, rtol=0)
    assert np.allclose(o["lone"]["spin"], R["spin_ref"], atol=1e-9 * 0.1 / 10e-6, rtol=0)
    assert R["group_turns"] >= 1 and len(R["groups"]) == 1, (R["group_turns"], R["groups"])
    # the join closes the gap about the pair's centre of mass, which then flies freely
    p1, p2 = np.array(o["p1"]["pos"]), np.array(o["p2"]["pos"])
    assert np.allclose(0.5 * (p1 + p2), R["cm_ref"], atol=1e-9 * scale, rtol=0), (0.5 * (p1 + p2), R["cm_ref"])
    rel, ref = p2 - p1, np.array(R["rel_ref"])
    assert rel @ ref / np.linalg.norm(rel) / np.linalg.norm(ref) > 1 - 1e-9, (rel, ref)
    assert R["n_crossed"] == R["lone_turns"] + R["group_turns"]


def _seam_case(out, images):
    import json
    from conftest import run_yade
    rc, log, _ = run_yade(os.path.join(REPO, "tests", "seam_cases.py"), [f"out={out}", f"images={images}"], 600)
    assert rc == 0, log[-4000:]
    return json.load(open(os.path.join(out, "result.json")))


@pytest.mark.coupled
def test_a_crystal_beyond_a_seam_is_coupled_at_its_image(tmp_path):
    """An agglomerate's member can sit just beyond a seam while the agglomerate's centre is inside
    (SectorSeams folds it as a whole): the solver couples it at its image rotated by the sector
    angle. A held crystal B at theta = -0.2 deg (outside the mesh) moving through fluid at rest and a
    crystal A at B's image moving at B's velocity rotated: B is found every exchange (at its image),
    its drag is A's turned back, F_A = R F_B to round-off, and opposes B's own velocity (a force left
    in the image's frame would be 45 deg off). Without sectorImages B is lost and gets no force (checked in
    the same test)."""
    res = _seam_case(str(tmp_path / "img"), 1)
    R = np.array(res["rotation"])
    F_A, F_B, v_B = (np.array(res[k]) for k in ("F_A", "F_B", "v_B"))
    assert res["n_lost"] == [0] * len(res["n_lost"]) and set(res["n_imaged"]) == {1}, res
    assert np.linalg.norm(F_B) > 0
    assert np.allclose(F_A, R @ F_B, rtol=1e-9, atol=1e-12 * np.linalg.norm(F_B)), (F_A, R @ F_B)
    # against B's own velocity within 0.05 rad (the fluid the crystals drag along turns it by 0.006 rad;
    # a force left in the image's frame is 45 deg off)
    assert np.linalg.norm(np.cross(F_B, v_B)) < 0.05 * np.linalg.norm(F_B) * np.linalg.norm(v_B) and F_B @ v_B < 0
    # the void-fraction kernel crosses the seams (OpenFOAM makes alpha_p's patches on the cyclic pair
    # cyclic): both crystals sit 0.35 mm inside the 45 deg seam of 9-18 mm cells, so a good part of
    # their volume lands in the cells beyond it, at theta < 22.5 deg, and none is lost
    from scaledem.foamio.polymesh import cell_centres_and_volumes, read_polymesh
    from scaledem.foamio.foam_fields import read_internal_field
    case = tmp_path / "img" / "case"
    last = max((d for d in os.listdir(case) if d.replace(".", "", 1).isdigit() and float(d) > 0), key=float)
    ap = read_internal_field(str(case / last / "alphap"))
    c, vol = cell_centres_and_volumes(*read_polymesh(str(case / "constant" / "polyMesh"))[:4])
    V = ap * vol
    Vp = 2 * math.pi / 6 * 1e-9
    assert abs(V.sum() - Vp) < 1e-6 * Vp, (V.sum(), Vp)
    beyond = V[np.degrees(np.arctan2(c[:, 1], c[:, 0])) < 22.5].sum() / Vp
    assert beyond > 0.1, beyond
    old = _seam_case(str(tmp_path / "old"), 0)
    assert set(old["n_lost"]) == {1} and np.linalg.norm(old["F_B"]) == 0, old


@pytest.mark.coupled
def test_the_fluid_force_held_between_exchanges_turns_with_a_crossing_crystal(tmp_path):
    """FoamCoupling holds a crystal's fluid force (and the relaxed drag its fluid velocity) from one
    exchange to the next; a crystal that crosses a seam in between is rotated by the sector angle,
    and so must those be (else it is pushed in the old frame for up to a fluid step): a crystal 5
    deg past the far seam with a held force and torque comes back rotated by -45 deg, force and
    torque rotated alike to round-off."""
    import json
    from conftest import run_yade
    out = tmp_path / "held.json"
    rc, log, _ = run_yade(os.path.join(REPO, "tests", "dem_cases.py"), ["seam_held_force", f"out={out}"], 120)
    assert rc == 0, log[-3000:]
    R = json.loads(out.read_text())
    c, s = math.cos(-R["angle"]), math.sin(-R["angle"])
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    assert R["n_crossed"] == 1
    assert np.allclose(R["F"], rot @ np.array(R["F0"]), atol=1e-12 * np.linalg.norm(R["F0"]), rtol=0), (R["F"], R["F0"])
    assert np.allclose(R["T"], rot @ np.array(R["T0"]), atol=1e-12 * np.linalg.norm(R["T0"]), rtol=0), (R["T"], R["T0"])


@pytest.mark.coupled
def test_a_crystal_near_a_seam_is_captured_on_the_deposit_beyond_it(tmp_path):
    """Contacts across a seam (capture model, held deposit): a held deposit crystal 1.2 r inside the
    far seam and a crystal in flight 1.2 r inside seam0 at the same radius and height are 2.4 r apart
    across the seam in the whole valve (surface gap 0.4 r, within the particle range 0.5 r): with
    the CaptureEngine given the SectorSeams, the held crystal's image (one, not the mid-sector one's)
    captures the crystal in flight, which closes the gap onto it (centres 2 r apart, to the capture's
    round-off); without images it flies past, 45 deg from the deposit. An image at the wrong turn,
    or none, fails it."""
    import json
    from conftest import run_yade
    res = {}
    for case in ("seam_held_image", "seam_held_no_image"):
        out = tmp_path / f"{case}.json"
        rc, log, _ = run_yade(os.path.join(REPO, "tests", "dem_cases.py"), [case, f"out={out}", "r=10e-6", "range_pp=5e-6", "v=0.1"], 120)
        assert rc == 0, log[-3000:]
        res[case] = json.loads(out.read_text())
    R, r = res["seam_held_image"], 10e-6
    assert R["n_held"] == 2 and R["n_images"] == 1, R
    assert R["n_captured"] == 1 and not R["dynamic"], R
    assert abs(R["to_image"] - 2 * r) < 1e-3 * r, R
    assert R["to_original"] > 10 * r, R
    N = res["seam_held_no_image"]
    assert N["n_images"] == 0 and N["n_captured"] == 0 and N["dynamic"] and N["z"] < -4 * r, N


def _clean_flow(v, case, steps, dt=0.05, u_solver=None):
    """dp [Pa] per step of the valve's clean flow from the annular inlet profile (solver alone)."""
    return yadefoam.clean_flow(case, v, SSV["fluid"]["rho"], SSV["fluid"]["mu"], dt, steps, timeout=300,
                               u_solver=u_solver or v.u_solver)


def _clean_flows(tmp_path, geoms, steps, dt=0.05):
    """{key: dp per step} of the printed reading's clean flow on each valve geometry (key: name ->
    its [geometry.valve] dict): meshed one at a time (gmsh's state is global), solved two at a time."""
    import re
    from conftest import side_by_side
    valves = {}
    for k, g in geoms.items():
        valves[k] = Valve(g, flow_rate=Q_PRINTED)
        valves[k].cell_centres()
    return side_by_side(lambda k: _clean_flow(valves[k], str(tmp_path / re.sub(r"[^0-9A-Za-z.]+", "_", f"s{k}")), steps, dt=dt), valves)


@pytest.mark.coupled
def test_the_sector_clean_flow_is_stable_with_its_u_solver(sector, tmp_path):
    """The study's 45 deg sector (6/3 mm tets), 4 steps of 0.05 s from the annular inlet profile:
    with the valve's U solver (PBiCGStab) the pressure drop falls from the start-up transient
    (about 110 Pa) by over 5x; the conduits' symGaussSeidel smoother diverges across the rotational
    cyclic seams at the second step (residual 1e23, then a floating-point exception: checked)."""
    v, _, _ = sector
    dp = _clean_flow(v, str(tmp_path / "sector"), 4)
    assert len(dp) == 4 and np.isfinite(dp).all() and dp[-1] < 0.2 * dp[0], dp


@pytest.mark.coupled
def test_the_sector_clean_flow_is_near_the_whole_valves(tmp_path):
    """Coarse (12/6 mm) sector and whole valve, 20 steps of 0.05 s: after 1 s the sector's dp is
    within 25% of the whole valve's (measured 0.40 against 0.47 Pa, both still falling towards
    the clean loss; the two tessellations differ), the coarse check of the 8-fold symmetry: a seam
    left as a wall, or a sector carrying the whole Q, is far off."""
    dp = _clean_flows(tmp_path, {s: dict(G, sector=s, cell_size=0.012, port_cell_size=0.006) for s in (360.0, 45.0)}, 20)
    s, w = dp[45.0], dp[360.0]
    assert len(s) == len(w) == 20 and np.isfinite(s).all() and s[-1] < 0.05 * s[0], s
    assert abs(s[-1] - w[-1]) < 0.25 * w[-1], (s[-1], w[-1])


# --- the valve study (yade_scripts/ssv.py on the study machinery) --------------------------------

SSV_SCENE = os.path.join(REPO, "yade_scripts", "scenes", "ssv.toml")


def _ssv(out, t_end, *extra, resume=False, timeout=900, settle=0.0):
    from conftest import run_yade
    return run_yade(os.path.join(REPO, "yade_scripts", "ssv.py"),
                    [f"scene={SSV_SCENE}", "scale=default", f"out={out}", f"t_end={t_end}", f"resume={int(resume)}",
                     "numerics.precursor=2.0", f"numerics.precursor_settle={settle}", *extra], timeout)


@pytest.mark.coupled
def test_ssv_smoke_run_balances_its_ledger_keeps_crystals_in_the_sector_and_resumes(tmp_path):
    """The default scale's sector, 0.5 s of flow then resumed to 1 s, parcels of 200: crystals
    enter at the scene's rate times the sector's share (1.34e-5 kg/s / 8, to one parcel); every one
    is present, removed or lost with a reason (none lost: a crystal crossing a seam is brought back,
    not lost outside the sector's box); every crystal present is inside the 45 deg sector and above
    the injection band; seam crossings counted in the rows and run.json alike; the resumed rows
    continue the first run's without loss or repeat; the report writes its files."""
    import json
    from scaledem.foamio.foam_fields import read_csv
    out = str(tmp_path / "ssv")
    W = 200.0
    rc, log, _ = _ssv(out, 0.5, f"parcel_weight={W:g}", settle=0.05)
    assert rc == 0, log[-4000:]
    # the precursor and its settling at the run's step are solved at every step: the scene's held
    # flow (flow_hold) starts with the run (held, dp would repeat to the digit once it changed by
    # under 1e-4 in a step, freezing the step change's transient)
    pre = read_csv(os.path.join(out, "case", "precursor_pressureDrop.csv"))["dp_Pa"]
    assert len(pre) == 20 + 160 and len(set(pre[-10:])) == 10, pre[-10:]
    s1 = read_csv(os.path.join(out, "series.csv"))
    assert np.allclose(s1["t"], [0.1, 0.2, 0.3, 0.4, 0.5]), s1["t"]
    m_p = scene_file.crystal_mass(SSV)
    rate = SSV["crystals"]["solid_rate"] * G["sector"] / 360.0
    assert abs(s1["injected_mass_kg"][-1] - rate * 0.5) <= W * m_p, (s1["injected_mass_kg"][-1], rate * 0.5)
    ck = np.load(os.path.join(out, "checkpoint.npz"))
    pos = ck["pos"]
    theta = np.degrees(np.arctan2(pos[:, 1], pos[:, 0]))
    assert len(pos) > 50 and theta.min() >= 0 and theta.max() < G["sector"], (theta.min(), theta.max())
    assert pos[:, 2].min() >= G["injection_z"][0], pos[:, 2].min()
    rc, log, _ = _ssv(out, 1.0, f"parcel_weight={W:g}", resume=True, settle=0.05)
    assert rc == 0, log[-4000:]
    s = read_csv(os.path.join(out, "series.csv"))
    assert np.allclose(s["t"], np.arange(1, 11) * 0.1), s["t"]
    assert np.allclose(s["injected_mass_kg"][:5], s1["injected_mass_kg"], rtol=1e-12)
    bal = s["injected_mass_kg"] - s["present_mass_kg"] - s["removed_mass_kg"] - s["lost_mass_kg"] - s["archived_mass_kg"]
    assert np.abs(bal).max() <= 1e-12 * s["injected_mass_kg"][-1], bal
    assert s["lost_mass_kg"].max() == 0.0, s["lost_mass_kg"]
    run = json.load(open(os.path.join(out, "run.json")))
    assert run["seams"]["nCrossed"] == s["seam_crossings"][-1]
    # crystals enter over the sector's arc: crossings are the flow's (few: the annulus flow is axial,
    # the ports' radial), not 7 in 8 insertions folded in from the rest of the ring
    n_in = s["injected_mass_kg"][-1] / (W * m_p)
    assert s["seam_crossings"][-1] < 0.05 * n_in, (s["seam_crossings"][-1], n_in)
    assert run["parcel_weight"] == W and run["share_of_scene"] == G["sector"] / 360.0
    assert run["valve"]["reynolds"]["ports"] < 2300
    import subprocess
    p = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "postproc", "ssv_report.py"), out],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:]
    for f in ("report.md", "report.json", "regions_pressure.png", "deposit_facets.png", "deposit_walls.vtu"):
        assert os.path.getsize(os.path.join(out, f)) > 0, f
    rep = json.load(open(os.path.join(out, "report.json")))
    assert abs(rep["injected_mass_kg"] - 8 * s["injected_mass_kg"][-1]) <= 1e-12 * rep["injected_mass_kg"]
    # the actuation risk: the seed's 2 h mass all in the sliding gap's band (the worst case), cut
    # along the gap: F = tau m / (rho_p (1 - eps) 2 band), at both ends of the strength range
    act = rep["actuation"]
    A, c = SSV["actuation"], SSV["crystals"]
    worst = act["worst_case"]["the seed's 7200 s"]
    F = np.array(A["shear_strength"]) * SSV["seed_results"]["adhered_mass_2h"] / (
        c["rho"] * (1 - SSV["deposit"]["porosity"]) * 2 * A["gap_band"])
    assert np.allclose(worst["force_N"], F, rtol=1e-12), (worst["force_N"], F)
    assert np.allclose(worst["ratio"], [F[0] / A["actuator_force"][1], F[1] / A["actuator_force"][0]], rtol=1e-12)
    assert "## Actuation risk" in open(os.path.join(out, "report.md")).read()
    assert rep["efficiency"]["steady_outflow"] is False   # nothing leaves a valve of 49 s residence in 1 s
    # the accelerations with the valve's own measurements: the flight step's is the exchange bench's
    # variant at this run's fluid step and flight_safety (not another variant's), the flow's solves
    # are the solver's count
    rungs = {r["acceleration"]: r for r in rep["rungs"]}
    ex = json.load(open(os.path.join(REPO, "bench", "valve_exchange.json")))["runs"]
    assert rungs["flight step"]["error"] == ex[f"3.125e-4:{run['numerics']['flight_safety']:g}"]["error_p95_over_range_pw"]
    assert "steps solved" in rungs["held flow"]["setting"] and rungs["parcels"]["error"] is None
    # the held flow was measured at 1e-3 s, not at this run's step: no error is claimed for it, the
    # measurement at the other step is named with its own number
    solved = ex["1e-3:3:0"]["held_flow_error_p95_over_range_pw"]
    assert rungs["held flow"]["error"] is None and f"{solved:.2g} wall ranges" in rungs["held flow"]["what"]
    # parcels of 200 were not measured: the row names the weights bench/valve_parcels.json measured
    assert "not measured at this weight" in rungs["parcels"]["what"] and "measured 1000" in rungs["parcels"]["what"]
    # a dp series that repeats to the digit (a held flow never solved again) is not fitted
    assert (rep["fit_dp_rise"] is None) == bool(np.ptp(s["dp_Pa"]) == 0) == rep["dp_constant"]
    assert "## Accelerations this run used" in open(os.path.join(out, "report.md")).read()


@pytest.mark.coupled
def test_ssv_turbulent_run_with_its_walk_resumes_without_loss_or_repeat(tmp_path):
    """The m3/h reading (realizable k-epsilon, the LangevinRAS walk; a 0.5 s precursor): 0.05 s,
    then resumed to 0.1 s, rows every 0.025 s: the resumed rows continue the first run's (no row lost or repeated, the
    first rows unchanged), the ledger balances exactly, the solver ran the walk, and the resumed
    fluid starts from the saved turbulence (a non-uniform k at the restart time, not the inlet's
    uniform initial value: a restart from 0/ would fail it)."""
    import glob
    from scaledem.foamio.foam_fields import read_csv, read_internal_field
    out = str(tmp_path / "turb")
    args = ["fluid.flow_rate_unit=m3/h", "flow.model=realizableKE", "flow.dispersion=LangevinRAS",
            "numerics.precursor_dt=0.005", "numerics.precursor=0.5", "scales.default.output_dt=0.025",
            "scales.default.checkpoint_dt=0.05"]
    rc, log, _ = _ssv(out, 0.05, *args, settle=0.05)
    assert rc == 0, log[-4000:]
    s1 = read_csv(os.path.join(out, "series.csv"))
    assert np.allclose(s1["t"], [0.025, 0.05]), s1["t"]
    logs = glob.glob(os.path.join(out, "case", "log*"))
    assert any("turbulent dispersion: LangevinRAS" in open(f, errors="replace").read() for f in logs), logs
    restart = [d for d in os.listdir(os.path.join(out, "case")) if d.replace(".", "", 1).isdigit() and float(d) > 0]
    k = read_internal_field(os.path.join(out, "case", max(restart, key=float), "k"))
    assert np.ndim(k) == 1 and np.std(k) > 0.1 * np.mean(k), "no solved k field to resume from"
    rc, log, _ = _ssv(out, 0.1, *args, resume=True, settle=0.05)
    assert rc == 0, log[-4000:]
    s = read_csv(os.path.join(out, "series.csv"))
    assert np.allclose(s["t"], [0.025, 0.05, 0.075, 0.1]), s["t"]
    for key in ("injected_mass_kg", "present_mass_kg", "dp_Pa"):
        assert np.allclose(s[key][:2], s1[key], rtol=1e-12), key
    bal = s["injected_mass_kg"] - s["present_mass_kg"] - s["removed_mass_kg"] - s["lost_mass_kg"] - s["archived_mass_kg"]
    assert np.abs(bal).max() <= 1e-12 * s["injected_mass_kg"][-1], bal
    # the resumed flow continues the saved one: its first dp is near the last saved (a flow restarted
    # from rest would start far from it)
    assert abs(s["dp_Pa"][2] - s["dp_Pa"][1]) < 0.2 * abs(s["dp_Pa"][1]), s["dp_Pa"]


@pytest.mark.coupled
@pytest.mark.parametrize("args, words", [
    (["fluid.flow_rate_unit=m3/h"], 'model = "laminar" at a passage Reynolds number'),
    (["parcel_weight=0.5"], "parcel_weight = 0.5 is invalid"),
    (["geometry.valve.injection_z=[0.07,0.2]"], "injection_z"),
    (["numerics.flight_safety=10"], "flight_safety = 10 is beyond the largest measured"),
    (["fluid_dt=2e-3"], "for 'ssv' scenes is 26.7 (bench/valve_exchange.json)"),
    (["flow.dispersion=LangevinRAS"], '[flow] dispersion = "LangevinRAS" needs a RAS flow model'),
    (["flow.dispersion_drift=upwind"], "dispersion_drift must be one of wellMixed, none, got 'upwind'"),
    (["numerics.ddt_correction=half"], "ddt_correction must be one of openfoam, full, got 'half'"),
    (["geometry.valve.sleeve_od=0.2"], "housing_od > sleeve_od > bore_diameter"),
    (["actuation.shear_strength=[1e7,1e5]"], "[actuation] shear_strength must be [low, high]"),
])
def test_ssv_refuses_bad_settings_by_name(args, words, tmp_path):
    rc, log, _ = _ssv(str(tmp_path / "bad"), 0.1, *args, timeout=300)
    assert rc != 0 and words in log, log[-3000:]


def test_make_ssv_builds_the_toolchain_first():
    """`make ssv` (and `make dtb`) depend on `setup`: without a built toolchain they build it
    first (make's dry run lists the set-up before the run)."""
    import subprocess
    for target in ("ssv", "dtb"):
        p = subprocess.run(["make", "-n", target], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        lines = [ln for ln in p.stdout.splitlines() if ln.strip() and not ln.startswith("make[")]
        assert p.returncode == 0 and "toolchain/setup.sh" in lines[0], p.stdout[:2000]
        assert any(f"yade_scripts/{target}.py" in ln for ln in lines[1:]), p.stdout[:2000]


@pytest.mark.coupled
def test_clean_valve_dp_is_mesh_and_sector_independent(tmp_path):
    """The clean valve's dp after 40 s of flow (400 steps of 0.1 s from the annular inlet profile,
    the study's precursor; mean over the last quarter): the 45 deg sector at 12/6 mm tets against
    18/9 mm within 5%, and against the 90 deg sector (two ports per row, its own tessellation)
    within 2% (issue 16's targets; measured 3.9% and 0.3%, bench/valve_clean_flow.json). A sector
    carrying the whole Q, or a seam left a wall, is far off."""
    runs = ((90.0, 2.0), (45.0, 2.0), (45.0, 3.0))   # the longest first: the two cores share them
    series = _clean_flows(tmp_path, {k: coarsened(G, k[1], sector=k[0]) for k in runs}, 400, dt=0.1)
    dp = {}
    for k, d in series.items():
        assert np.isfinite(d).all()
        dp[k] = d[300:].mean()
    assert abs(dp[(45.0, 3.0)] / dp[(45.0, 2.0)] - 1) < 0.05, dp
    assert abs(dp[(45.0, 2.0)] / dp[(90.0, 2.0)] - 1) < 0.02, dp


@pytest.mark.coupled
def test_the_full_ddt_correction_keeps_the_steady_valve_flow_when_the_step_changes(tmp_path):
    """A steady flow must not depend on the time step it is computed with. The coarse sector's
    clean flow after the study's precursor (40 s at 0.1 s), then 20 steps at the run's 3.125e-4 s:
    with the face flux's ddt correction at coefficient 1 (`ddt_correction = "full"`) dp stays, from
    the 5th step on, within twice the laminar flow's own unsteadiness (the range of dp over the
    precursor's last 10 s, about its mean: a 10 s sample of an unsteady flow's excursions; measured
    0.99 of it); with OpenFOAM's limited coefficient it is 107 ranges off (it jumps to -18 dp and
    takes 0.24 s to come back within the range: bench/valve_ddt_correction.json): the contrast is
    the test's break-check."""
    from conftest import side_by_side
    v = Valve(coarsened(G, 3.0), flow_rate=Q_PRINTED)
    v.cell_centres()   # meshed once, before the two solver processes share the two cores

    def flow(name):
        return yadefoam.clean_flow_with_settle(str(tmp_path / name), v, SSV["fluid"]["rho"], SSV["fluid"]["mu"], 0.1, 400,
                                               (3.125e-4, 20), tol=SSV["numerics"]["solver_tol"],
                                               ddt_corr=scene_file.DDT_CORRECTIONS[name])
    series = side_by_side(flow, scene_file.DDT_CORRECTIONS)
    off = {}
    for name, dp in series.items():
        assert len(dp) == 420 and np.isfinite(dp).all()
        pre, after = dp[300:400], dp[400:]
        off[name] = np.abs(after[5:] - pre.mean()).max() / np.ptp(pre)
    assert off["full"] <= 2.0, off
    assert off["openfoam"] > 2.0, off


@pytest.mark.coupled
def test_clean_valve_dp_at_the_m3h_reading_is_near_the_port_loss_network(tmp_path):
    """Issue 16's loss-coefficient check, at the m3/h reading (ports Re 8600: turbulent, as the
    named sources' data; at the printed Re 360 the network leaves out laminar developing flow):
    the sector's clean dp (12/6 mm tets, realizable k-epsilon, 1.2 s at 2.5e-3 s from the annular
    profile, mean of the last quarter; measured 211 Pa at 2 s, within 1% of it from 0.8 s on; 3 s
    at 5e-3 s gave 217 Pa, and there a
    flow 1.2x larger diverges at 0.6 s: that step is near its Courant edge) within 25% of the
    network of textbook losses (tests/references.valve_port_loss: the ports as plenum-fed short
    orifices, the bore as a collecting header, Borda-Carnot at the ledge) at every corner of its
    own uncertainty: the port's Cd from Idelchik's thick orifice (0.76, l/d 1.06; quadratic
    regime) and from Lichtarowicz et al. (0.81, at the ports' Re; fitted on l/d 2-10), and the
    annulus regaining none or all of its Bernoulli pressure as it slows past the rows (188-236 Pa).
    The collector term (rho V_bore^2, 190 Pa) is most of it. Break-check: a flow 1.2x larger in
    the CFD (305 Pa) fails it (checked); one port row shut would be about 480 Pa by the network."""
    sys.path.insert(0, os.path.join(REPO, "tests"))
    import references
    q = 14.4 / 3600
    v = Valve(coarsened(G, 2.0), flow_rate=q)
    dp = yadefoam.clean_flow(str(tmp_path / "m3h"), v, SSV["fluid"]["rho"], SSV["fluid"]["mu"], 0.0025, 480, timeout=900,
                             flow="realizableKE", U_ref=v.mean_velocity, turbulence_intensity=0.05,
                             turbulence_length=0.004, ddt_corr=1.0)
    assert len(dp) == 480 and np.isfinite(dp).all()
    cfd = dp[360:].mean()
    rho, mu = SSV["fluid"]["rho"], SSV["fluid"]["mu"]
    l_over_d = (G["housing_od"] - G["bore_diameter"]) / 2 / G["port_diameter"]
    re_port = rho * q / (2 * G["ports_per_row"] * math.pi * G["port_diameter"] ** 2 / 4) * G["port_diameter"] / mu
    assert 8000 < re_port < 9000, re_port
    cds = (references.cd_thick_orifice_idelchik(l_over_d), references.cd_long_orifice_lichtarowicz(l_over_d, re_port))
    est = [references.valve_port_loss(G, q, rho, mu, cd, regain)["total"] for cd in cds for regain in (0.0, 1.0)]
    assert all(abs(cfd / e - 1) < 0.25 for e in est), (cfd, est)
