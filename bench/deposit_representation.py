"""How the fluid feels a deposit, on three meshes (issue 11, item 3): tests/deposit_cases.py on
the O-grids 3x2 (the DTB's), 6x4 and 12x8 (refinement
ratio 2; the fluid step shrinks with the cell size squared, so nu dt / dx^2 stays near 1).
  lined:  clean tube and layers of 2 and 4 crystal diameters, the fluid feeling them as
          particles (dense drag in the cells) and as a wall layer (deposit model wallLayer):
          dp ratio against Brinkman's lined tube (Kozeny-Carman permeability at the layer's
          porosity) and its grid convergence index (scaledem/analysis/convergence.py);
  sparse: 5% of the wall covered by resting crystals: mean drag and torque over Goldman, Cox &
          Brenner (1967)'s, for the cell-centre velocity, the interpolated velocity, and the
          interpolated velocity with the wall correction, one-way and two-way.
Writes bench/deposit_representation.json.
    /usr/bin/python3 bench/deposit_representation.py [meshes=3,6,12]"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "tests"))
from bench.harness import save  # noqa: E402
from scaledem.analysis.convergence import gci  # noqa: E402
from references import brinkman_lined_tube_dp_ratio, kozeny_carman_permeability, sphere_on_wall_in_shear  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(meshes="3,6,12"))
MESH = {3: ["n_core=3", "n_ring=2", "fluid_dt=1e-4", "fluid_steps=75"],
        6: ["n_core=6", "n_ring=4", "fluid_dt=3e-5", "fluid_steps=250"],
        12: ["n_core=12", "n_ring=8", "fluid_dt=8e-6", "fluid_steps=940"]}
DEPOSIT_MODELS = ("particles", "wallLayer")
SPARSE = {"cell": ["interpolation=cell"], "cellPoint": ["interpolation=cellPoint"],
          "cellPoint+FaxenBrenner": ["interpolation=cellPoint", "wall_correction=FaxenBrenner"]}
work = tempfile.mkdtemp(prefix="deposit_representation_")


def run(case, args):
    out = os.path.join(work, f"{case}_{abs(hash(tuple(args)))}")
    t0 = time.time()
    subprocess.run([os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "tests", "deposit_cases.py"),
                    case, f"out={out}", *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    with open(os.path.join(out, "result.json")) as fh:
        r = json.load(fh)
    r["wall_s"] = time.time() - t0
    return r


meshes = [int(m) for m in str(P["meshes"]).split(",")]
lined, sparse = {}, {}
for m in meshes:
    clean = run("lined", MESH[m] + ["layers=0"])
    row = {"clean_dpdx_over_poiseuille": clean["dpdx"] / clean["dpdx_poiseuille"]}
    for model in DEPOSIT_MODELS:
        for layers in (2, 4):
            r = run("lined", MESH[m] + [f"layers={layers}", f"deposit_model={model}"])
            Pr = r["params"]
            ref = brinkman_lined_tube_dp_ratio(Pr["R"], layers * Pr["d"], kozeny_carman_permeability(1 - r["packing"], Pr["d"]))
            row.setdefault(model, {})[f"{layers}d"] = dict(
                dp_ratio=r["dpdx"] / clean["dpdx"], brinkman=ref, error=r["dpdx"] / clean["dpdx"] / ref - 1,
                packing=r["packing"], n=r["n"], wall_s=r["wall_s"],
                **({"layer_thickness_over_h": r["layer_thickness"] / (layers * Pr["d"]),
                    "layer_volume_over_crystals": r["layer_volume"] / r["crystal_volume"]} if model == "wallLayer" else {}))
    lined[m] = row
    for name, args in SPARSE.items():
        for two_way in (0, 1):
            r = run("sparse", MESH[m] + args + [f"two_way={two_way}"])
            Pr = r["params"]
            a, G, mu = Pr["d"] / 2, r["wall_shear_rate"], Pr["mu_f"]
            T = sum(math.sqrt(sum(x * x for x in t)) for t in r["T"]) / len(r["T"])
            F_ref, T_ref = sphere_on_wall_in_shear(mu, a, G)
            sparse.setdefault(name, {}).setdefault("two_way" if two_way else "one_way", {})[m] = dict(
                F_over_GCB=r["F_mean"][0] / F_ref, F_spread_over_GCB=r["F_std"][0] / F_ref,
                T_over_GCB=T / T_ref, n=r["n"], wall_s=r["wall_s"])
    print(f"mesh {m}: done", flush=True)

convergence = {}
if len(meshes) == 3:
    f, mid, c = meshes[2], meshes[1], meshes[0]
    for model in DEPOSIT_MODELS:
        for layers in ("2d", "4d"):
            convergence[f"lined {model} {layers}"] = gci(*(lined[g][model][layers]["dp_ratio"] for g in (f, mid, c)), 2.0)
    for name in SPARSE:
        for k in ("one_way", "two_way"):
            s = sparse[name][k]
            convergence[f"sparse {name} {k}"] = gci(s[f]["F_over_GCB"], s[mid]["F_over_GCB"], s[c]["F_over_GCB"], 2.0)
save(os.path.join(REPO, "bench", "deposit_representation.json"), dict(date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   setup="tests/deposit_cases.py defaults: R 250 um, L 3 mm, d 25 um, mu 0.01 Pa s, U 1 mm/s (Re 0.05); "
                         "meshes: O-grid n_core x n_ring, 0.1 mm cells along; lined: shells 1 d apart, packing 0.52",
                   lined=lined, sparse=sparse, grid_convergence=convergence), "bench/deposit_representation.py", P)
print(json.dumps(convergence, indent=1))
