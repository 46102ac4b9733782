"""Scene files (TOML, yade_scripts/scenes/*.toml): the parameters of a study, validated on load.
A missing, mistyped or out-of-range value is an error naming the file, section and key.

    from yade_scripts.scene_file import load
    S = load("yade_scripts/scenes/dtb_case_I.toml")
    S["crystals"]["d"]
"""
import math
import tomllib

# section -> key -> (check, description, type); every key listed here is required
POSITIVE = (lambda v: v > 0, "> 0", float)
NON_NEGATIVE = (lambda v: v >= 0, ">= 0", float)
FRACTION = (lambda v: 0 < v <= 1, "in (0, 1]", float)
COUNT = (lambda v: v >= 1 and float(v).is_integer(), "an integer >= 1", float)
READINGS = ("per_m3_solution", "per_m3_tube_day")

SCHEMAS = {
    "dtb": {
        "fluid": {"rho": POSITIVE, "mu": POSITIVE, "flow_rate_ml_min": POSITIVE},
        "crystals": {"rho": POSITIVE, "d": POSITIVE, "f_adh": NON_NEGATIVE, "solid_rate": NON_NEGATIVE,
                     "solid_rate_reading": (lambda v: v in READINGS, "one of " + ", ".join(READINGS), str)},
        "contact": {"E": POSITIVE, "e_pp": FRACTION, "e_pw": FRACTION, "mu_s": NON_NEGATIVE, "mu_d": NON_NEGATIVE,
                    "range_pp": NON_NEGATIVE, "range_pw": NON_NEGATIVE},
        "geometry": {"inner_diameter": POSITIVE, "coil_diameter": POSITIVE, "pitch": NON_NEGATIVE, "length": POSITIVE,
                     "n_core": COUNT, "n_ring": COUNT, "cell_length": POSITIVE, "segments": COUNT},
        "seed_fit": {"A": POSITIVE, "B": NON_NEGATIVE, "t_fit": POSITIVE, "t_extrapolate": POSITIVE},
    },
}


class SceneFileError(ValueError):
    pass


def validate(data, path="<scene>"):
    kind = data.get("scene")
    if kind not in SCHEMAS:
        raise SceneFileError(f"{path}: 'scene' must be one of {sorted(SCHEMAS)}, got {kind!r}")
    for section, keys in SCHEMAS[kind].items():
        if not isinstance(data.get(section), dict):
            raise SceneFileError(f"{path}: section [{section}] is missing")
        for key, (ok, what, typ) in keys.items():
            if key not in data[section]:
                raise SceneFileError(f"{path}: [{section}] {key} is missing")
            v = data[section][key]
            if typ is float and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)):
                raise SceneFileError(f"{path}: [{section}] {key} must be a number, got {v!r}")
            if not ok(v):
                raise SceneFileError(f"{path}: [{section}] {key} must be {what}, got {v!r}")
        unknown = set(data[section]) - set(keys)
        if unknown:
            raise SceneFileError(f"{path}: [{section}] unknown key(s) {sorted(unknown)}; known: {sorted(keys)}")
    c = data.get("contact", {})
    if kind == "dtb" and c["mu_d"] > c["mu_s"]:
        raise SceneFileError(f"{path}: [contact] mu_d ({c['mu_d']}) must not exceed mu_s ({c['mu_s']})")
    return data


def load(path):
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise SceneFileError(f"scene file {path} does not exist")
    except tomllib.TOMLDecodeError as e:
        raise SceneFileError(f"{path}: not valid TOML: {e}")
    return validate(data, path)


def solid_mass_rate(S):
    """Crystal mass rate [kg/s] under the scene's solid_rate_reading (SPEC.md §3)."""
    c, f, g = S["crystals"], S["fluid"], S["geometry"]
    Q = f["flow_rate_ml_min"] * 1e-6 / 60
    if c["solid_rate_reading"] == "per_m3_solution":
        return c["solid_rate"] * Q                      # kg per m3 of solution passing
    tube_volume = math.pi / 4 * g["inner_diameter"] ** 2 * g["length"]
    return c["solid_rate"] * tube_volume / 86400.0      # kg per m3 of tube per day
