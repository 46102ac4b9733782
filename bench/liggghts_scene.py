"""The settling-and-packing scene of contact_law_scene.py in LIGGGHTS 3.8 (hooke, Debian package):
the same lattice of n spheres, radius, density, Young's modulus, restitution, friction, box,
gravity, time step and step counts. Prints JSON with particle-steps/s of the timed run.
    python3 bench/liggghts_scene.py n=10000 steps=500"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from yade_scripts.scene_file import STANDARD_GRAVITY  # noqa: E402
from yade_scripts.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(n=1000, steps=500, r=1e-3, E=1e7, rho=2500.0, out=""))
r, n = P["r"], P["n"]
m = int(math.ceil(n ** (1 / 3)))
a = 2.05 * r
side = a * m
mass = 4 / 3 * math.pi * r ** 3 * P["rho"]
dt = 0.1 * math.pi * math.sqrt(mass / 2 / (P["E"] * r)) * 0.3
settle = 400
# a lattice region holding exactly the first n sites is not expressible; fill m^3 sites and
# delete the extra atoms by id, as the YADE scene stops at n
script = f"""
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block 0 {side} 0 {side} 0 {2 * side + 2 * r} units box
create_box 1 box
neighbor {0.1 * r} bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {P['E']}
fix m2 all property/global poissonsRatio peratomtype 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.7
fix m5 all property/global characteristicVelocity scalar 1.0
pair_style gran model hooke tangential history
pair_coeff * *
timestep {dt}
fix gravi all gravity {STANDARD_GRAVITY} vector 0.0 0.0 -1.0
fix wz all wall/gran model hooke tangential history primitive type 1 zplane 0.0
fix wx1 all wall/gran model hooke tangential history primitive type 1 xplane 0.0
fix wx2 all wall/gran model hooke tangential history primitive type 1 xplane {side}
fix wy1 all wall/gran model hooke tangential history primitive type 1 yplane 0.0
fix wy2 all wall/gran model hooke tangential history primitive type 1 yplane {side}
lattice sc {a} origin 0.5 0.5 {1.02 * r / a}
region lat block 0 {side} 0 {side} 0 {side} units box
create_atoms 1 region lat
group extra id > {n}
delete_atoms group extra
set group all diameter {2 * r} density {P['rho']}
velocity all set 0.0 0.0 -0.1 units box
fix integr all nve/sphere
thermo 100000
run {settle}
run {P['steps']}
"""
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "in.bench")
    with open(path, "w") as fh:
        fh.write(script)
    p = subprocess.run(["liggghts", "-in", path, "-log", os.path.join(d, "log")], cwd=d, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise SystemExit(f"liggghts failed (exit {p.returncode}):\n{p.stdout[-3000:]}")
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", p.stdout)
if len(loops) < 2:
    raise SystemExit("could not read the loop times from liggghts:\n" + p.stdout[-3000:])
sec, steps, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2])
res = dict(code="LIGGGHTS", n=atoms, steps=steps, seconds=sec, particle_steps_per_s=atoms * steps / sec, dt=dt)
if P["out"]:
    with open(P["out"], "w") as fh:
        json.dump(res, fh)
print(json.dumps(res))
