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
DRAGS = ("MorsiAlexanderDrag", "SchillerNaumannDrag")
VOIDAGES = ("none", "DiFelice", "Gidaspow")
FLAG = (lambda v: isinstance(v, bool), "true or false", bool)
SCALE = {"length": POSITIVE, "t_end": POSITIVE, "soften": (lambda v: v >= 1, ">= 1", float),
         "injection": POSITIVE, "freeze": (lambda v: v in (0, 1), "0 or 1", float), "fluid_dt": POSITIVE,
         "output_dt": POSITIVE, "vtk_dt": POSITIVE, "checkpoint_dt": POSITIVE}

SCHEMAS = {
    "dtb": {
        "fluid": {"rho": POSITIVE, "mu": POSITIVE, "flow_rate_ml_min": POSITIVE},
        "crystals": {"rho": POSITIVE, "d": POSITIVE, "f_adh": NON_NEGATIVE, "solid_rate": NON_NEGATIVE,
                     "solid_rate_reading": (lambda v: v in READINGS, "one of " + ", ".join(READINGS), str)},
        "contact": {"E": POSITIVE, "e_pp": FRACTION, "e_pw": FRACTION, "mu_s": NON_NEGATIVE, "mu_d": NON_NEGATIVE,
                    "range_pp": NON_NEGATIVE, "range_pw": NON_NEGATIVE},
        "geometry": {"inner_diameter": POSITIVE, "coil_diameter": POSITIVE, "pitch": POSITIVE, "length": POSITIVE,
                     "n_core": COUNT, "n_ring": COUNT, "cell_length": POSITIVE, "segments": COUNT},
        "seed_fit": {"A": POSITIVE, "B": NON_NEGATIVE, "t_fit": POSITIVE, "t_extrapolate": POSITIVE},
        "forces": {"drag": (lambda v: v in DRAGS, "one of " + ", ".join(DRAGS), str),
                   "voidage": (lambda v: v in VOIDAGES, "one of " + ", ".join(VOIDAGES), str),
                   "pressureGradient": FLAG, "virtualMass": FLAG, "SaffmanMeiLift": FLAG, "rotationalDrag": FLAG},
    },
}


class SceneFileError(ValueError):
    pass


def _check_keys(section, keys, where):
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


def validate(data, path="<scene>"):
    kind = data.get("scene")
    if kind not in SCHEMAS:
        raise SceneFileError(f"{path}: 'scene' must be one of {sorted(SCHEMAS)}, got {kind!r}")
    for section, keys in SCHEMAS[kind].items():
        if not isinstance(data.get(section), dict):
            raise SceneFileError(f"{path}: section [{section}] is missing")
        for key in keys:
            if key not in data[section]:
                raise SceneFileError(f"{path}: [{section}] {key} is missing")
        _check_keys(data[section], keys, f"{path}: [{section}]")
    scales = data.get("scales")
    if not isinstance(scales, dict) or not scales:
        raise SceneFileError(f"{path}: no [scales.<name>] section")
    for name, sc in scales.items():
        if not isinstance(sc, dict):
            raise SceneFileError(f"{path}: scales.{name} must be a section")
        for key in SCALE:
            if key not in sc:
                raise SceneFileError(f"{path}: [scales.{name}] {key} is missing")
        _check_keys(sc, SCALE, f"{path}: [scales.{name}]")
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


def flow_rate(S):
    """Q [m3/s] from the scene's mL/min."""
    return S["fluid"]["flow_rate_ml_min"] * 1e-6 / 60


def solid_mass_rate(S):
    """Crystal mass rate [kg/s] under the scene's solid_rate_reading (SPEC.md §3)."""
    c, g = S["crystals"], S["geometry"]
    Q = flow_rate(S)
    if c["solid_rate_reading"] == "per_m3_solution":
        return c["solid_rate"] * Q                      # kg per m3 of solution passing
    tube_volume = math.pi / 4 * g["inner_diameter"] ** 2 * g["length"]
    return c["solid_rate"] * tube_volume / 86400.0      # kg per m3 of tube per day


def scale(S, name):
    """The run scale `name` of scene S; an unknown name lists the known ones."""
    if name not in S["scales"]:
        raise SceneFileError(f"scale {name!r} is not in the scene file; known: {sorted(S['scales'])}")
    return S["scales"][name]


def force_models(S):
    """The solver's forceModels entries ({name: coeffs}) of scene S."""
    f = S["forces"]
    models = {f["drag"]: {"voidage": f["voidage"]}}
    models.update({m: {} for m in ("pressureGradient", "virtualMass", "SaffmanMeiLift", "rotationalDrag") if f[m]})
    return models
