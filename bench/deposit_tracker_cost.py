"""Cost of one DepositTracker.update() (adhered mass per region) with 1e5 particles resting on a
facet floor, against the cost of one DEM step of the same scene (run inside bin/yade -j1):
    bin/yade -n -j1 -x bench/deposit_tracker_cost.py n=100000
Writes bench/deposit_tracker_cost.json."""
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from bench.harness import save  # noqa: E402
from scaledem.study import scene_tools as st  # noqa: E402
from scaledem import REPO  # noqa: E402
from scaledem.physics import STANDARD_GRAVITY  # noqa: E402
from yade import O, utils  # noqa: E402
import yade  # noqa: E402

P = st.parse_args(dict(n=100000, r=10e-6, steps=20))
r, n = P["r"], P["n"]
m = int(math.ceil(math.sqrt(n)))
a = 2.0 * r
mat = st.adhesive_material(1e7, 0.3, 0.7, 0.7, 10.0, 0.5 * r, 2 * r, 2795.0)
O.materials.append(mat)
side = a * m
walls = st.add_walls(st.box_triangles((0, 0, 0), (side, side, 4 * r), faces=("z0",)), mat)
ids = [O.bodies.append(utils.sphere(((i % m + 0.5) * a, (i // m + 0.5) * a, 0.999 * r), r, material=mat)) for i in range(n)]
trk = yade.DepositTracker()
O.engines = st.dem_engines(gravity=(0, 0, -STANDARD_GRAVITY), range_factor=1.25, wall_range=2 * r)
trk.setRegion("floor", list(walls))
O.dt = 1e-8
O.run(2, True)
t0 = time.time()
O.run(P["steps"], True)
step = (time.time() - t0) / P["steps"]
t0 = time.time()
for _ in range(5):
    trk.update()
upd = (time.time() - t0) / 5
# inside yade -x, __file__ is YADE's executable: find the repository from our own package
save(os.path.join(REPO, "bench", "deposit_tracker_cost.json"), dict(
    n=n, adhered=trk.adheredCount,
    update_seconds=upd, dem_step_seconds=step, update_over_step=upd / step), "bench/deposit_tracker_cost.py", P, runner="bin/yade -n -j1 -x")
print("tracker update %.4f s, DEM step %.4f s, adhered %d" % (upd, step, trk.adheredCount))
