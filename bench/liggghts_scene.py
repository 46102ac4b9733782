"""The packed scene of contact_law_scene.py in LIGGGHTS 3.8 (Debian package, serial, 1 thread):
the same pre-packed positions (bench/packed_positions.py, loaded with read_data), radius,
density, stiffnesses kn = E r and kt = 0.25 kn (model hooke/stiffness, so they are the YADE
values, not hooke's velocity-dependent kn), Coulomb mu, 6 primitive plane walls, gravity, time
step, neighbour skin, warm-up and timed step counts. Restitution e by viscous normal damping
(gamma_n for e at the pair's or the wall's effective mass; none at e = 1), no tangential
damping, limitForce off (with on, the measured e of a head-on collision at 0.1 m/s is 0.39, not
0.3; off gives 0.296, with a brief attractive force at the end of a contact). At the end of the timed run, in LIGGGHTS: pair contacts
(compute contact/atom: pairs with distance <= r_i + r_j), sphere-wall contacts (spheres whose
centre is within r of a wall plane, the wall/gran contact test), max speed, kinetic energy; the
written positions give the overlap ranges. Prints JSON with particle-steps/s of the timed run.
    python3 bench/liggghts_scene.py pos=p.txt steps=2000 e=1 [out=x.json] [log=liggghts.txt]"""
import json
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from bench import packed_positions as pp  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(pos="", n=1000, warmup=100, steps=500, E=1e7, rho=2500.0, mu=0.7, e=1.0, skin=0.1, out="", log=""))
if not 0 < P["e"] <= 1:
    raise SystemExit(f"e must be in (0, 1], got {P['e']}")
work = tempfile.TemporaryDirectory()
if not P["pos"]:
    P["pos"] = os.path.join(work.name, f"packed_{P['n']}.txt")
    pp.make(P["pos"], P["n"])
centres, scene = pp.load(P["pos"])
r, n = scene["r"], scene["n"]
lo, hi = scene["box_lo"], scene["box_hi"]
mass = 4 / 3 * math.pi * r ** 3 * P["rho"]
dt = 0.1 * math.pi * math.sqrt(mass / 2 / (P["E"] * r)) * 0.3  # the formula of contact_law_scene.py
kn = P["E"] * r             # YADE's 2 E1 r1 E2 r2 / (E1 r1 + E2 r2) for equal spheres, and for a wall (wall radius = r)
kt = 0.25 * kn              # YADE's ks = kn * poisson (0.25); our law's ks = kn * ks_ratio (0.25)
# gamma_n per unit effective mass (absolute_damping off): e = exp(-pi zeta / sqrt(1 - zeta^2)),
# zeta = gamma_n / (2 sqrt(kn / m_eff)); m_eff = m/2 for a pair, m for a sphere on a wall
zeta = 0.0 if P["e"] == 1 else -math.log(P["e"]) / math.sqrt(math.pi ** 2 + math.log(P["e"]) ** 2)
g_pp = 2 * zeta * math.sqrt(kn / (mass / 2))
g_pw = 2 * zeta * math.sqrt(kn / mass)
model_w, model_kw = "model hooke/stiffness tangential history", "tangential_damping off limitForce off"
model = f"{model_w} {model_kw}"
# the simulation box (atoms outside it are lost) encloses the walls by a margin; the walls bound the spheres
m = 2 * r
data = os.path.join(work.name, "packed.data")
with open(data, "w") as fh:
    fh.write(f"LIGGGHTS data file from {P['pos']}\n\n{n} atoms\n2 atom types\n\n")
    for a, x0, x1 in zip("xyz", lo, hi):
        fh.write(f"{x0 - m!r} {x1 + m!r} {a}lo {a}hi\n")
    fh.write("\nAtoms\n\n")
    for k, (x, y, z) in enumerate(centres, 1):  # atom_style granular: id type diameter density x y z
        fh.write(f"{k} 1 {2 * r!r} {P['rho']!r} {x!r} {y!r} {z!r}\n")
walls = "\n".join(f"fix w{a}{s} all wall/gran {model_w} primitive type 2 {a}plane {v!r} {model_kw}"
                  for a, v0, v1 in zip("xyz", lo, hi) for s, v in (("0", v0), ("1", v1)))
# wall contact regions: centres within r of a plane (the primitive wall's contact test)
regions = []
for a, v0, v1 in zip("xyz", lo, hi):
    for side, (s0, s1) in (("0", (v0 - m, v0 + r)), ("1", (v1 - r, v1 + m))):
        b = " ".join(f"{s0!r} {s1!r}" if c == a else "INF INF" for c in "xyz")
        regions.append(f"region s{a}{side} block {b} units box")
regions = "\n".join(regions)
nwall = "+".join(f"count(all,s{a}{s})" for a in "xyz" for s in "01")
final = os.path.join(work.name, "final.dump")
script = f"""
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
read_data {data}
neighbor {P['skin'] * r!r} bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 2 {kn!r} {kn!r} {kn!r} {kn!r}
fix m2 all property/global kt peratomtypepair 2 {kt!r} {kt!r} {kt!r} {kt!r}
fix m3 all property/global gamman peratomtypepair 2 {g_pp!r} {g_pw!r} {g_pw!r} {g_pw!r}
fix m4 all property/global gammat peratomtypepair 2 0.0 0.0 0.0 0.0
fix m5 all property/global coefficientFriction peratomtypepair 2 {P['mu']!r} {P['mu']!r} {P['mu']!r} {P['mu']!r}
pair_style gran {model}
pair_coeff * *
timestep {dt!r}
fix gravi all gravity {STANDARD_GRAVITY} vector 0.0 0.0 -1.0
{walls}
fix integr all nve/sphere
thermo_style custom step atoms
thermo 1000000000
run {P['warmup']}
run {P['steps']}
compute cnt all contact/atom
compute ncnt all reduce sum c_cnt
variable speed atom sqrt(vx*vx+vy*vy+vz*vz)
compute vmax all reduce max v_speed
compute ket all ke
compute ker all erotate/sphere
{regions}
variable nwall equal {nwall}
thermo_style custom step atoms c_ncnt v_nwall c_vmax c_ket c_ker
thermo_modify format float %.12g
run 0
write_dump all custom {final} id x y z modify format "%d %.17g %.17g %.17g"
"""
path = os.path.join(work.name, "in.bench")
with open(path, "w") as fh:
    fh.write(script)
t0, c0 = time.time(), resource.getrusage(resource.RUSAGE_CHILDREN)
p = subprocess.run(["liggghts", "-in", path, "-log", os.path.join(work.name, "log")], cwd=work.name, stdout=subprocess.PIPE,
                   stderr=subprocess.STDOUT, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu_over_wall = (c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime) / (time.time() - t0)  # of the whole LIGGGHTS process
if P["log"]:
    with open(P["log"], "w") as fh:
        fh.write(script + "\n" + p.stdout)
if p.returncode != 0:
    raise SystemExit(f"liggghts failed (exit {p.returncode}):\n{p.stdout[-3000:]}")
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", p.stdout)
if len(loops) < 3 or int(loops[1][2]) != P["steps"] or int(loops[1][3]) != n or int(loops[1][1]) != 1:
    raise SystemExit("could not read the timed run (1 proc, all atoms) from liggghts:\n" + p.stdout[-3000:])
sec = float(loops[1][0])
builds = re.findall(r"Neighbor list builds = (\d+)", p.stdout)
head = re.search(r"^\s*Step\s+Atoms\s+ncnt\s+nwall\s+vmax\s+ket\s+ker\s*$", p.stdout, re.M)
if not head:
    raise SystemExit("could not find the end-of-run counts in the liggghts output:\n" + p.stdout[-3000:])
vals = p.stdout[head.end():].split("\n", 2)[1].split()
ncnt, nwall_c, vmax, ket, ker = (float(v) for v in vals[2:7])
# overlap ranges from the written end positions (same test as LIGGGHTS' own counts)
d = np.loadtxt(final, skiprows=9, ndmin=2)
geo = pp.contact_stats(d[np.argsort(d[:, 0])][:, 1:4], r, lo, hi)
res = dict(code="liggghts", n=n, warmup=P["warmup"], steps=P["steps"], seconds=sec, cpu_over_wall_process=cpu_over_wall, particle_steps_per_s=n * P["steps"] / sec,
           dt=dt, e=P["e"], kn=kn, kt=kt, gamman_pair=g_pp, gamman_wall=g_pw, skin=P["skin"] * r, neighbor_builds_timed=int(builds[1]), positions=os.path.abspath(P["pos"]),
           pair_contacts=int(round(ncnt / 2)), contacts_per_sphere=ncnt / n, pairs_interacting_not_touching=0,
           wall_contacts=int(round(nwall_c)), pair_contacts_from_positions=geo["pair_contacts"],
           wall_contacts_from_positions=geo["wall_contacts"],
           pair_overlap_min=geo["pair_overlap_min"], pair_overlap_max=geo["pair_overlap_max"],
           wall_overlap_min=geo["wall_overlap_min"], wall_overlap_max=geo["wall_overlap_max"],
           max_speed=vmax, kinetic_energy=ket + ker)
work.cleanup()
if P["out"]:
    with open(P["out"], "w") as fh:
        json.dump(res, fh)
print(json.dumps(res))
