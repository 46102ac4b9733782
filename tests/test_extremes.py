"""Issue 17, item 1: the coupled system at the extremes, on the smallest study scene (the pipe,
yade_scripts/pipe.py: the DTB's case-I fluid and crystals in 2 mm of the capillary). Each case runs
a few fluid steps and ends either in a run whose every fluid step has a continuity residual below
CONTINUITY (the solver's continuity_local in coupling.csv), finite crystal states and pressure drop,
and a ledger in which every crystal is accounted for (injected = present + removed + lost, each lost
one under a named reason); or in a refusal before the run that names the value and the limit.
(The DEM alone at the extremes: tests/test_contact_law.py; over-packed cells: tests/test_fluid.py.)"""
import json
import math
import os
import sys

import numpy as np
import pytest

from conftest import REPO, run_yade

sys.path.insert(0, REPO)
from scaledem.foamio.foam_fields import read_csv  # noqa: E402

# every test here starts YADE or the fluid solver (make test-fast leaves them out)
pytestmark = pytest.mark.coupled

PIPE = os.path.join(REPO, "yade_scripts", "pipe.py")
# the pressure solve's residual bound (solver_tol 1e-12 on a 0.5 mm pipe's fluxes) keeps the step's
# continuity residual at round-off; 1e-6 of a cell's volume per step is far below anything that
# would move a crystal and far above round-off: a source left out of continuity (the crystals'
# displacement, a held flux with a changed alpha) is of the order of alpha_p's change per step
CONTINUITY = 1e-6

# name: (arguments, None for a run or the words of the refusal)
SHORT = ["scales.default.vtk_dt=1e-5", "scales.default.checkpoint_dt=1e-5"]
CASES = {
    # no flow, so the rate in kg/s: the crystals settle under gravity
    "zero flow": (["fluid.flow_rate=0", "crystals.solid_rate_reading=kg_per_s", "crystals.solid_rate=3.1e-6", "t_end=2e-4"],
                  None),
    "no adhesion": (["crystals.f_adh=0", "t_end=2e-4"], None),
    "adhesion 1e7 g m": (["crystals.f_adh=1e7", "t_end=2e-4"], ["soften", "overlap_limit"]),
    # the DEM step is 3.85e-8 s: a fluid step of it (the precursor at the usual step), crystals x500
    "1 DEM step per fluid step": (["fluid_dt=3.8e-8", "numerics.precursor_dt=2e-5", "t_end=1e-5", "scales.default.injection=100",
                                   "scales.default.output_dt=5e-6"] + SHORT, None),
    # contacts 100x stiffer: a DEM step of 3.85e-9 s, 1e4 of them per fluid step of 4e-5 s
    "1e4 DEM steps per fluid step": (["contact.E=1e10", "fluid_dt=4e-5", "t_end=2e-4"], None),
    "fluid Courant 0.1": (["fluid_dt=6e-6", "numerics.precursor_dt=2e-5", "t_end=1e-4", "scales.default.output_dt=5e-5",
                           "scales.default.vtk_dt=1e-4", "scales.default.checkpoint_dt=1e-4"], None),
    "fluid Courant 3.2 (the measured edge)": (["fluid_dt=1.99e-4", "t_end=1.99e-3", "scales.default.output_dt=1.99e-4",
                                               "scales.default.vtk_dt=2e-3", "scales.default.checkpoint_dt=2e-3"], None),
    "fluid Courant 5": (["fluid_dt=3.1e-4"], ["fluid_dt", "fluid Courant number of 4.9", "3.2"]),
    "fluid step beyond the relaxation time": (["fluid_dt=1e-3"], ["fluid_dt", "relaxation time"]),
    # the O-grid's cells are 0.17 mm across (1.06e-4 m as (V/n)^(1/3)): crystals of 0.3 mm and of 3.4 um
    "cells 0.5 crystal diameters": (["crystals.d=0.3e-3", "scales.default.injection=400", "t_end=2e-4"], None),
    "cells 50 crystal diameters": (["crystals.d=3.4e-6", "fluid_dt=5e-6", "numerics.precursor_dt=2e-5", "t_end=1e-4",
                                    "scales.default.output_dt=5e-5", "scales.default.vtk_dt=1e-4",
                                    "scales.default.checkpoint_dt=1e-4"], None),
    "an injection that fills the pipe": (["scales.default.injection=1e5", "t_end=2e-4"], None),
}


@pytest.mark.parametrize("name", list(CASES))
def test_the_coupled_pipe_at_an_extreme_runs_sound_or_is_refused_by_name(tmp_path, name, report):
    args, refusal = CASES[name]
    out = str(tmp_path / "run")
    rc, log, seconds = run_yade(PIPE, [f"out={out}", *args], 600)
    if refusal:
        assert rc != 0 and all(w in log for w in refusal) and "Traceback" not in log, log[-2000:]
        report(f"refused: {log.strip().splitlines()[-1][:200]}")
        return
    assert rc == 0, log[-3000:]
    s = read_csv(os.path.join(out, "series.csv"))
    assert all(np.isfinite(s[c]).all() for c in s), "a non-finite value in series.csv"
    cpl = read_csv(os.path.join(out, "case", "postProcessing", "coupling.csv"))
    solved = cpl["fluid_solved"] > 0
    worst = float(np.max(np.abs(cpl["continuity_local"][solved])))
    assert worst < CONTINUITY, f"continuity residual {worst:.3g} per step"
    with open(os.path.join(out, "run.json")) as fh:
        run = json.load(fh)
    L = run["ledger"]
    assert L["injectedCount"] > 0, "no crystal entered: the case tests nothing"
    ck = np.load(os.path.join(out, "checkpoint.npz"))
    assert np.isfinite(ck["pos"]).all() and np.isfinite(ck["vel"]).all()
    present = len(ck["ids"])
    assert L["injectedCount"] + L["addedCount"] == present + L["removedCount"] + sum(L["lostCounts"]), L
    assert all(isinstance(r, str) and r for r in L["lostReasons"]), L["lostReasons"]
    assert math.isclose(run["present_mass_kg"] + L["removedMass"] + sum(L["lostMasses"]),
                        L["injectedMass"] + L["addedMass"], rel_tol=1e-12)
    report(f"ran in {seconds:.0f} s: {run['dem_steps_per_fluid_step']} DEM steps per fluid step, "
           f"{L['injectedCount']} crystals, lost {dict(zip(L['lostReasons'], L['lostCounts']))}, "
           f"largest continuity residual {worst:.2g}, {int(cpl['n_overpacked'].max())} over-packed cells at most, "
           f"{run['injection_deferred']} insertions deferred")
