"""The restructuring's check (issue 40): the same study run before and after gives the same outputs.
Compares two run folders of one study, as text, row by row: series.csv (every column but wall_s),
regions.csv, case/postProcessing/pressureDrop.csv, and report.json but for the keys that hold wall
times, paths or dates. A number that differs is measured (largest relative difference), so a
formula whose operations were reordered shows as a difference of order 1e-16, named by key.
    /usr/bin/python3 bench/restructure_identity.py before=<run folder> after=<run folder> name=dtb \
        out=bench/restructure_identity.json [before_commit=9cda74d]"""
import csv
import json
import math
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.harness import provenance, save  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

TABLES = ("series.csv", "regions.csv", os.path.join("case", "postProcessing", "pressureDrop.csv"))
SKIP_COLUMNS = {"wall_s"}
# report.json keys of wall time, paths and dates (a key's name containing one of these)
SKIP_KEYS = ("wall", "seconds", "path", "folder", "date", "scene", "command", "source", "file", "log")


def _number(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def compare_values(a, b, where, out):
    """Walks a and b alike; out[where] = 'identical' or the differences found."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if any(s in k.lower() for s in SKIP_KEYS):
                continue
            if k not in a or k not in b:
                out.setdefault("differs", []).append(f"{where}.{k}: only in {'after' if k not in a else 'before'}")
                continue
            compare_values(a[k], b[k], f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            compare_values(x, y, f"{where}[{i}]", out)
    elif a != b:
        x, y = _number(a), _number(b)
        if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
            rel = abs(x - y) / max(abs(x), abs(y), 1e-300)
            out["max_relative"] = max(out.get("max_relative", 0.0), rel)
            out.setdefault("numbers_differ", []).append(f"{where}: {a!r} vs {b!r} (relative {rel:.2g})")
        elif not (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
            out.setdefault("differs", []).append(f"{where}: {a!r} vs {b!r}")


def compare_table(path_a, path_b):
    rows_a, rows_b = (list(csv.DictReader(open(p))) for p in (path_a, path_b))
    if len(rows_a) != len(rows_b) or (rows_a and set(rows_a[0]) != set(rows_b[0])):
        return {"differs": [f"{len(rows_a)} rows of {sorted(rows_a[0]) if rows_a else []} vs {len(rows_b)} of "
                            f"{sorted(rows_b[0]) if rows_b else []}"]}
    out = {}
    text_same = all(ra[k] == rb[k] for ra, rb in zip(rows_a, rows_b) for k in ra if k not in SKIP_COLUMNS)
    if not text_same:
        for i, (ra, rb) in enumerate(zip(rows_a, rows_b)):
            compare_values({k: v for k, v in ra.items() if k not in SKIP_COLUMNS},
                           {k: v for k, v in rb.items() if k not in SKIP_COLUMNS}, f"row {i + 1}", out)
    return dict(rows=len(rows_a), result="bitwise identical" if text_same else "differs", **out)


def compare_runs(before, after):
    res = {}
    for t in TABLES:
        a, b = os.path.join(before, t), os.path.join(after, t)
        if os.path.exists(a) or os.path.exists(b):
            res[os.path.basename(t)] = compare_table(a, b) if os.path.exists(a) and os.path.exists(b) else \
                {"differs": ["missing in " + ("before" if not os.path.exists(a) else "after")]}
    a, b = os.path.join(before, "report.json"), os.path.join(after, "report.json")
    if os.path.exists(a) and os.path.exists(b):
        out = {}
        compare_values(json.load(open(a)), json.load(open(b)), "report", out)
        res["report.json"] = dict(result="identical" if not out else "differs", **out)
    return res


def main():
    P = parse_args(dict(before="", after="", name="", out="bench/restructure_identity.json", before_commit="9cda74d",
                        command=""), sys.argv[1:])
    for k in ("before", "after", "name"):
        if not P[k]:
            raise SystemExit(f"restructure_identity: {k}= is needed\n{__doc__}")
    path = os.path.join(REPO, P["out"])
    rec = json.load(open(path)) if os.path.exists(path) else {}
    made = provenance("bench/restructure_identity.py", P)
    rec.setdefault("what", "the restructuring into one package (issue 40): the same study run before and after")
    rec.setdefault("compared", "series.csv (every column but wall_s), regions.csv, case/postProcessing/pressureDrop.csv "
                   "as text row by row; report.json but for keys of wall times, paths and dates")
    rec.setdefault("studies", {})[P["name"]] = dict(
        before=f"commit {P['before_commit']} (a git worktree)", after=f"commit {made['commit']}",
        command=P["command"] or made["command"], result=compare_runs(P["before"], P["after"]), machine=made["machine"],
        date=made["date"])
    save(P["out"], rec, "bench/restructure_identity.py", P)
    print(json.dumps(rec["studies"][P["name"]]["result"], indent=1))


if __name__ == "__main__":
    main()
