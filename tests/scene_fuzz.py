"""Scene-file fuzzer (issue 17, item 4): mutated scene files through the loader and a dry run (the
scene built, a few DEM steps, no fluid: the study's dry_run), every case in this one YADE process.

    bin/yade -n -x tests/scene_fuzz.py [cases=500] [seed=1] [steps=10] [out=/tmp/scene_fuzz]

A case is one of yade_scripts/scenes/*.toml with 1 to 3 mutations: a number scaled by 10^k
(|k| <= 15: huge and tiny), negated, zeroed, NaN or infinite; a value of another type; a string
swapped for another allowed value (a unit, a model) or an unknown one; a key or a section left out or
added; the TOML text cut short or garbled. Outcomes:
- ran: the dry run passed its own checks (finite states, the ledger closed);
- refused: a StudyError whose message names the scene file and a [section] (and, for a key's fault,
  its key), or the file for a text that is not TOML;
- failures: "traceback" (any other exception), "unnamed" (a refusal that names no file or section),
  "hang" (longer than LIMIT_S).
Writes <out>/fuzz.json (counts per outcome and per scene, the failures with their mutations and
messages, the wall time) and a last line "scene_fuzz: N cases ..." for tests/test_study.py.
"""
import contextlib
import importlib
import io
import json
import math
import os
import re
import signal
import sys
import time
import tomllib

import numpy as np

from scaledem.study import scene_file  # noqa: E402 (bin/yade puts the repository on the path)
from scaledem.study.scene_tools import parse_args  # noqa: E402
from scaledem.study.study import StudyError, Study  # noqa: E402

from scaledem import REPO  # noqa: E402  (under yade -x, __file__ is YADE's)
P = parse_args(dict(cases=500, seed=1, steps=10, out="/tmp/scene_fuzz"), sys.argv[1:])
SCENES = ["dtb_case_I", "dtb_case_II", "pipe", "ssv"]
SHARE = [0.3, 0.3, 0.2, 0.2]   # of the cases: the valve's dry runs are the slowest (a new mesh: 3 s)
MILD = 0.4       # the share of cases with one mild mutation
LIMIT_S = 20.0   # a case longer than this is a hang (the slowest, a new valve mesh, takes about 4 s)


def dumps(data):
    """TOML text of a scene dictionary (tables of scalars and lists; nested tables as [a.b])."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v) if math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):   # an inline table (a value mutated into a table)
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        raise TypeError(v)

    top, sections = [], []

    def walk(prefix, d):
        scalars = [(k, v) for k, v in d.items() if not (isinstance(v, dict) and v)]
        if prefix:
            sections.append(f"\n[{prefix}]")
        (sections if prefix else top).extend(f"{k} = {value(v)}" for k, v in scalars)
        for k, v in d.items():
            if isinstance(v, dict) and v:
                walk(f"{prefix}.{k}" if prefix else k, v)

    walk("", data)
    return "\n".join(top + sections) + "\n"


def allowed(section, key):
    """The allowed strings of a scene key (scene_file's "one of a, b" description), or []."""
    schema = {**scene_file.SHARED, **{k: v for s in scene_file.SCENES.values() for k, v in s.items()}}
    entry = schema.get(section, {}).get(key)
    if entry and entry[1].startswith("one of "):
        return entry[1][len("one of "):].split(", ")
    return []


def leaves(d, path=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from leaves(v, path + (k,))
        else:
            yield path, k


def tables(d, path=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield path + (k,)
            yield from tables(v, path + (k,))


def table(d, path):
    for k in path:
        d = d[k]
    return d


def mutate(data, rng, mild=False):
    """One mutation of the scene dictionary in place; returns its description. mild: a number
    scaled by 0.3 to 3 or a string swapped for another allowed one (mostly still a valid scene:
    the dry run's share)."""
    op = "mild" if mild else rng.choice(["scale", "scale", "scale", "negate", "zero", "nan", "inf", "type", "enum", "enum", "delete",
                     "extra", "drop_section", "extra_section"])
    if op == "drop_section":
        path = list(tables(data))[rng.integers(len(list(tables(data))))]
        del table(data, path[:-1])[path[-1]]
        return f"drop [{'.'.join(path)}]"
    if op == "extra_section":
        data["zz_section"] = {"x": 1.0}
        return "extra [zz_section]"
    if op == "extra":
        ts = list(tables(data))
        path = ts[rng.integers(len(ts))]
        table(data, path)["zz_key"] = 1.0
        return f"extra [{'.'.join(path)}] zz_key"
    ls = list(leaves(data))
    path, key = ls[rng.integers(len(ls))]
    t = table(data, path)
    v, where = t[key], f"[{'.'.join(path)}] {key}" if path else key
    numbers = isinstance(v, (int, float)) and not isinstance(v, bool)
    if op == "mild":
        if numbers:
            t[key] = v * float(np.exp(rng.uniform(np.log(0.3), np.log(3))))
        elif isinstance(v, str) and allowed(path[-1] if path else "", key):
            t[key] = str(rng.choice(allowed(path[-1], key)))
        elif isinstance(v, bool):
            t[key] = not v
    elif op == "delete":
        del t[key]
    elif op == "scale" and numbers:
        t[key] = v * 10.0 ** int(rng.integers(-15, 16)) if v != 0 else 10.0 ** int(rng.integers(-15, 16))
    elif op == "scale" and isinstance(v, list) and v:
        k = int(rng.integers(len(v)))
        v = list(v)
        v[k] = v[k] * 10.0 ** int(rng.integers(-15, 16)) if isinstance(v[k], (int, float)) else v[k]
        t[key] = v
    elif op == "negate" and numbers:
        t[key] = -v
    elif op == "zero" and numbers:
        t[key] = 0.0
    elif op == "nan" and numbers:
        t[key] = float("nan")
    elif op == "inf" and numbers:
        t[key] = float("inf") * (1 if rng.random() < 0.5 else -1)
    elif op == "enum" and isinstance(v, str):
        names = [n for n in allowed(path[-1] if path else "", key) if n != v]
        t[key] = names[rng.integers(len(names))] if names and rng.random() < 0.7 else "zz_unknown"
    else:   # another type (also what an op that does not fit the value falls back to)
        op = "type"
        t[key] = [v, v] if not isinstance(v, list) else ("text" if rng.random() < 0.5 else True)
        if rng.random() < 0.3:
            t[key] = "text" if not isinstance(v, str) else 1.0
    return f"{op} {where}"


def garble(text, rng):
    """The TOML text cut short or with a character replaced."""
    if rng.random() < 0.5:
        return text[:int(rng.integers(len(text)))], "cut"
    k = int(rng.integers(len(text)))
    return text[:k] + str(rng.choice(list("=[]\"#{"))) + text[k + 1:], "garble"


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


RUNNERS = {}
MESHES = {}   # a valve's mesh by its [geometry.valve] and mesh factor: gmsh and gmshToFoam take seconds
MESH_STATE = ("_meshed", "_model", "_wall_surfaces", "_cells", "_polymesh", "points", "inlet_face_centres",
              "inlet_face_areas")


def geometry(kind, study):
    """The scene runner's geometry (yade_scripts/<kind>.py); a valve with the geometry and mesh
    factor of an earlier case gets that case's mesh (the rest, flow rate and passage numbers, is
    its own)."""
    runner = RUNNERS.setdefault(kind, importlib.import_module(f"yade_scripts.{kind}"))
    geo, info = runner.geometry(study)
    if kind == "ssv":
        key = json.dumps([study.scene["geometry"], study.scale["mesh_factor"]], sort_keys=True)
        if key in MESHES:
            for a in MESH_STATE:
                setattr(geo, a, getattr(MESHES[key], a))
        else:
            geo._convert()
            MESHES[key] = geo
    return geo, info


def names_the_fault(message, path):
    """A refusal names the file and a section (a TOML syntax error: the file and its position)."""
    if path not in message:
        return False
    return bool(re.search(r"\[[A-Za-z_][\w.<>]*\]|'(scene|title|gravity)'|not valid TOML|does not exist", message))


def run_case(path, kind, steps):
    from yade import O
    O.reset()
    with contextlib.redirect_stdout(io.StringIO()):
        study = Study(kind, default_scene=path, argv=[f"scene={path}", f"out={os.path.join(P['out'], 'run')}",
                                                      f"dry_run={steps}"])
        study.run(*study.build(lambda s: geometry(kind, s)))


def main():
    rng = np.random.default_rng(int(P["seed"]))
    os.makedirs(P["out"], exist_ok=True)
    originals = {n: open(os.path.join(REPO, "yade_scripts", "scenes", n + ".toml")).read() for n in SCENES}
    counts, per_scene, failures, seconds = {}, {}, [], []
    signal.signal(signal.SIGALRM, _alarm)
    t0 = time.time()
    for case in range(int(P["cases"])):
        name = str(rng.choice(SCENES, p=SHARE))
        data = tomllib.loads(originals[name])
        kind = data["scene"]
        what = []
        mild = rng.random() < MILD
        for _ in range(1 if mild else int(rng.integers(1, 4))):
            what.append(mutate(data, rng, mild))
        text = dumps(data)
        if rng.random() < 0.05:
            text, how = garble(text, rng)
            what.append(how)
        path = os.path.join(P["out"], f"case_{case:04d}.toml")
        with open(path, "w") as fh:
            fh.write(text)
        message, t_case = "", time.time()
        signal.setitimer(signal.ITIMER_REAL, LIMIT_S)
        try:
            run_case(path, kind, int(P["steps"]))
            outcome = "ran"
        except Hang:
            outcome = "hang"
        except StudyError as e:
            message = str(e.code)
            outcome = "refused" if names_the_fault(message, path) else "unnamed"
        except Exception as e:   # noqa: BLE001 - any other exception is the failure this counts
            import traceback
            message = "".join(traceback.format_exception(e))[-1500:]
            outcome = "traceback"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        seconds.append((time.time() - t_case, case, name, outcome, what))
        counts[outcome] = counts.get(outcome, 0) + 1
        per_scene.setdefault(name, {}).setdefault(outcome, 0)
        per_scene[name][outcome] += 1
        if outcome in ("traceback", "unnamed", "hang"):
            failures.append(dict(case=case, scene=name, mutations=what, outcome=outcome, message=message, file=path))
        elif outcome == "ran" or message:
            os.remove(path)
    wall = time.time() - t0
    with open(os.path.join(P["out"], "fuzz.json"), "w") as fh:
        json.dump(dict(command="bin/yade -n -x tests/scene_fuzz.py " + " ".join(sys.argv[1:]), cases=int(P["cases"]),
                       seed=int(P["seed"]), wall_s=wall, counts=counts,
                       slowest=[dict(seconds=s, case=c, scene=n, outcome=o, mutations=w) for s, c, n, o, w in sorted(seconds)[::-1][:10]], per_scene=per_scene, failures=failures), fh, indent=1)
    for f in failures[:5]:
        print(f"scene_fuzz: {f['outcome']}: case {f['case']} ({f['scene']}: {'; '.join(f['mutations'])}): "
              f"{f['message'][-600:]}")
    print(f"scene_fuzz: {P['cases']} cases in {wall:.1f} s: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
          + f"; failures {len(failures)}; {os.path.join(P['out'], 'fuzz.json')}", flush=True)


main()
