"""The bench records a report reads (bench/*.json, written by bench/harness.py): each is declared
with the top-level keys the report uses, and a report gets only those (a key it did not declare
is a KeyError, so a bench can change the rest of its record without breaking a report)."""
import json
import os
from typing import NamedTuple

from scaledem import REPO


class Declared(NamedTuple):
    path: str      # relative to the repository
    keys: tuple    # the top-level keys the report reads


# the DTB's acceleration ladder (bench/acceleration_ladder.py)
LADDER = Declared("bench/acceleration_ladder.json", ("summary",))
# the valve's own measurements of its accelerations
VALVE_EXCHANGE = Declared("bench/valve_exchange.json", ("runs", "reference"))
VALVE_CLEAN_FLOW = Declared("bench/valve_clean_flow.json", ("flow_rate_m3_s", "sector_45_vs_90", "resolution_1_vs_2", "runs"))
VALVE_PARCELS = Declared("bench/valve_parcels.json", ("summary", "reading", "reference_weight"))


def read(record, repo=REPO):
    """{key: value} of the record's declared keys that it holds, or None where it was not measured
    here (no file)."""
    path = os.path.join(repo, record.path)
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        data = json.load(fh)
    return {k: data[k] for k in record.keys if k in data}
