"""How the fluid feels a deposit (issue 11, item 3): fixed crystals on the wall of a straight
0.5 mm tube (tests/deposit_cases.py), against outside numbers: laminar flow through a tube lined
with a Brinkman porous layer, and the drag on a sphere resting on a wall in shear flow."""
import json
import math
import os

import pytest

from conftest import REPO, run_yade
from references import brinkman_lined_tube_dp_ratio, kozeny_carman_permeability, sphere_on_wall_in_shear

CASES = os.path.join(REPO, "tests", "deposit_cases.py")
# the medium mesh of bench/deposit_representation.py (O-grid 6 x 4: wall cells 0.4 d thick);
# the fluid step keeps nu dt / dx^2 near 1 (the PIMPLE loop oscillates far above it)
MEDIUM = ["n_core=6", "n_ring=4", "fluid_dt=3e-5", "fluid_steps=250"]


def deposit_case(name, tmp_path, args, timeout=600):
    out = tmp_path / name
    rc, log, _ = run_yade(CASES, [name.split("_")[0], f"out={out}", *args], timeout=timeout)
    assert rc == 0, log[-3000:]
    return json.loads((out / "result.json").read_text())


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    return deposit_case("lined_clean", tmp_path_factory.mktemp("clean"), MEDIUM + ["layers=0"])


@pytest.mark.coupled
@pytest.mark.parametrize("layers", [2, 4])
def test_lined_tube_pressure_rise_is_brinkman(layers, clean, tmp_path):
    """A layer of `layers` crystal diameters (shells one diameter apart, packing 0.52, h_eff =
    the crest = layers x d) on the wall: the core's pressure gradient over the clean tube's on
    the same mesh equals Brinkman's lined tube at the Kozeny-Carman permeability of the layer's
    porosity within 15% (the issue's target; the drag closure is Ergun's, whose permeability is
    1.2 x Kozeny-Carman's). Measured on three meshes in bench/deposit_representation.json."""
    r = deposit_case(f"lined_{layers}", tmp_path, MEDIUM + [f"layers={layers}"])
    P = r["params"]
    ref = brinkman_lined_tube_dp_ratio(P["R"], layers * P["d"], kozeny_carman_permeability(1 - r["packing"], P["d"]))
    ratio = r["dpdx"] / clean["dpdx"]
    assert abs(ratio - ref) < 0.15 * ref, f"{layers} layers: dp ratio {ratio:.4g}, Brinkman {ref:.4g}"
    # a removed deposit (the fluid not feeling the crystals) would give 1: not within reach
    assert ratio > 1.5


@pytest.mark.coupled
@pytest.mark.parametrize("layers", [2, 4])
def test_wall_layer_pressure_rise_is_brinkman(layers, clean, tmp_path):
    """The same linings seen by the fluid as a porous wall layer (deposit model wallLayer, the
    crystals in constant/depositCrystals, porosity the lining's own 0.48): the layer holds the
    crystals' volume (to 1e-9), its thickness from that volume on the curved wall is the
    lining's h = layers x d (to 2%: the O-grid's polygon), and the core's pressure gradient over
    the clean tube's is Brinkman's at the Kozeny-Carman permeability within 15% (the issue's
    target; measured +2.5% and +3.5% here, converging on three meshes in
    bench/deposit_representation.json). Without the layer's face correction the fluid would see
    the layer in whole cells (a step per cell), without the curvature a thinner layer."""
    r = deposit_case(f"lined_layer{layers}", tmp_path, MEDIUM + [f"layers={layers}", "deposit_model=wallLayer"])
    P = r["params"]
    assert abs(r["layer_volume"] - r["crystal_volume"]) < 1e-9 * r["crystal_volume"], (r["layer_volume"], r["crystal_volume"])
    h = layers * P["d"]
    assert abs(r["layer_thickness"] - h) < 0.02 * h, (r["layer_thickness"], h)
    ref = brinkman_lined_tube_dp_ratio(P["R"], h, kozeny_carman_permeability(r["porosity"], P["d"]))
    ratio = r["dpdx"] / clean["dpdx"]
    assert abs(ratio - ref) < 0.15 * ref, f"{layers} layers: dp ratio {ratio:.4g}, Brinkman {ref:.4g}"


@pytest.mark.coupled
def test_wall_layer_holds_crystals_far_smaller_than_its_faces(tmp_path):
    """Crystals of 1 um on wall faces about 100 times wider (the valve's 17 um crystals on its mm
    tets are the same case): the Gaussian that spreads a crystal's volume over the faces around it
    (std dev 1 d) reaches no face centre, and its weights underflow; the face below the crystal
    then takes the whole volume, so the layer holds the crystals' volume to 1e-9. Without that the
    solver divided 0 by 0 (a floating-point exception at the first deposit of the valve's m3/h run)."""
    # inset 6 um: inside the 16-gon's edges (0.981 R), still 5 um from a wall face of 100 um
    r = deposit_case("sparse", tmp_path, ["n_core=4", "n_ring=2", "fluid_dt=3e-5", "fluid_steps=3", "d=1e-6",
                                          "coverage=1e-4", "deposit_model=wallLayer", "inset=6e-6"])
    assert r["n"] > 100, r["n"]
    assert abs(r["layer_volume"] - r["crystal_volume"]) < 1e-9 * r["crystal_volume"], (r["layer_volume"], r["crystal_volume"])


@pytest.mark.coupled
def test_sparse_deposit_drag_is_goldman_cox_brenner(tmp_path):
    """Crystals resting on the wall, 5% of it covered, one-way (each sees the clean flow), drag
    wall-corrected (FaxenBrenner) with the fluid velocity interpolated to the centre (cellPoint):
    the mean axial force is Goldman, Cox & Brenner (1967)'s 1.7005 x 6 pi mu a^2 G (G the wall
    shear rate 4U/R) within 15%; the torque their 0.944 x 4 pi mu a^3 G within 15%. The cell-centre
    velocity (no interpolation) gives a mesh-dependent force (bench/deposit_representation.json)."""
    r = deposit_case("sparse", tmp_path, MEDIUM + ["interpolation=cellPoint", "wall_correction=FaxenBrenner",
                                                  "two_way=0"])
    P = r["params"]
    a, G, mu = P["d"] / 2, r["wall_shear_rate"], P["mu_f"]
    F_ref, T_ref = sphere_on_wall_in_shear(mu, a, G)
    assert abs(r["F_mean"][0] - F_ref) < 0.15 * F_ref, (r["F_mean"], F_ref)
    T = sum(math.sqrt(sum(x * x for x in t)) for t in r["T"]) / len(r["T"])
    assert abs(T - T_ref) < 0.15 * T_ref, (T, T_ref)


@pytest.mark.coupled
def test_deposit_crystals_out_of_the_dem_are_felt_alike(tmp_path):
    """The interface of deposits out of the DEM (coupling/PROTOCOL.md §7): a two-layer lining as
    13440 YADE bodies and the same crystals written to constant/depositCrystals (YADE keeps one
    parked body) give the same pressure gradient to 1e-8 (linear solvers to 1e-12): the fluid
    feels the file's crystals with the same void fraction and forces. Without them the gradient
    would be the clean tube's, half as large."""
    a = deposit_case("lined_dem", tmp_path, ["layers=2"])
    b = deposit_case("lined_file", tmp_path, ["layers=2", "deposit_file=1"])
    assert a["n"] == b["n"] == 13440
    assert abs(b["dpdx"] - a["dpdx"]) < 1e-8 * abs(a["dpdx"]), (a["dpdx"], b["dpdx"])


@pytest.mark.coupled
def test_deposit_crystals_out_of_the_dem_are_read_alike_on_two_fluid_ranks(tmp_path):
    """The deposit file on 2 fluid ranks (the solver reads constant/depositCrystals from the case,
    not from processorN/constant, where it was silently empty): the same two-layer lining gives the
    same pressure drop on 1 and 2 ranks to 1e-5 (linear solvers 1e-12; the pipe's 2-rank test
    agrees to 1e-6), and well above the clean tube's (an empty deposit on either rank fails it)."""
    one = deposit_case("lined_np1", tmp_path, ["layers=2", "deposit_file=1"])
    two = deposit_case("lined_np2", tmp_path, ["layers=2", "deposit_file=1", "n_procs=2"])
    clean = deposit_case("lined_clean0", tmp_path, ["layers=0"])
    assert abs(two["dp_end"] - one["dp_end"]) < 1e-5 * abs(one["dp_end"]), (one["dp_end"], two["dp_end"])
    assert one["dp_end"] > 1.5 * clean["dp_end"], (one["dp_end"], clean["dp_end"])


@pytest.mark.coupled
def test_held_flow_follows_the_transient_solve_on_a_growing_deposit(tmp_path):
    """The flow at the deposit's pace (flowHold, issue 13 item 2): one shell of crystals lining the
    wall joins in four batches, inlet to outlet (a deposit history replayed by the solver alone,
    constant/depositHistory). Solved at every step and held between deposit changes (re-solved
    once the deposit's drag changes by 1% of dp x A, until dp settles): dp within 2% of the
    transient solve at every step (the issue's target), with steps held. The lining raises dp by
    well over 2%, so a hold that never re-solves (or re-solves late) fails."""
    import numpy as np
    import subprocess
    import sys
    sys.path.insert(0, REPO)
    from scaledem.coupling import yadefoam
    from scaledem.coupling import deposit_file
    from scaledem.geometry.tube import Straight, SweptConduit
    from scaledem.foamio.foam_fields import read_csv
    R, L, d, U, mu, dt, steps = 250e-6, 3e-3, 25e-6, 1e-3, 0.01, 3e-5, 250
    from linings import shell_lining
    tube = SweptConduit(Straight(L), 2 * R, U * math.pi * R * R, 6, 4, 0.1e-3, 1)
    centres = shell_lining(R, L, d, 1)
    times = [(20 + 50 * int(4 * x / L)) * dt for x, _, _ in centres]
    order = np.argsort(times, kind="stable")
    runs = {}
    for hold in (0.0, 0.01):
        case = yadefoam.prepare_case("conduit", str(tmp_path / f"hold{hold}"), tube, yadefoam.case_values(
            rho=1000.0, mu=mu, initial_U=tube.initial_velocity(tube.cell_centres()), inlet_U=lambda m: m.inlet_velocity(),
            end_time=steps * dt, fluid_dt=dt, tol=1e-12, displacement=False, flow_hold=hold,
            force_models={"MorsiAlexanderDrag": yadefoam.drag_coeffs("Gidaspow", "none", 0.1)}))
        deposit_file.write_deposit_crystals(case, order + 1, np.array(centres)[order], [d] * len(centres),
                                        times=np.array(times)[order])
        p = subprocess.run([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-3000:]
        runs[hold] = (read_csv(os.path.join(case, "postProcessing", "pressureDrop.csv"))["dp_Pa"],
                      read_csv(os.path.join(case, "postProcessing", "coupling.csv"))["fluid_solved"])
    (dp_t, solved_t), (dp_h, solved_h) = runs[0.0], runs[0.01]
    assert solved_t.all() and len(dp_t) == len(dp_h) == steps
    assert dp_t[-1] > 1.2 * dp_t[10], (dp_t[10], dp_t[-1])   # the lining matters
    dev = np.abs(dp_h - dp_t) / dp_t
    assert dev.max() < 0.02, (dev.max(), int(dev.argmax()))
    assert 0.05 < solved_h.mean() < 0.8, solved_h.mean()


def test_a_growing_deposit_file_is_appended_in_place(tmp_path):
    """The protocol the solver's incremental read relies on (coupling/PROTOCOL.md §7): appended
    lines follow the old ones byte for byte (the header is fixed-width, so the offset where the
    solver stopped stays valid), the header counts them under the same generation, and a whole
    rewrite starts a new generation (the solver then reads the file anew). A header that grew
    with the count, or a rewrite under the old generation, fails it."""
    import sys
    sys.path.insert(0, REPO)
    from scaledem.coupling.deposit_file import DepositFile, deposit_crystal_lines, read_deposit_file
    (tmp_path / "constant").mkdir()
    f = DepositFile(str(tmp_path))
    lines = deposit_crystal_lines(range(12), [(k * 1e-5, 0.0, 1e-4) for k in range(12)], [1.7e-5] * 12)
    f.rewrite(lines[:3])
    before = open(f.path, "rb").read()
    gen = before.split(b"\n")[0].split()[1]
    f.append(lines[3:10])
    f.append([])
    f.append(lines[10:])
    after = open(f.path, "rb").read()
    head = before.index(b"\n") + 1
    assert after[:head].split() == [b"12", gen] and len(after.split(b"\n")[0]) == head - 1
    assert after[head:len(before)] == before[head:], "the lines read before moved"
    assert read_deposit_file(f.path) == (12, lines)
    f.rewrite(lines[:5])
    again = open(f.path, "rb").read().split(b"\n")[0].split()
    assert again[0] == b"5" and again[1] != gen
    assert read_deposit_file(f.path) == (5, lines[:5])
    with pytest.raises(RuntimeError, match="rewrite"):
        DepositFile(str(tmp_path)).append(lines[:1])
