"""A study's configuration from its command line and scene file: the runner's arguments, the scene
(validated by scaledem/study/scene_file.py) with section.key=value entries replaced, the run
scale with its overrides, and the checks that need more than one section. A refusal is a
StudyError naming the argument, or the scene file with its section and key."""
import os
import sys

from scaledem.coupling import yadefoam
from scaledem.study import scene_file
from scaledem.study import scene_tools as st


# command-line keys of every study runner (0 for an override: keep the scale's value)
ARGS = dict(scene="", scale="default", out="", resume=False, t_end=0.0, soften=0.0, injection=0.0, morph=0.0, fluid_dt=0.0, n_procs=1,
            seed=1, safety=0.0, morph_spinup=-1.0, beyond_limits=False, timing=False, parcel_weight=0.0, dry_run=0)
# dry_run=N: the scene built (limits, materials, walls, DEM step, injection, removal, capture engine)
# and N DEM steps without the fluid, checked (finite states, the ledger closed); writes dry_run.json
OVERRIDES = ("t_end", "soften", "injection", "morph", "fluid_dt", "parcel_weight")   # of the run scale; t_end is flow time


class StudyError(SystemExit):
    pass


class StudyConfig:
    """The configuration half of a Study (scaledem/study/study.py)."""

    def __init__(self, kind, default_scene, argv=None):
        self.kind = kind
        argv = sys.argv[1:] if argv is None else argv
        # section.key=value replaces a scene-file entry (validated like the file)
        dotted = {a.split("=", 1)[0]: a.split("=", 1)[1] for a in argv if "=" in a and "." in a.split("=", 1)[0]}
        P = st.parse_args(dict(ARGS, scene=default_scene), [a for a in argv if a.split("=", 1)[0] not in dotted])
        P["scene_overrides"] = dotted
        self.params = P
        try:
            self.scene = S = scene_file.load(P["scene"], dotted)
            R = dict(scene_file.scale(S, P["scale"]))
        except scene_file.SceneFileError as e:
            raise self._in_file(StudyError(f"{kind}: {e}")) from None
        if S["scene"] != kind:
            raise StudyError(f"{kind}: {P['scene']} is a '{S['scene']}' scene, not '{kind}'")
        for key in OVERRIDES:
            at_least_1 = key in ("soften", "morph", "parcel_weight")
            if P[key] < 0 or (at_least_1 and 0 < P[key] < 1):
                raise StudyError(f"{kind}: {key} = {P[key]} is invalid ({'>= 1' if at_least_1 else '> 0'}, "
                                 "or 0 for the scale's value)")
            if P[key] > 0:
                R[key] = P[key]
        if P["morph_spinup"] != ARGS["morph_spinup"]:   # -1: the scale's value
            if P["morph_spinup"] < 0:
                raise StudyError(f"{kind}: morph_spinup = {P['morph_spinup']} is invalid (>= 0 s of flow time)")
            R["morph_spinup"] = P["morph_spinup"]
        self.scale = R
        self.numerics = N = dict(S["numerics"])
        if P["safety"] != 0:
            if not 0 < P["safety"] <= 1:
                raise StudyError(f"{kind}: safety = {P['safety']} must be in (0, 1] (fraction of the critical DEM step)")
            N["safety"] = P["safety"]
        if P["n_procs"] < 1:
            raise StudyError(f"{kind}: n_procs = {P['n_procs']} must be >= 1 (fluid ranks)")
        self.name = os.path.splitext(os.path.basename(P["scene"]))[0]
        self.out_dir = os.path.abspath(P["out"] or os.path.join("runs", f"{self.name}_{P['scale']}"))
        self.case = os.path.join(self.out_dir, "case")
        self.flow_rate = scene_file.flow_rate(S)
        self.gravity = scene_file.gravity(S)
        self.fluid_dt = R["fluid_dt"]
        self.fluid_state = yadefoam.flow_state(S["flow"]["model"]) + ("alphaf",)   # what a restart needs
        self.contact_model = scene_file.contact_model(S)
        self.layer = S["deposit"]["model"] == "wallLayer"
        if R["morph"] > 1 and self.contact_model != "capture" and not self.layer:
            raise StudyError(f"{kind}: morph = {R['morph']:g} needs [contact] model = \"capture\" or [deposit] model = "
                             "\"wallLayer\" (the factor's copies land where a capture puts a crystal, or join the wall "
                             "layer where a full-law crystal comes to rest; as particles the full law has neither)")
        if self.contact_model == "full" and self.layer and not R["freeze"]:
            raise StudyError(f"{kind}: [deposit] model = \"wallLayer\" with the full law needs [scales.{P['scale']}] "
                             "freeze = 1 (a crystal joins the layer when the tracker freezes it at rest)")

    def build(self, geometry):
        """geometry(study) -> (geo, info): the scene runner's geometry; one its generator refuses (a
        mesh beyond geometry.interface.MAX_CELLS, a dimension out of range) is a StudyError naming
        the scene file and the sections its values come from."""
        try:
            return geometry(self)
        except StudyError as e:   # the runner's own refusal (a laminar valve above transition)
            raise self._in_file(e) from None
        except ValueError as e:
            raise StudyError(f"{self.kind}: {self.params['scene']}: [geometry.{scene_file.geometry_kind(self.scene)}] "
                             f"at [scales.{self.params['scale']}]: {e}") from None

    def _in_file(self, e):
        """StudyError e naming the scene file (its message names the section and key)."""
        return e if self.params["scene"] in str(e.code) else StudyError(f"{e.code} (scene file {self.params['scene']})")
