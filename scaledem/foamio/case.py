"""An OpenFOAM case folder as files: dictionary values and files, the system files a utility
needs, Debian OpenFOAM's utilities, time folders (serial or decomposed) and fields written to
their end. Plain python3; nothing here knows about YADE or our solver."""
import os
import re
import subprocess

from scaledem import REPO


def foam_value(v):
    """Python value -> OpenFOAM dictionary text."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, dict):
        return "{ " + " ".join(f"{k} {foam_value(x)};" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "(" + " ".join(foam_value(x) for x in v) + ")"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def vector_field(values):
    """An OpenFOAM nonuniform List<vector> from an (N,3) array."""
    rows = "\n".join("(%.12g %.12g %.12g)" % tuple(v) for v in values)
    return "nonuniform List<vector> %d\n(\n%s\n)" % (len(values), rows)


TIME_NAME = re.compile(r"[0-9.eE+-]+")


def time_folders(case_dir):
    """{name: time} of the time folders of a case (the serial layout, or processor0 of a
    decomposed one): the one place that scans them."""
    base = rank_folders(case_dir)[0]
    out = {}
    for d in os.listdir(base):
        if TIME_NAME.fullmatch(d) and os.path.isdir(os.path.join(base, d)):
            try:
                out[d] = float(d)
            except ValueError:
                pass
    return out


def rank_folders(case_dir):
    """The folders that hold time folders: processor0..N-1 of a decomposed case, else the case."""
    procs = sorted((d for d in os.listdir(case_dir) if re.fullmatch(r"processor\d+", d)), key=lambda d: int(d[9:]))
    return [os.path.join(case_dir, d) for d in procs] or [case_dir]


def latest_time(case_dir):
    """Name of the newest time folder; an error if there is none."""
    times = time_folders(case_dir)
    if not times:
        raise FileNotFoundError(f"no time folders in {case_dir}")
    return max(times, key=times.get)


_FOAM_ENV = {}


def foam_environment():
    """This process's environment with Debian OpenFOAM's run settings, as toolchain/foam_env.sh
    (the one place they are written) sets them."""
    if not _FOAM_ENV:
        script = os.path.join(REPO, "toolchain", "foam_env.sh")
        p = subprocess.run(["bash", "-c", f'. "{script}" run && env -0'], stdout=subprocess.PIPE, check=True)
        _FOAM_ENV.update(kv.split("=", 1) for kv in p.stdout.decode().split("\0") if "=" in kv)
    return dict(_FOAM_ENV)


def foam_run(cmd, case_dir):
    """Runs a Debian OpenFOAM utility in case_dir; a failure raises with its log."""
    log = os.path.join(case_dir, "log." + cmd[0])
    env = foam_environment()
    with open(log, "w") as fh:
        rc = subprocess.call(cmd + ["-case", case_dir], stdout=fh, stderr=subprocess.STDOUT, env=env)
    if rc != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {case_dir} (exit {rc}); log: {log}")


def write_foam_dict(path, body):
    """An OpenFOAM dictionary file (object named after the file) with body."""
    with open(path, "w") as fh:
        fh.write("FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object %s;\n}\n%s\n"
                 % (os.path.basename(path), body))


def minimal_system(case_dir, application):
    """The system files a mesh utility needs (controlDict, empty schemes and solution), where the
    case has none: for utilities run on a bare mesh (checkMesh, gmshToFoam, createPatch)."""
    system = os.path.join(case_dir, "system")
    os.makedirs(system, exist_ok=True)
    files = {"controlDict": f"application {application};\nstartTime 0;\nendTime 1;\ndeltaT 1;\n"
                            "writeControl timeStep;\nwriteInterval 1;\nwriteFormat ascii;\n",
             "fvSchemes": "".join(f"{k} {{}}\n" for k in ("ddtSchemes", "gradSchemes", "divSchemes", "laplacianSchemes",
                                                          "interpolationSchemes", "snGradSchemes")),
             "fvSolution": ""}
    for name, body in files.items():
        if not os.path.exists(os.path.join(system, name)):
            write_foam_dict(os.path.join(system, name), body)


def check_mesh(case_dir):
    """checkMesh on the case's constant/polyMesh (system files written if the case has none);
    returns its output, raises naming the failed checks unless it ends in 'Mesh OK'."""
    minimal_system(case_dir, "checkMesh")
    foam_run(["checkMesh"], case_dir)
    out = open(os.path.join(case_dir, "log.checkMesh")).read()
    if "Mesh OK." not in out:
        bad = [line.strip() for line in out.splitlines() if "***" in line]
        raise RuntimeError(f"checkMesh failed in {case_dir}: {'; '.join(bad) or 'see log.checkMesh'}")
    return out


def field_complete(path):
    """The OpenFOAM field file at path has been written to its end (OpenFOAM's closing comment)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            fh.seek(max(0, fh.tell() - 200))
            return b"// ****" in fh.read()
    except OSError:
        return False


def written_field(case_dir, name, timeout=60.0):
    """Path of field `name` in the newest time folder once the solver has finished writing it
    (after stop_fluid the solver writes while YADE goes on): its last line is OpenFOAM's
    closing comment. An error naming the field after timeout seconds."""
    import time
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            path = os.path.join(case_dir, latest_time(case_dir), name)
        except (OSError, ValueError):
            path = None
        if path and field_complete(path):
            return path
        time.sleep(0.2)
    raise TimeoutError(f"the fluid did not write {name} in {case_dir} within {timeout} s")
