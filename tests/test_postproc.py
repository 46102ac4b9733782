"""Issue 5: post-processing and scene files."""
import os
import sys

import numpy as np
import pytest

from conftest import REPO

sys.path.insert(0, REPO)
from postproc.fit import fit_power_time, power_time  # noqa: E402
from yade_scripts import scene_file  # noqa: E402


@pytest.mark.parametrize("A,B,T", [(9843.0, 1.05e-3, 27.0), (15339.0, 5.93e-4, 21.0)])
def test_fit_recovers_seed_parameters_from_a_noisy_curve(A, B, T):
    """The seed's curves (A, B of figures 4 and 5) sampled every 0.2 ms (the study writes dp every
    fluid step, 20 us) with 1% Gaussian noise:
    the fit returns A and B within 1%."""
    rng = np.random.default_rng(7)
    t = np.arange(1, int(T * 5000) + 1) * 2e-4
    y = power_time(t, A, B) * (1 + 0.01 * rng.standard_normal(len(t)))
    f = fit_power_time(t, y)
    assert abs(f["A"] - A) < 0.01 * A, f
    assert abs(f["B"] - B) < 0.01 * B, f
    assert 0 < f["R2"] <= 1


def test_fit_refuses_too_few_points():
    with pytest.raises(ValueError, match="at least 3 points"):
        fit_power_time([0.0, 1.0], [1.0, 2.0])


def _write(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return str(p)


def test_scene_files_of_the_two_cases_load():
    for case in ("I", "II"):
        S = scene_file.load(os.path.join(REPO, "yade_scripts", "scenes", f"dtb_case_{case}.toml"))
        # SPEC.md §3: 18.7 kg/m3 x 10 mL/min = 3.1e-6 kg/s (case I)
        rate = scene_file.solid_mass_rate(S)
        assert abs(rate - S["crystals"]["solid_rate"] * 10e-6 / 60) < 1e-15


@pytest.mark.parametrize("edit,message", [
    (("d = 25e-6", "d = -25e-6"), r"\[crystals\] d must be > 0, got -2.5e-05"),
    (("mu = 2.13e-4                # Pa s\n", ""), r"\[fluid\] mu is missing"),
    (("e_pp = 0.3", "e_pp = 1.5"), r"\[contact\] e_pp must be in \(0, 1\]"),
    (('solid_rate_reading = "per_m3_solution"', 'solid_rate_reading = "per_day"'), r"solid_rate_reading must be one of"),
    (("E = 1e8", 'E = "stiff"'), r"\[contact\] E must be a number"),
    (("pitch = 2e-3", "pitch = 2e-3\npitchh = 1"), r"unknown key\(s\) \['pitchh'\]"),
])
def test_bad_scene_file_values_are_named(tmp_path, edit, message):
    text = open(os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")).read()
    assert edit[0] in text
    path = _write(tmp_path, text.replace(edit[0], edit[1], 1))
    with pytest.raises(scene_file.SceneFileError, match=message):
        scene_file.load(path)


def test_missing_scene_file_is_named(tmp_path):
    with pytest.raises(scene_file.SceneFileError, match="does not exist"):
        scene_file.load(str(tmp_path / "nope.toml"))
