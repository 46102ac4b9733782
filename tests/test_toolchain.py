"""Issue 2: the toolchain and the coupled walking skeleton.

Physics reference for the drag test: the single-particle equation of motion
m du/dt = (pi/8) mu d (Cd Re) (u_f - u), Cd from Morsi & Alexander (1972) as tabulated in
SPEC.md section 2, solved here with scipy, independently of the solver's C++.
"""
import csv
import os

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from conftest import run_scene, run_yade
from references import cd_morsi_alexander

# every test here starts YADE and the fluid solver (make test-fast leaves them out)
pytestmark = pytest.mark.coupled

# Morsi & Alexander (1972): Re upper bound, a1, a2, a3 (SPEC.md)
@pytest.fixture(scope="module")
def skeleton(tmp_path_factory):
    """The skeleton scene, serial and on 2 fluid ranks (each run once per session)."""
    runs = {}
    for n in (1, 2):
        out = str(tmp_path_factory.mktemp(f"skeleton{n}"))
        res, wall = run_scene("pipe_skeleton", out, [f"n_procs={n}"], timeout=300)
        runs[n] = (out, res, wall)
    return runs


def test_plugin_classes_visible(tmp_path):
    script = tmp_path / "check.py"
    script.write_text(
        "import yade, os\n"
        "for c in ('AdhesiveFrictMat','AdhesivePhys','Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys',"
        "'Law2_ScGeom_AdhesivePhys_ConstantAdhesion','FoamCoupling'):\n"
        "    assert hasattr(yade, c) or c in dir(__builtins__), c\n"
        "m = AdhesiveFrictMat(fAdh=3.0, adhRangePW=2e-5)\n"
        "assert 'adhRangePW' in m.dict() and m.fAdh == 3.0\n"
        "assert 'Walton-Braun' in Law2_ScGeom_AdhesivePhys_ConstantAdhesion.__doc__\n"
        "print('PLUGIN-OK', yade.config.libDir)\n")
    rc, out, _ = run_yade(str(script), timeout=120)
    assert rc == 0 and "PLUGIN-OK" in out, out[-2000:]


def test_skeleton_under_three_minutes(skeleton):
    for n, (_, res, wall) in skeleton.items():
        assert wall < 180, f"skeleton on {n} fluid rank(s) took {wall:.0f} s"
        assert res["dem_steps"] >= 300
        # the fluid force reached YADE: the free particles were accelerated downstream
        assert np.array(res["vel"])[-1, :3, 0].min() > 0.1


def _trace(case):
    rows = list(csv.DictReader(open(os.path.join(case, "postProcessing", "particles.0.csv"))))
    t = np.array([float(r["time"]) for r in rows if r["index"] == "0"])
    uf = np.array([[float(r[f"uf_{c}"]) for c in "xyz"] for r in rows if r["index"] == "0"])
    return t, uf


def test_particle_relaxes_to_fluid_velocity_as_drag_law_predicts(skeleton):
    out, res, _ = skeleton[1]
    P = res["params"]
    t_trace, uf = _trace(os.path.join(out, "case"))
    d, rho_p, rho_f, mu = P["d_p"], P["rho_p"], P["rho_f"], P["mu_f"]
    m = rho_p * np.pi / 6 * d ** 3
    nu = mu / rho_f

    def rhs(t, u):
        ufx = np.interp(t, t_trace, uf[:, 0])
        ur = ufx - u[0]
        re = max(abs(ur) * d / nu, 1e-12)
        return [np.pi / 8 * mu * d * cd_morsi_alexander(re) * re * ur / m]

    t = np.array(res["t"])
    sol = solve_ivp(rhs, (0, t[-1]), [0.0], t_eval=t, rtol=1e-9, atol=1e-12, max_step=1e-6)
    u_yade = np.array(res["vel"])[:, 0, 0]
    u_f_end = np.interp(t[-1], t_trace, uf[:, 0])
    assert u_yade[-1] > 0.8 * u_f_end, "particle 0 did not approach the fluid velocity"
    err = np.abs(u_yade - sol.y[0]).max() / u_f_end
    assert err < 0.05, f"max deviation from the drag-law equation of motion: {100 * err:.2f}% of u_f"


def test_serial_and_parallel_fluid_agree(skeleton):
    """The three free particles see only the fluid. The doublet is left out: once it straddles
    a cell face, the rattling of its hysteretic contact amplifies 1e-12 differences
    exponentially (measured: 1e-12 -> 1e-1 in 25 exchanges), a DEM property, not a fluid one."""
    v1 = np.array(skeleton[1][1]["vel"])[:, :3]
    v2 = np.array(skeleton[2][1]["vel"])[:, :3]
    rel = np.abs(v1 - v2).max() / np.abs(v1).max()
    assert rel < 1e-5, f"serial vs 2 fluid ranks: particle velocities differ by {rel:.2e} (relative)"
