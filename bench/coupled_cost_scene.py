"""Coupled cost scene: n crystals (0.1 mm) spread through a 40 x 10 x 10 mm duct (1 mm cells,
4000 cells) in a 0.05 m/s flow, drag + pressure gradient + virtual mass + lift, our contact law,
`sub` DEM steps per fluid step. Writes out=<json>: the solver's per-exchange split
(postProcessing/coupling.csv) summed over the measured exchanges.
    bin/yade -n -j1 -x bench/coupled_cost_scene.py n=10000 out=r.json"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.coupling import yadefoam  # noqa: E402
from scaledem.geometry.box import Box  # noqa: E402
from scaledem.foamio import foam_fields  # noqa: E402
from scaledem.study import scene_tools as st  # noqa: E402
from yade import O  # noqa: E402

P = st.parse_args(dict(out="coupled.json", n=10000, d_p=1e-4, sub=50, exchanges=20, warmup=3,
                       fluid_dt=1e-4, U=0.05, void_fraction="diffusionKernel", seed=1))
case = os.path.abspath(P["out"]) + ".case"
box = Box((40e-3, 10e-3, 10e-3), (40, 10, 10))
yadefoam.prepare_case("conduit", case, box, yadefoam.case_values(
    rho=1000.0, mu=1e-3, initial_U=(P["U"], 0, 0), inlet_U=(P["U"], 0, 0), wall_U="slip", end_time=1e9,
    fluid_dt=P["fluid_dt"], alpha_min=0.2,
    void_fraction={"model": P["void_fraction"], **({"widthFactor": 1.0} if P["void_fraction"] == "diffusionKernel" else {})},
    force_models={"MorsiAlexanderDrag": {}, "pressureGradient": {}, "virtualMass": {}, "SaffmanMeiLift": {}}))
# jittered lattice, no overlaps, away from the walls
lo, hi = np.array([1e-3, 0.5e-3, 0.5e-3]), np.array([39e-3, 9.5e-3, 9.5e-3])
s = (np.prod(hi - lo) / P["n"]) ** (1 / 3)
k = np.floor((hi - lo) / s).astype(int) + 1
g = np.stack(np.meshgrid(*[np.arange(m) for m in k], indexing="ij"), -1).reshape(-1, 3)[:P["n"]]
rng = np.random.default_rng(P["seed"])
centres = lo + (g + 0.5) * s + rng.uniform(-0.2, 0.2, g.shape) * max(s - P["d_p"], 0)
assert len(centres) == P["n"]
mat = st.adhesive_material(1e7, 0.5, 0.3, 0.3, 1e4, 2e-6, 2e-6, 2795.0)
O.materials.append(mat)
ids = st.add_spheres(centres, P["d_p"] / 2, mat)
O.dt = P["fluid_dt"] / P["sub"]
fc = yadefoam.start_fluid(case, ids)
O.engines = st.dem_engines(fc, range_factor=1.02)
O.run(P["sub"] * P["warmup"] + 1, True)   # spawn, empty iter-0 exchange, first searches
O.timingEnabled = True
for e in O.engines:
    e.execTime = 0
t0 = time.time()
O.run(P["sub"] * P["exchanges"], True)
wall = time.time() - t0
yade_s = {e.label or type(e).__name__: e.execTime * 1e-9 for e in O.engines}
yadefoam.stop_fluid(fc)
c = foam_fields.read_csv(os.path.join(case, "postProcessing", "coupling.csv"))
m = slice(P["warmup"] + 1, P["warmup"] + 1 + P["exchanges"])
fluid = {k: float(c[k][m].sum()) for k in ("t_wait_s", "t_fluid_s", "t_exchange_s", "t_locate_s", "t_forces_s")}
# YADE blocks in the coupling engine during the exchange (its packing, MPI and the fluid's
# particle search/forces); the fluid's PIMPLE step runs while YADE does its DEM sub-steps.
coupling_s = yade_s.pop(type(fc).__name__)
st.write_json(P["out"], dict(params=P, n_particles_seen=int(c["n_particles"][m].min()), wall_s=wall,
                             dem_s=sum(yade_s.values()), exchange_s=coupling_s, fluid_s=fluid["t_fluid_s"],
                             fluid_side=fluid, yade_engines_s=yade_s))
