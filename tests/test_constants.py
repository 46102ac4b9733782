"""One home for each formula and constant (scaledem/physics.py): its literals appear nowhere else in
the code (Python or C++; comments and tests/references.py aside), and the C++ plugin's copy is the
header generated from it, so the two cannot differ."""
import io
import math
import os
import re
import subprocess
import tokenize

import pytest

from conftest import REPO
from references import sphere_on_wall_in_shear

HOME = os.path.join("scaledem", "physics.py")
# numbers that belong to one formula of physics.py (standard g, Goldman-Cox-Brenner's factors)
LITERALS = {"9.81", "1.7005", "0.944"}
# the Stokes relaxation time / settling velocity written inline: ... / (18 * mu)
STOKES = re.compile(r"/\s*\(\s*18(\.0*)?\s*\*")
PY_DIRS = ("scaledem", "yade_scripts", "postproc", "bench")
CPP_DIRS = ("yade_plugin", os.path.join("coupling", "scalePimpleFoam"))


def files(dirs, exts):
    for d in dirs:
        for root, _, names in os.walk(os.path.join(REPO, d)):
            for n in sorted(names):
                if n.endswith(exts):
                    yield os.path.relpath(os.path.join(root, n), REPO)


def python_offences(text):
    """(line, what) of the home's literals in Python code (tokens: comments and strings aside)."""
    out, code = [], []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type == tokenize.NUMBER and tok.string in LITERALS:
            out.append((tok.start[0], tok.string))
        if tok.type not in (tokenize.COMMENT, tokenize.STRING):
            code.append((tok.start[0], tok.string))
    line_code = {}
    for ln, s in code:
        line_code[ln] = line_code.get(ln, "") + " " + s
    out += [(ln, "rho d^2 / (18 mu)") for ln, s in line_code.items() if STOKES.search(s)]
    return out


def cpp_offences(text):
    text = re.sub(r"//[^\n]*|/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    out = []
    for ln, line in enumerate(text.splitlines(), 1):
        out += [(ln, lit) for lit in LITERALS if re.search(r"(?<![\w.])" + re.escape(lit) + r"(?![\w.])", line)]
        if STOKES.search(line):
            out.append((ln, "rho d^2 / (18 mu)"))
    return out


def test_no_literal_of_the_home_elsewhere():
    """No 9.81, 1.7005, 0.944 or inline rho d^2 / (18 mu) in the code outside scaledem/physics.py."""
    bad = []
    for f in files(PY_DIRS, (".py",)):
        if f != HOME:
            bad += [f"{f}:{ln}: {w}" for ln, w in python_offences(open(os.path.join(REPO, f)).read())]
    for f in files(CPP_DIRS, (".cpp", ".hpp", ".H", ".C")):
        bad += [f"{f}:{ln}: {w}" for ln, w in cpp_offences(open(os.path.join(REPO, f)).read())]
    assert not bad, "formulas or constants of scaledem/physics.py written again:\n" + "\n".join(bad)


def test_the_scan_catches_each_form():
    """The scan itself: each literal and the inline Stokes time are found in code, not in comments."""
    assert python_offences("g = 9.81\nF = 1.7005 * x  # 0.944\ntau = rho * d ** 2 / (18 * mu)\n") == [
        (1, "9.81"), (2, "1.7005"), (3, "rho d^2 / (18 mu)")]
    assert python_offences("s = 'tau = d / (18 * mu)'  # 9.81\n") == []
    assert cpp_offences("const Real g = 9.81; // 1.7005\nReal t = r*d*d/(18*mu);\n") == [(1, "9.81"), (2, "rho d^2 / (18 mu)")]


def test_the_formulas_agree_with_the_independent_references():
    """physics.wall_drag against tests/references.py's Goldman-Cox-Brenner form; the Stokes time
    and settling velocity against their closed forms for case I's crystal (2795 kg/m3, 25 um, in
    934.8 kg/m3 fluid of 2.13e-4 Pa s: tau = 4.56e-4 s)."""
    from scaledem import physics
    mu, a, G = 2.13e-4, 12.5e-6, 1.4e4
    F, T = physics.wall_drag(mu, a, G)
    F_ref, T_ref = sphere_on_wall_in_shear(mu, a, G)
    assert F == pytest.approx(F_ref, rel=1e-12) and T == pytest.approx(T_ref, rel=1e-12)
    assert physics.relaxation_time(2795.0, 25e-6, 2.13e-4) == pytest.approx(4.56e-4, rel=2e-3)
    w = physics.settling_velocity(2795.0, 934.8, 25e-6, 2.13e-4)
    assert w == pytest.approx((2795.0 - 934.8) * 9.81 * 25e-6 ** 2 / (18 * 2.13e-4), rel=1e-12)
    assert physics.sticking_edge(1.0, 1e-6, 1e-9, 0.5) == pytest.approx(math.sqrt(2e-6 / 1e-9) * math.sqrt(0.75) / 0.5)


def test_the_plugin_header_is_generated_from_the_home(tmp_path):
    """The plugin reads standardGravity from a header its build generates from physics.py: the
    generator writes the value Python uses, and no plugin source defines it by hand."""
    from scaledem import physics
    out = subprocess.run(["/usr/bin/python3", "-m", "scaledem.physics"], cwd=REPO, stdout=subprocess.PIPE,
                         text=True, check=True).stdout
    for name, value in physics.CPP_CONSTANTS.items():
        m = re.search(rf"constexpr Real {name} = ([^;]+);", out)
        assert m and float(m.group(1)) == value, out
        defined = [f for f in files(("yade_plugin",), (".cpp", ".hpp"))
                   if re.search(rf"\b(Real|double)\s+{name}\s*=", open(os.path.join(REPO, f)).read())]
        assert not defined, f"{name} is defined by hand in {defined}"
    assert "ScaledemPhysics.hpp" in open(os.path.join(REPO, "yade_plugin", "Makefile")).read()
    assert "scaledem/physics.py" in open(os.path.join(REPO, "toolchain", "build_plugin.sh")).read(), \
        "the plugin's cache key must include physics.py, or a changed constant keeps a stale plugin"


def test_the_openfoam_environment_is_set_in_one_place():
    """Debian OpenFOAM's run settings come from toolchain/foam_env.sh (scaledem.foamio.case.foam_environment
    sources it): no Python file sets WM_PROJECT_* itself, and the environment it gives is v1912's."""
    from scaledem.foamio.case import foam_environment
    bad = [f for f in files(PY_DIRS, (".py",)) if re.search(r"WM_PROJECT\w*\s*=|/usr/share/openfoam", open(os.path.join(REPO, f)).read())]
    assert not bad, f"the OpenFOAM environment written again in {bad}"
    env = foam_environment()
    assert env["WM_PROJECT_VERSION"] == "v1912" and os.path.isdir(env["WM_PROJECT_DIR"]), env.get("WM_PROJECT_DIR")
