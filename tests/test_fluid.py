"""Issue 4 (started): our solver against analytical flows.

Hagen-Poiseuille: dp = 128 mu Q L / (pi D^4) for developed laminar flow in a straight pipe.
"""
import csv
import os
import subprocess
import sys

import numpy as np

from conftest import REPO

sys.path.insert(0, REPO)
from coupling import yadefoam  # noqa: E402
from geometry.tube import Straight, Tube  # noqa: E402


def run_fluid_alone(case, timeout=300):
    p = subprocess.run([os.path.join(REPO, "bin", "scalePimpleFoam"), "-case", case], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout)
    assert p.returncode == 0, p.stdout[-3000:]
    rows = list(csv.DictReader(open(os.path.join(case, "postProcessing", "pressureDrop.csv"))))
    return np.array([float(r["time"]) for r in rows]), np.array([float(r["dp_Pa"]) for r in rows])


def test_clean_pipe_pressure_drop_is_hagen_poiseuille(tmp_path):
    rho, mu, U, D, L = 934.8, 2.13e-4, 0.3, 0.5e-3, 6e-3   # DTB case I fluid, Re = 615
    dx = 0.1e-3
    tube = Tube(Straight(L), D / 2, n_core=8, n_ring=6, cell_length=dx)
    case = yadefoam.prepare_case("conduit", str(tmp_path / "hp"), tube, dict(
        RHO_F=rho, NU_F=mu / rho, SIMULATION_TYPE="laminar",
        U_INIT=yadefoam.vector_field(tube.poiseuille(tube.cell_centres(), U)),
        INLET_U=lambda t: yadefoam.vector_field(t.inlet_profile(U)),
        GRAVITY="(0 0 0)", END_TIME=4e-3, FLUID_DT=1e-4, WRITE_INTERVAL=1000,
        P_TOL=1e-10, U_TOL=1e-10, ALPHA_MIN=0.3, TRACE_PARTICLES=0,
        FORCE_MODELS=yadefoam.force_models_block({"MorsiAlexanderDrag": {}})))
    t, dp = run_fluid_alone(case)
    # Q: the flow rate the mesh really carries (the profile sampled at the inlet faces); the
    # inlet p is its first cells' value (zeroGradient), half a cell downstream of the face
    Q = float((tube.inlet_profile(U)[:, 0] * tube.inlet_face_areas).sum())
    dp_hp = 128 * mu * Q * (L - dx / 2) / (np.pi * D ** 4)
    # steady: the last steps agree with each other, and with Hagen-Poiseuille within 2%
    assert abs(dp[-1] - dp[-5]) < 1e-3 * dp_hp, dp[-5:]
    assert abs(dp[-1] - dp_hp) < 0.02 * dp_hp, f"dp = {dp[-1]:.4g} Pa, Hagen-Poiseuille {dp_hp:.4g} Pa"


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
