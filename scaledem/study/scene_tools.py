"""Machinery shared by every scene (run inside bin/yade): parameters from the command line,
materials, DEM walls from a geometry, the engine list with the coupling engine in place.
A scene is a parameter set plus a geometry; it should not need more than these calls."""
import json
import os
import sys

import numpy as np


def parse_args(defaults, argv=None):
    """key=value arguments after the script name, typed like the defaults; unknown keys and
    bad values are errors that name the key."""
    params = dict(defaults)
    for arg in (sys.argv[1:] if argv is None else argv):
        if "=" not in arg:
            raise SystemExit(f"argument '{arg}' is not key=value; known keys: {', '.join(sorted(defaults))}")
        k, v = arg.split("=", 1)
        if k not in defaults:
            raise SystemExit(f"unknown parameter '{k}'; known: {', '.join(sorted(defaults))}")
        typ = type(defaults[k])
        try:
            params[k] = (v.lower() in ("1", "true", "yes")) if typ is bool else typ(v)
        except ValueError:
            raise SystemExit(f"parameter '{k}': cannot read '{v}' as {typ.__name__}")
    return params


def adhesive_material(E, e, mu_s, mu_d, f_adh, range_pp, range_pw, density, ks_ratio=0.25, label=None, mu_r=0.0):
    """Our plugin's AdhesiveFrictMat, checked: a bad value names its parameter. mu_r: rolling
    friction (0: none)."""
    from yade import AdhesiveFrictMat
    checks = {"E": E > 0, "e": 0 < e <= 1, "mu_s": mu_s >= 0, "mu_d": 0 <= mu_d <= mu_s or mu_s == 0,
              "f_adh": f_adh >= 0, "range_pp": range_pp >= 0, "range_pw": range_pw >= 0, "density": density > 0,
              "mu_r": mu_r >= 0}
    bad = [k for k, ok in checks.items() if not ok]
    if bad:
        vals = dict(E=E, e=e, mu_s=mu_s, mu_d=mu_d, f_adh=f_adh, range_pp=range_pp, range_pw=range_pw, density=density,
                    mu_r=mu_r)
        raise ValueError("invalid material parameter(s): " + ", ".join(f"{k}={vals[k]}" for k in bad))
    m = AdhesiveFrictMat(young=E, poisson=ks_ratio, restitution=e, staticFriction=mu_s, dynamicFriction=mu_d,
                         fAdh=f_adh, adhRangePP=range_pp, adhRangePW=range_pw, density=density, rollingFriction=mu_r)
    if label:
        m.label = label
    return m


def add_walls(triangles, material):
    """YADE facets from (T,3,3) wall triangles (a geometry's own wall faces); returns ids."""
    from yade import O, utils
    return O.bodies.append([utils.facet([tuple(v) for v in tri], material=material, fixed=True, wire=True)
                            for tri in np.asarray(triangles)])


def box_triangles(lo, hi, faces=("x0", "x1", "y0", "y1", "z0", "z1")):
    """Triangles (T,3,3) of the chosen faces of an axis-aligned box ('z0' is the face z = lo[2])."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    c = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    quads = {"z0": (0, 1, 2, 3), "y0": (0, 1, 5, 4), "x1": (1, 2, 6, 5), "y1": (2, 3, 7, 6), "x0": (3, 0, 4, 7), "z1": (4, 5, 6, 7)}
    bad = set(faces) - set(quads)
    if bad:
        raise ValueError(f"box_triangles: unknown faces {sorted(bad)}; use {sorted(quads)}")
    tris = []
    for f in faces:
        q = quads[f]
        tris += [c[[q[0], q[1], q[2]]], c[[q[0], q[2], q[3]]]]
    return np.array(tris)


def add_spheres(centres, radius, material):
    from yade import O, utils
    if not radius > 0:
        raise ValueError(f"sphere radius must be > 0, got {radius}")
    return O.bodies.append([utils.sphere(tuple(c), radius, material=material) for c in np.asarray(centres)])


def dem_engines(coupling_engine=None, gravity=(0, 0, 0), range_factor=1.0, wall_range=0.0, extra=(), verlet_dist=-0.5,
                contact_model="full", first=()):
    """The DEM loop with our contact law. range_factor > 1 widens sphere-sphere detection so pairs
    within the particle-particle adhesive range interact before touching (1 + range_pp/d for
    equal spheres); wall_range grows only the facets' boxes, for the particle-wall range.
    verlet_dist: the collider's sweep distance (negative: that fraction of the smallest sphere
    radius; give a length when spheres are injected later, as YADE cannot derive it then).
    contact_model: "full" (Law2_ScGeom_AdhesivePhys_ConstantAdhesion) or "capture" (no springs:
    Law2_ScGeom_AdhesivePhys_Capture, and CaptureEngine, labelled 'capture', last before the
    integrator, after the fluid's forces).
    Order: `first` (engines that move bodies after the last integration, before the collider
    and the fluid's exchange see them: a sector's seams), contacts, wall adhesion (once per
    particle), coupling forces, extras, the relaxed drag (when the coupling engine has
    relaxDrag), capture, integration."""
    from yade import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Facet_RangeAabb,
                      Bo1_FluidDomainBbox_Aabb, InteractionLoop, Ig2_Sphere_Sphere_ScGeom,
                      Ig2_Facet_Sphere_RangeScGeom, Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys,
                      Law2_ScGeom_AdhesivePhys_ConstantAdhesion, Law2_ScGeom_AdhesivePhys_Capture, CaptureEngine,
                      NearestWallAdhesion, NewtonIntegrator, RelaxedDrag)
    from scaledem.study.scene_file import CONTACT_MODELS
    if contact_model not in CONTACT_MODELS:
        raise ValueError(f"dem_engines: contact_model must be one of {CONTACT_MODELS}, got {contact_model!r}")
    if range_factor < 1 or wall_range < 0:
        raise ValueError(f"dem_engines: range_factor must be >= 1 and wall_range >= 0, got {range_factor}, {wall_range}")
    engines = list(first) + [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=range_factor), Bo1_Facet_RangeAabb(range=wall_range),
                               Bo1_FluidDomainBbox_Aabb()], verletDist=verlet_dist, label="collider"),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=range_factor),
                         Ig2_Facet_Sphere_RangeScGeom(range=wall_range)],
                        [Ip2_AdhesiveFrictMat_AdhesiveFrictMat_AdhesivePhys()],
                        [Law2_ScGeom_AdhesivePhys_ConstantAdhesion() if contact_model == "full"
                         else Law2_ScGeom_AdhesivePhys_Capture()], label="interactions"),
        NearestWallAdhesion(label="wallAdhesion"),
    ]
    if coupling_engine is not None:
        engines.append(coupling_engine)  # after the contact forces, before integration
    engines += list(extra)
    if coupling_engine is not None and coupling_engine.relaxDrag:
        # after every other force, before the capture engine shares forces among agglomerate members
        engines.append(RelaxedDrag(coupling=coupling_engine, gravity=tuple(gravity), label="relaxedDrag"))
    if contact_model == "capture":
        engines.append(CaptureEngine(label="capture"))
    engines.append(NewtonIntegrator(damping=0.0, gravity=tuple(gravity), label="newton"))
    return engines


def run_steps(n, poll=1e-3):
    """O.run(n, True), without its wait's 40 ms sleeps (YADE's wait() polls the DEM thread every
    40 ms: a coupled run returns to Python at every output, and lost 20 ms on average each time,
    measured as the untimed share of bench/deposit_cost.py's intervals). A step that threw stops
    the DEM early: YADE has printed the engine's message (FATAL ... Exception occured) and this
    raises, naming the iteration."""
    import time
    from yade import O
    if int(n) <= 0:   # O.run(0) would run without end
        return
    target = O.iter + int(n)
    O.run(int(n))
    while O.running:
        time.sleep(poll)
    if O.iter != target:
        raise RuntimeError(f"the DEM stopped at iteration {O.iter} before {target}: an engine failed "
                           f"(its message is printed above as 'Exception occured')")


def write_json(path, data, indent=1):
    """Writes atomically, so an interrupted run never leaves a half-written result (indent=None:
    one line, for a bench that keeps its runs' time series)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=indent)
    os.replace(tmp, path)
