"""Issue 17, item 3: runs that survive faults. The smallest coupled scene (yade_scripts/pipe.py, 0.6
ms, checkpoints every 0.2 ms) killed inside a checkpoint write (YADE, at each of its four steps, and
the fluid solver), on a full disk (an injected ENOSPC after N bytes, and a real 300 kB folder where
mounting is allowed), and resumed; a corrupted checkpoint is refused. The fault hooks are
scaledem/study/study.WriteFaults ($SCALEDEM_FAULTS)."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, YADE

sys.path.insert(0, REPO)
from scaledem.foamio.foam_fields import read_csv  # noqa: E402

# every test here starts YADE or the fluid solver (make test-fast leaves them out)
pytestmark = pytest.mark.coupled

PIPE = os.path.join(REPO, "yade_scripts", "pipe.py")
T_END = 6e-4


def run(out, *args, faults="", timeout=300):
    env = dict(os.environ, SCALEDEM_FAULTS=faults)
    p = subprocess.run([YADE, "-n", "-x", PIPE, f"out={out}", *args], cwd=REPO, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout)
    return p.returncode, p.stdout


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run, and the bytes its outputs hold after the first checkpoint (0.2 ms)."""
    base = tmp_path_factory.mktemp("reference")
    full, first = str(base / "full"), str(base / "first")
    for out, t in ((full, T_END), (first, 2e-4)):
        rc, log = run(out, f"t_end={t}")
        assert rc == 0, log[-3000:]
    counted = [os.path.join(first, f) for f in ("series.csv", "regions.csv", "checkpoint.npz", "checkpoint.json")]
    counted += [os.path.join(first, "vtk", f) for f in os.listdir(os.path.join(first, "vtk"))]
    return full, sum(os.path.getsize(f) for f in counted)


def checkpoint_t(out):
    with open(os.path.join(out, "checkpoint.json")) as fh:
        return json.load(fh)["t"]


def assert_continues(out, full):
    """Resumed to T_END, the rows are the uninterrupted run's: none lost, none repeated, the same
    values (dp to 1e-9: the fluid's fields restart from 12 digits; the injected mass to round-off)."""
    rc, log = run(out, f"t_end={T_END}", "resume=1")
    assert rc == 0, log[-3000:]
    a, b = read_csv(os.path.join(full, "series.csv")), read_csv(os.path.join(out, "series.csv"))
    assert np.array_equal(a["t"], b["t"]), (a["t"], b["t"])
    assert np.allclose(b["dp_Pa"], a["dp_Pa"], rtol=1e-9, atol=0), (a["dp_Pa"], b["dp_Pa"])
    assert np.allclose(b["injected_mass_kg"], a["injected_mass_kg"], rtol=1e-12, atol=0)
    return log


@pytest.mark.parametrize("step", [1, 2, 3, 4])
def test_yade_killed_inside_a_checkpoint_write_resumes_from_the_last_complete_one(tmp_path, reference, step):
    """Killed (SIGKILL) at the second checkpoint (0.4 ms) after step 1 (both files written to
    temporary names), 2 (the arrays moved aside), 3 (the new arrays in place, the json still the old
    one: the pair a write of the arrays then the json leaves, and which resumed the old time with the
    new crystals) or 4 (all in place): the resume starts from 0.2 ms, or 0.4 ms after step 4."""
    full, _ = reference
    out = str(tmp_path / "run")
    rc, log = run(out, f"t_end={T_END}", faults=f"checkpoint_kill=2:{step}")
    assert rc == -9 or rc == 137, (rc, log[-2000:])
    log = assert_continues(out, full)
    assert f"resumed at t = {4e-4 if step == 4 else 2e-4:g} s" in log, log[-2000:]


def test_fluid_killed_during_a_checkpoint_write(tmp_path, reference):
    """The fluid solver killed (SIGKILL) while YADE writes its second checkpoint: YADE stops within
    a second, naming the solver (it would block in an MPI receive forever), and the resume continues."""
    full, _ = reference
    out = str(tmp_path / "run")
    rc, log = run(out, f"t_end={T_END}", faults="fluid_kill=2:1", timeout=120)
    assert rc == 3 and "the fluid solver (pid" in log and "died" in log, (rc, log[-2000:])
    assert checkpoint_t(out) in (2e-4, 4e-4)
    assert_continues(out, full)


def test_a_full_disk_stops_the_run_with_a_message_and_an_intact_checkpoint(tmp_path, reference):
    """ENOSPC from the first byte past the first checkpoint: the run stops with a message naming the
    fault and the checkpoint to resume from (no traceback), which then resumes."""
    full, first_bytes = reference
    out = str(tmp_path / "run")
    rc, log = run(out, f"t_end={T_END}", faults=f"enospc_after={first_bytes + 1}")
    assert rc != 0 and "No space left on device" in log and "last complete checkpoint is at t = 0.0002 s" in log, \
        (rc, log[-2000:])
    assert "Traceback" not in log, log[-3000:]
    assert checkpoint_t(out) == 2e-4
    assert_continues(out, full)


def test_a_real_small_folder_fills_up(tmp_path, reference, report):
    """The same in a real 300 kB folder (tmpfs; skipped where mounting is refused): whichever side
    hits the full disk first (YADE's outputs or the fluid's time folders), the run stops with a
    message, not a traceback or a hang, and the last checkpoint reads back."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mnt)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        pytest.skip(f"mounting a small tmpfs was refused here ({p.stdout.strip()})")
    try:
        rc, log = run(str(mnt / "run"), f"t_end={T_END}", timeout=120)
        assert rc != 0, "the run fitted in 300 kB: the test needs a folder it fills"
        assert "Traceback" not in log, log[-3000:]
        assert ("No space left on device" in log) or ("the fluid solver (pid" in log and "died" in log), log[-2000:]
        report(next(line for line in log.splitlines()[::-1] if "No space" in line or "died" in line)[:300])
        ck = os.path.join(str(mnt / "run"), "checkpoint.json")
        if os.path.exists(ck):   # a checkpoint written before the disk filled is whole
            from scaledem.study.study import StudyOutputs
            meta, arr = StudyOutputs(str(mnt / "run"), resume=True).load_checkpoint()
            assert meta["t"] > 0 and len(arr["ids"]) == len(arr["radius"])
    finally:
        subprocess.run(["umount", "-l", str(mnt)])


CORRUPTIONS = {
    "arrays cut short": lambda d: open(os.path.join(d, "checkpoint.npz"), "r+b").truncate(
        os.path.getsize(os.path.join(d, "checkpoint.npz")) // 2),
    "json garbled": lambda d: open(os.path.join(d, "checkpoint.json"), "w").write("{\"t\": 2e-4, \"ledger\""),
    "arrays of another write": lambda d: (os.remove(os.path.join(d, "checkpoint.npz")),
                                          os.replace(os.path.join(d, "checkpoint.prev.npz"),
                                                     os.path.join(d, "checkpoint.npz"))),
    "json without its time": lambda d: open(os.path.join(d, "checkpoint.json"), "w").write("{}"),
}


@pytest.mark.parametrize("how", list(CORRUPTIONS))
def test_a_corrupted_checkpoint_is_refused_with_a_message(tmp_path, reference, how):
    full, _ = reference
    out = str(tmp_path / "run")
    shutil.copytree(full, out)
    if how == "arrays of another write":   # the previous arrays only: the json's are gone
        assert os.path.exists(os.path.join(out, "checkpoint.prev.npz"))
    CORRUPTIONS[how](out)
    rc, log = run(out, "t_end=8e-4", "resume=1", timeout=120)
    assert rc != 0 and "checkpoint" in log and "cannot be read" in log, (rc, log[-2000:])
    assert "Traceback" not in log, log[-3000:]
