"""Scene files (TOML, yade_scripts/scenes/*.toml): the parameters of a study, validated on load.
A missing, mistyped or out-of-range value is an error naming the file, section and key.

Schema: top-level `scene` (the runner: dtb, pipe, ...), `title`, `gravity` [m/s2, 3 numbers];
shared sections [fluid], [flow], [crystals], [contact], [forces], [numerics]; exactly one
[geometry.<kind>] (coil, pipe, ...: the geometry generator's parameters); the scene kind's own
sections (dtb: [seed_fit]); and run scales [scales.<name>].

    from scaledem.study.scene_file import load
    S = load("yade_scripts/scenes/dtb_case_I.toml")
    S["crystals"]["d"], geometry_kind(S), geometry_section(S)
"""
import math
import tomllib

from scaledem.geometry import registry as geometries
from scaledem.schema import (COUNT, FLAG, FRACTION, NON_NEGATIVE, POSITIVE, RANGE, SceneFileError, check_keys, numbers,
                             one_of)
from scaledem.physics import STANDARD_GRAVITY   # g in F_adh = f_adh g m: standard g as a unit, whatever the scene's gravity
from scaledem.coupling.models import DISPERSION_DRIFTS, DISPERSION_MODELS, FLOW_MODELS



# volume flow rate units -> m3/s (the seed gives mL/min for the DTB and m3/day for the valve)
FLOW_UNITS = {"mL/min": lambda v: v * 1e-6 / 60, "m3/s": lambda v: v, "m3/h": lambda v: v / 3600.0,
              "m3/day": lambda v: v / 86400.0}
READINGS = ("per_m3_solution", "per_m3_tube_day", "kg_per_s")
# the walk's fluctuation is clipped at this many sigma (7.5e-8 of the draws): the crystals' speed
# then has a bound, max |U| + WALK_SIGMAS sigma_max, that the capture model's flight step uses
WALK_SIGMAS = 6.0
# "full": springs, hysteresis, friction and adhesion at every contact (the reference);
# "capture": entering the adhesive range is capture, agglomerates in flight, no springs
CONTACT_MODELS = ("full", "capture")
# how the fluid feels the deposit: "particles" (every deposit crystal stays a YADE body, coupled as a
# particle at rest) or "wallLayer" (deposit crystals are a porous layer on the wall, taken out of the
# coupling: with the capture model buried ones leave YADE, scaledem/study/captured_deposit.py; with the
# full law a crystal at rest is deposit for good and stays a static body, scaledem/study/rested_deposit.py)
DEPOSIT_MODELS = ("particles", "wallLayer")
# where the wall layer's surface crystals live: "bodies" (static YADE bodies until buried) or "held"
# (out of YADE at the first output after their capture, held by CaptureEngine as spheres that
# crystals in flight still meet: the deposit costs the collider and the integrator nothing)
DEPOSIT_SURFACES = ("bodies", "held")
# when the capture model's contact sticks: "always" (entering the range is capture) or "edges" (the
# full law's two edges: a body arriving faster than the sticking edge bounces, and a lone crystal on
# a bare wall whose shear beats its rolling limit mu_r a F_adh rolls on: CaptureEngine's bounce and
# rolling state, the walls' shear from the flow the run starts from)
STICKING = ("always", "edges")
# the time-derivative part of the face flux (Rhie-Chow): "openfoam" (fvc::ddtCorr, a limited
# coefficient: the steady flow depends on the fluid step) or "full" (coefficient 1: it does not, so a
# precursor at a long step needs no settling at the run's; coupling/scalePimpleFoam/pEqn.H)
DDT_CORRECTIONS = {"openfoam": -1.0, "full": 1.0}

SHARED = {
    "fluid": {"rho": POSITIVE, "mu": POSITIVE, "flow_rate": NON_NEGATIVE, "flow_rate_unit": one_of(*FLOW_UNITS)},
    "flow": {"model": one_of(*FLOW_MODELS), "turbulence_intensity": POSITIVE, "turbulence_length": POSITIVE,
             "dispersion": one_of(*DISPERSION_MODELS), "turbulent_schmidt": POSITIVE,
             "dispersion_drift": one_of(*DISPERSION_DRIFTS)},
    "crystals": {"rho": POSITIVE, "d": POSITIVE, "f_adh": NON_NEGATIVE, "solid_rate": NON_NEGATIVE,
                 "solid_rate_reading": one_of(*READINGS)},
    "contact": {"E": POSITIVE, "e_pp": FRACTION, "e_pw": FRACTION, "mu_s": NON_NEGATIVE, "mu_d": NON_NEGATIVE,
                "mu_r": NON_NEGATIVE, "range_pp": NON_NEGATIVE, "range_pw": NON_NEGATIVE,
                "model": one_of(*CONTACT_MODELS), "sticking": one_of(*STICKING)},
    "forces": {"drag": one_of("MorsiAlexanderDrag", "SchillerNaumannDrag"),
               "voidage": one_of("none", "DiFelice", "Gidaspow", "GidaspowBlended"),
               "wall_correction": one_of("none", "FaxenBrenner"), "wall_min_gap": POSITIVE,
               "fluid_velocity": one_of("cell", "cellPoint"), "drag_coupling": one_of("held", "relaxed"),
               "pressureGradient": FLAG, "virtualMass": FLAG, "SaffmanMeiLift": FLAG, "rotationalDrag": FLAG},
    "deposit": {"model": one_of(*DEPOSIT_MODELS), "porosity": (lambda v: 0 < v < 1, "in (0, 1)", float),
                "surface": one_of(*DEPOSIT_SURFACES)},
    # numerical choices of the study machinery, each explained in the scene files
    "numerics": {"precursor": NON_NEGATIVE, "safety": FRACTION, "injection_radius": FRACTION,
                 "injection_profile": one_of("uniform", "flux"),
                 "outlet_radius": (lambda v: v >= 1, ">= 1", float), "alpha_min": (lambda v: 0 < v < 1, "in (0, 1)", float),
                 "solver_tol": POSITIVE, "rest_window": COUNT, "freeze_check": COUNT, "verlet_dist": POSITIVE,
                 "overlap_limit": POSITIVE, "displacement_continuity": FLAG, "entrance_length": NON_NEGATIVE,
                 "flow_hold": NON_NEGATIVE,
                 "flow_hold_settle": POSITIVE, "precursor_dt": POSITIVE, "precursor_settle": NON_NEGATIVE,
                 "flight_safety": POSITIVE, "ddt_correction": one_of(*DDT_CORRECTIONS)},
}
# keys that may be left out (the flow's turbulence only matters for realizableKE; dispersion: default
# "none", turbulent_schmidt Sc_t of the dispersion's diffusivity nu_t/Sc_t: default 0.9)
# precursor_dt: the particle-free precursor's step (default: the run's fluid step); precursor_settle:
# then this long at the run's step [s] (default 0)
# flight_safety: the capture model's DEM step in relaxation times, with the relaxed drag (default: safety)
# ddt_correction: DDT_CORRECTIONS (default "openfoam")
TURBULENCE_KEYS = {"turbulence_intensity", "turbulence_length"}
OPTIONAL = {"flow": TURBULENCE_KEYS | {"dispersion", "turbulent_schmidt", "dispersion_drift"}, "contact": {"model", "sticking"},
            "numerics": {"precursor_dt", "precursor_settle", "flight_safety", "ddt_correction"}}
SCENES = {  # each scene kind's own sections
    "dtb": {"seed_fit": {"A": POSITIVE, "B": NON_NEGATIVE, "t_fit": POSITIVE, "t_extrapolate": POSITIVE}},
    "pipe": {},
    # the seed's valve results over 5 s, extrapolated to 2 h, and the experiment's
    "ssv": {"seed_results": {"adhered_mass_2h": POSITIVE, "pressure_2h": POSITIVE, "experiment_mass_2h": POSITIVE,
                             "experiment_pressure_low": POSITIVE, "experiment_pressure_high": POSITIVE,
                             "t_simulated": POSITIVE, "t_extrapolate": POSITIVE},
            # could the deposit jam the sleeve (scaledem/analysis/actuation.py)
            "actuation": {"gap_band": POSITIVE, "shear_strength": RANGE, "actuator_force": RANGE}},
}
# make dtb-calibrate (yade_scripts/dtb_calibrate.py): the one scene entry it varies, the values and
# seeds of its profile, the run scale of its surrogate and the scene entries that surrogate fixes
# ("section.key=value", e.g. the ranges the calibrated value holds with); optional in a dtb scene
CALIBRATION = {"parameter": (lambda v: isinstance(v, str) and v.count(".") == 1, "\"section.key\"", str),
               "values": numbers(2), "seeds": numbers(2, integer=True), "scale": (lambda v: True, "a run scale", str),
               "fixed": (lambda v: isinstance(v, list) and all(isinstance(x, str) and "=" in x and "." in x.split("=")[0]
                                                               for x in v), "a list of \"section.key=value\"", list)}
OPTIONAL_SECTIONS = {"dtb": {"calibration"}}
SCALE = {"length": POSITIVE, "t_end": POSITIVE, "soften": (lambda v: v >= 1, ">= 1", float),
         "injection": POSITIVE, "freeze": (lambda v: v in (0, 1), "0 or 1", float), "fluid_dt": POSITIVE,
         "output_dt": POSITIVE, "vtk_dt": POSITIVE, "checkpoint_dt": POSITIVE,
         "morph": (lambda v: v >= 1, ">= 1", float), "morph_spinup": NON_NEGATIVE,
         "parcel_weight": (lambda v: v >= 1, ">= 1", float)}
# scale keys that may be left out, with their values then; parcel_weight W: each simulated crystal
# stands for W (the injector inserts 1/W of the rate; masses are written as W x the simulated ones)
SCALE_DEFAULTS = {"morph": 1.0, "morph_spinup": 0.0, "parcel_weight": 1.0}
# scale keys of one scene kind (optional, with their defaults): the valve's mesh_factor multiplies
# both cell sizes of [geometry.valve] (a coarse mesh for the default scale)
SCALE_KIND = {"ssv": {"mesh_factor": (lambda v: v >= 1, ">= 1", float)}}
SCALE_KIND_DEFAULTS = {"ssv": {"mesh_factor": 1.0}}
# [calibrated] (any scene): "section.key" = what calibrated that entry (written by write_calibrated)
TOP = {"scene", "title", "gravity", "geometry", "scales", "calibrated"} | set(SHARED)


def validate(data, path="<scene>"):
    kind = data.get("scene")
    if not isinstance(kind, str) or kind not in SCENES:
        raise SceneFileError(f"{path}: 'scene' must be one of {sorted(SCENES)}, got {kind!r}")
    if not isinstance(data.get("title"), str):
        raise SceneFileError(f"{path}: 'title' (a string) is missing")
    g = data.get("gravity")
    if not (isinstance(g, list) and len(g) == 3 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                      and math.isfinite(x) for x in g)):
        raise SceneFileError(f"{path}: 'gravity' must be three numbers [m/s2], got {g!r}")
    unknown = set(data) - TOP - set(SCENES[kind]) - OPTIONAL_SECTIONS.get(kind, set())
    if unknown:
        raise SceneFileError(f"{path}: unknown section or key {sorted(unknown)}; known: {sorted(TOP | set(SCENES[kind]))}")
    for section, keys in {**SHARED, **SCENES[kind]}.items():
        if section not in data:
            raise SceneFileError(f"{path}: section [{section}] is missing")
        check_keys(data[section], keys, f"{path}: [{section}]", OPTIONAL.get(section, ()))
    flow = data["flow"]
    if flow["model"] == "realizableKE":
        for key in sorted(TURBULENCE_KEYS - set(flow)):
            raise SceneFileError(f"{path}: [flow] {key} is missing (needed by model realizableKE)")
    elif flow.get("dispersion", "none") != "none":
        raise SceneFileError(f"{path}: [flow] dispersion = \"{flow['dispersion']}\" needs a RAS flow model (k and nu_t); "
                             f"model is \"{flow['model']}\"")
    geo, kinds = data.get("geometry"), geometries.kinds()
    if not isinstance(geo, dict) or len(geo) != 1 or next(iter(geo)) not in kinds:
        raise SceneFileError(f"{path}: exactly one [geometry.<kind>] section is needed, kind one of {sorted(kinds)}; "
                             f"got {sorted(geo) if isinstance(geo, dict) else geo!r}")
    gk = next(iter(geo))
    check_keys(geo[gk], kinds[gk].schema, f"{path}: [geometry.{gk}]")
    try:   # the relations between dimensions, named like the keys (the geometry's own check)
        kinds[gk].check(geo[gk])
    except ValueError as e:
        raise SceneFileError(f"{path}: {e}")
    scales = data.get("scales")
    if not isinstance(scales, dict) or not scales:
        raise SceneFileError(f"{path}: no [scales.<name>] section")
    for name, sc in scales.items():
        check_keys(sc, dict(SCALE, **SCALE_KIND.get(kind, {})), f"{path}: [scales.{name}]",
                    optional=dict(SCALE_DEFAULTS, **SCALE_KIND_DEFAULTS.get(kind, {})))
    _check_calibration(data, path)
    c = data["contact"]
    if c["mu_d"] > c["mu_s"]:
        raise SceneFileError(f"{path}: [contact] mu_d ({c['mu_d']}) must not exceed mu_s ({c['mu_s']})")
    if data["deposit"]["surface"] == "held" and data["deposit"]["model"] != "wallLayer":
        raise SceneFileError(f"{path}: [deposit] surface = \"held\" needs [deposit] model = \"wallLayer\" (as particles the "
                             f"deposit crystals are coupled YADE bodies)")
    if c.get("sticking", "always") != "always" and c.get("model", "full") != "capture":
        raise SceneFileError(f"{path}: [contact] sticking = \"{c['sticking']}\" needs [contact] model = \"capture\" (the full law "
                             f"rolls crystals by its own rolling resistance)")
    if data["deposit"]["surface"] == "held" and c.get("model", "full") != "capture":
        raise SceneFileError(f"{path}: [deposit] surface = \"held\" needs [contact] model = \"capture\" (CaptureEngine holds "
                             f"the deposit; with the full law deposit crystals stay YADE bodies)")
    f = data["forces"]
    if f["drag_coupling"] == "relaxed" and f["wall_correction"] != "none":
        raise SceneFileError(f"{path}: [forces] drag_coupling = \"relaxed\" needs wall_correction = \"none\": the relaxed "
                             f"drag has one coefficient, and the wall correction's direction-dependent part would stay "
                             f"held between exchanges (explicit)")
    return data


def _entry(data, dotted, where):
    """The value of scene entry "section.key" (a number), or an error naming `where`."""
    sec, _, key = dotted.partition(".")
    if sec not in SHARED or key not in SHARED[sec] or SHARED[sec][key][2] is not float:
        raise SceneFileError(f"{where}: {dotted!r} is not a numeric scene entry (section.key of "
                             f"{sorted(SHARED)})")
    return data[sec].get(key)


def _check_calibration(data, path):
    if "calibration" in data:
        C = data["calibration"]
        check_keys(C, CALIBRATION, f"{path}: [calibration]")
        _entry(data, C["parameter"], f"{path}: [calibration] parameter")
        if C["scale"] not in data["scales"]:
            raise SceneFileError(f"{path}: [calibration] scale {C['scale']!r} has no [scales.{C['scale']}]")
        for x in C["fixed"]:
            _entry(data, x.split("=", 1)[0], f"{path}: [calibration] fixed")
    cal = data.get("calibrated", {})
    if not isinstance(cal, dict):
        raise SceneFileError(f"{path}: [calibrated] must be a section")
    for dotted, note in cal.items():
        _entry(data, dotted, f"{path}: [calibrated]")
        if not isinstance(note, str) or not note:
            raise SceneFileError(f"{path}: [calibrated] {dotted!r} must name its calibration (a string)")


def write_calibrated(path, values, note):
    """Writes calibrated scene entries into the scene file at path: each "section.key" of values
    gets its value and a comment naming the calibration (note), and [calibrated] lists them with
    the note (what a report names); the file is validated before it is replaced."""
    import json
    import os
    S = load(path)
    for dotted in values:
        _entry(S, dotted, f"{path}: calibrated")
    lines = open(path).read().split("\n")

    def header(ln):
        return ln.split("#")[0].strip()
    end = next((i for i, ln in enumerate(lines) if header(ln) == "[calibrated]"), len(lines))
    cal = {} if end == len(lines) else tomllib.loads("\n".join(lines[end:]))["calibrated"]
    lines = lines[:end]
    for dotted, v in values.items():
        sec, key = dotted.split(".")
        head = next((i for i, ln in enumerate(lines) if header(ln) == f"[{sec}]"), None)
        if head is None:
            raise SceneFileError(f"{path}: no section [{sec}] for the calibrated {dotted!r}")
        stop = next((i for i in range(head + 1, len(lines)) if lines[i].startswith("[")), len(lines))
        at = next((i for i in range(head + 1, stop) if lines[i].split("=")[0].strip() == key), None)
        text = f"{key} = {float(v)!r}   # calibrated: {note}"
        if at is None:
            lines.insert(head + 1, text)
        else:
            lines[at] = text
        cal[dotted] = note
    while lines and not lines[-1].strip():
        lines.pop()
    lines += ["", "[calibrated]                # entries set by a calibration, and by which"]
    lines += [f"{json.dumps(k)} = {json.dumps(n)}" for k, n in cal.items()] + [""]
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write("\n".join(lines))
    try:
        load(tmp)
    except SceneFileError:
        os.remove(tmp)
        raise
    os.replace(tmp, path)


def _optional_keys(data, sections):
    """The keys a section may leave out (an override may set them): OPTIONAL's, or a run scale's."""
    if len(sections) == 1:
        return OPTIONAL.get(sections[0], set())
    if len(sections) == 2 and sections[0] == "scales":
        return set(SCALE_DEFAULTS) | set(SCALE_KIND_DEFAULTS.get(data.get("scene"), {}))
    return set()


def load(path, overrides=None):
    """The validated scene of a TOML file; overrides {"section.key": "value"} (a TOML value,
    e.g. from a command line "contact.mu_r=0.1") replace entries before the validation."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise SceneFileError(f"scene file {path} does not exist")
    except tomllib.TOMLDecodeError as e:
        raise SceneFileError(f"{path}: not valid TOML: {e}")
    for dotted, text in (overrides or {}).items():
        *sections, key = dotted.split(".")
        table = data
        for sec in sections:
            if not isinstance(table.get(sec), dict):
                raise SceneFileError(f"{path}: override {dotted}: no section [{'.'.join(sections)}]")
            table = table[sec]
        if key not in table and key not in _optional_keys(data, sections):
            raise SceneFileError(f"{path}: override {dotted}: no key {key!r} in [{'.'.join(sections)}]")
        try:
            table[key] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            table[key] = text   # a bare word: a string
    return validate(data, path)


def geometry_kind(S):
    return next(iter(S["geometry"]))


def geometry_section(S):
    return S["geometry"][geometry_kind(S)]


def flow_rate(S):
    """Q [m3/s] from the scene's flow rate and unit."""
    f = S["fluid"]
    return FLOW_UNITS[f["flow_rate_unit"]](f["flow_rate"])


def gravity(S):
    return tuple(float(x) for x in S["gravity"])


def contact_model(S):
    """The scene's contact model ([contact] model, default "full")."""
    return S["contact"].get("model", "full")


def sticking(S):
    """The capture model's sticking on bare walls ([contact] sticking, default "always")."""
    return S["contact"].get("sticking", "always")


def entrance_wall_length(S):
    """How far from the inlet the wall is not adhesive [m]: the entrance ([numerics] entrance_length
    crystal diameters, where crystals are neither captured nor joined) and the wall range beyond it
    (a crystal there must not be pulled by a wall it may not stick to)."""
    return S["numerics"]["entrance_length"] * S["crystals"]["d"] + S["contact"]["range_pw"]


def crystal_mass(S):
    c = S["crystals"]
    return c["rho"] * math.pi / 6 * c["d"] ** 3


def adhesion_force(S):
    """F_adh = f_adh g m_p (seed eq. 11) of a crystal on a wall: the one definition on the
    Python side (the plugin's is AdhesiveFrictMat.adhesion, with the same g)."""
    return S["crystals"]["f_adh"] * STANDARD_GRAVITY * crystal_mass(S)


def solid_mass_rate(S, volume):
    """Crystal mass rate [kg/s] under the scene's solid_rate_reading (SPEC.md §3); volume: the
    simulated tube volume [m3] (used by the per_m3_tube_day reading)."""
    c = S["crystals"]
    if c["solid_rate_reading"] == "per_m3_solution":
        return c["solid_rate"] * flow_rate(S)          # kg per m3 of solution passing
    if c["solid_rate_reading"] == "kg_per_s":
        return c["solid_rate"]                         # the mass rate itself (the seed's valve: 1.34e-5 kg/s)
    return c["solid_rate"] * volume / 86400.0          # kg per m3 of tube per day


def scale(S, name):
    """The run scale `name` of scene S; an unknown name lists the known ones."""
    if name not in S["scales"]:
        raise SceneFileError(f"scale {name!r} is not in the scene file (no [scales.{name}]); known: {sorted(S['scales'])}")
    return {**SCALE_DEFAULTS, **SCALE_KIND_DEFAULTS.get(S["scene"], {}), **S["scales"][name]}


def deposit_time(R, t):
    """Deposit time t_dep at flow time t (s, a number or an array) of run scale R: the
    morphological factor M (each capture adds M crystals' volume) applies after the spin-up
    morph_spinup (flow time at M = 1: the deposit starts where the crystals reach it, not M times
    later), and the injection factor k multiplies both (k times the crystals, read as k times faster
    deposition: rate-limited). The deposit's quantities are read against t_dep."""
    import numpy as np
    ts = R["morph_spinup"]
    t = np.asarray(t, float)
    out = R["injection"] * np.where(t <= ts, t, ts + R["morph"] * (t - ts))
    return float(out) if out.ndim == 0 else out


def flow_time(R, t_dep):
    """The flow time at which run scale R reaches deposit time t_dep (deposit_time's inverse)."""
    t, ts = t_dep / R["injection"], R["morph_spinup"]
    return t if t <= ts else ts + (t - ts) / R["morph"]


def dispersion(S):
    """The solver's dispersion entry of scene S (yadefoam.case_values)."""
    fl = S["flow"]
    model = fl.get("dispersion", "none")
    return {"model": model} if model == "none" else {"model": model, "Sct": float(fl.get("turbulent_schmidt", 0.9)),
                                                       "maxSigmas": WALK_SIGMAS,
                                                       "drift": fl.get("dispersion_drift", "wellMixed")}


def force_models(S):
    """The solver's forceModels entries ({name: coeffs}) of scene S."""
    f = S["forces"]
    from scaledem.coupling.yadefoam import drag_coeffs
    models = {f["drag"]: drag_coeffs(f["voidage"], f["wall_correction"], f["wall_min_gap"])}
    models.update({m: {} for m in ("pressureGradient", "virtualMass", "SaffmanMeiLift", "rotationalDrag") if f[m]})
    return models
