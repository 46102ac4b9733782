"""Read what our solver writes: ASCII volFields (internalField) and the postProcessing CSVs.
The time folders of a case: scaledem.foamio.case."""
import csv
import re

import numpy as np


def read_internal_field(path):
    """internalField of an ASCII OpenFOAM field file: (N,) scalars or (N,3) vectors; a uniform
    field is returned as a single value."""
    text = open(path).read()
    m = re.search(r"internalField\s+uniform\s+([^;]+);", text)
    if m:
        v = m.group(1).strip().strip("()").split()
        return np.array([float(x) for x in v]) if len(v) > 1 else float(v[0])
    m = re.search(r"internalField\s+nonuniform\s+List<(\w+)>\s*(\d+)\s*\(", text)
    if not m:
        raise ValueError(f"{path}: no internalField found")
    n, body = int(m.group(2)), text[m.end():]
    if m.group(1) == "scalar":
        vals = np.array(body.split(")", 1)[0].split(), float)
    else:
        vals = np.array(re.findall(r"\(([^()]*)\)", body[:body.index("\n)")])[:n], dtype=object)
        vals = np.array([np.array(v.split(), float) for v in vals])
    if len(vals) != n:
        raise ValueError(f"{path}: expected {n} values, read {len(vals)}")
    return vals


def read_csv(path):
    """A postProcessing CSV as {column: np.array}."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"{path} has no rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


CLOCKS = ("t", "t_dep")   # the study tables' clocks: flow time and deposit time (scaledem/study/study.py)


def region_names(regions):
    """The wall-region columns of a study's regions.csv (read_csv), without its clocks."""
    return [k for k in regions if k not in CLOCKS]
