"""Shared helpers: run scenes through bin/yade with a time limit; never hang."""
import json
import os
import subprocess
import time

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
YADE = os.path.join(REPO, "bin", "yade")
# the scripts the tests start (postproc/, yade_scripts/, bench/) import the package from the root
os.environ["PYTHONPATH"] = REPO + (os.pathsep + os.environ["PYTHONPATH"] if os.environ.get("PYTHONPATH") else "")


# the test being set up or run: make test-fast's tier must not start YADE (run_yade refuses there)
_current = {"coupled": True, "test": None}


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    _current.update(coupled=item.get_closest_marker("coupled") is not None, test=item.nodeid)


def run_yade(script, args=(), timeout=600, cwd=None):
    """Runs `bin/yade -n -x script args`; returns (returncode, output, seconds). Only from a test
    marked coupled (or a fixture of one): the fast tier stays fast."""
    if not _current["coupled"]:
        pytest.fail(f"{_current['test']} starts YADE ({os.path.basename(script)}) but is not marked "
                    "@pytest.mark.coupled: make test-fast would run it")
    t0 = time.time()
    try:
        p = subprocess.run([YADE, "-n", "-x", script, *args], cwd=cwd or REPO, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=timeout)
        return p.returncode, p.stdout, time.time() - t0
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        pytest.fail(f"{script} did not finish within {timeout} s:\n{out[-3000:]}")


def side_by_side(fn, keys):
    """{key: fn(key)}, two calls at a time: for independent single-process solver runs (the machine
    has two cores; not for coupled runs, whose YADE and fluid processes already share them).
    Build meshes before (gmsh's state is global)."""
    from concurrent.futures import ThreadPoolExecutor
    keys = list(keys)
    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(keys, pool.map(fn, keys)))


def run_scene(name, out_dir, args=(), timeout=600):
    """Runs yade_scripts/<name>.py with out=<out_dir>; fails with the log on error;
    returns (result.json as dict, wall seconds)."""
    rc, out, dt = run_yade(os.path.join(REPO, "yade_scripts", name + ".py"), [f"out={out_dir}", *args], timeout)
    assert rc == 0, f"{name} failed (exit {rc}):\n{out[-4000:]}"
    with open(os.path.join(out_dir, "result.json")) as fh:
        return json.load(fh), dt


_REPORTS = []


@pytest.fixture
def report(request):
    """report(line): a line of the test's findings, printed at the end of the test output (the
    fuzzer's case counts, for instance), whether the test passes or not."""
    return lambda line: _REPORTS.append(f"{request.node.name}: {line}")


def pytest_terminal_summary(terminalreporter):
    if _REPORTS:
        terminalreporter.section("reported by the tests")
        for line in _REPORTS:
            terminalreporter.write_line(line)
