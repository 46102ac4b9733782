"""The scene files' value types and the check of a section against them: a key's (check,
description, type). Plain python3, no package imports: the scene schema (scaledem/study/scene_file.py)
and each geometry's own keys (scaledem/geometry/registry.py) use the same types."""
import math

# a key's (check, description, type)
POSITIVE = (lambda v: v > 0, "> 0", float)
NON_NEGATIVE = (lambda v: v >= 0, ">= 0", float)
FRACTION = (lambda v: 0 < v <= 1, "in (0, 1]", float)
COUNT = (lambda v: 1 <= v <= 1e9 and float(v).is_integer(), "an integer in [1, 1e9]", float)
FLAG = (lambda v: isinstance(v, bool), "true or false", bool)


def one_of(*names):
    return (lambda v: v in names, "one of " + ", ".join(names), str)


HEIGHTS = (lambda v: isinstance(v, list) and len(v) >= 1 and all(
    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in v),
    "a list of numbers > 0", list)
RANGE = (lambda v: isinstance(v, list) and len(v) == 2 and all(
    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in v) and v[0] <= v[1],
    "[low, high], two numbers 0 < low <= high", list)

def numbers(n_min, integer=False):
    what = f"a list of at least {n_min} {'integers >= 1' if integer else 'numbers > 0'}"
    return (lambda v: isinstance(v, list) and len(v) >= n_min and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0
        and (not integer or float(x).is_integer()) for x in v), what, list)



class SceneFileError(ValueError):
    """A scene file's value that is missing, mistyped or out of range (the message names the file, section and key)."""


def check_keys(section, keys, where, optional=()):
    if not isinstance(section, dict):
        raise SceneFileError(f"{where} must be a section")
    for key in keys:
        if key not in section and key not in optional:
            raise SceneFileError(f"{where} {key} is missing")
    for key, v in section.items():
        if key not in keys:
            raise SceneFileError(f"{where} unknown key {key!r}; known: {sorted(keys)}")
        ok, what, typ = keys[key]
        if typ is float and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)):
            raise SceneFileError(f"{where} {key} must be a number, got {v!r}")
        if typ is str and not isinstance(v, str):
            raise SceneFileError(f"{where} {key} must be a string, got {v!r}")
        if not ok(v):
            raise SceneFileError(f"{where} {key} must be {what}, got {v!r}")
