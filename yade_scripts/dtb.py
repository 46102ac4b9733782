"""Dynamic Tube Blocking study: crystals injected at the solid rate into the helical capillary
of a scene file, laminar coupled flow, deposits per wall region, pressure drop over time.

    bin/yade -n -x yade_scripts/dtb.py scene=yade_scripts/scenes/dtb_case_I.toml scale=default out=runs/dtb_I
    ... resume=1        continues from the last checkpoint (outputs written so far are kept)
    ... t_end=, soften=, injection=, morph=, morph_spinup=, fluid_dt=   override the scale's values (bench/acceleration_ladder.py)
    ... n_procs=2       the fluid on 2 ranks; seed=, safety= (see scaledem/study/study.py)
    ... timing=1        engines.csv: per output interval, each YADE engine's wall time and the study's own

Writes in <out>: series.csv, regions.csv, vtk/, case/, checkpoint.{json,npz}, run.json (the
study machinery, scaledem/study/study.py); the report: postproc/dtb_report.py <out>.
"""

from scaledem.geometry.coil import coil, dean_number
from scaledem.study.study import Study


def geometry(study):
    """The coil piece of the study's scene and scale, and run.json's entries of its own."""
    S, g = study.scene, study.scene["geometry"]["coil"]
    tube = coil(g, study.flow_rate, length=study.scale["length"])
    return tube, dict(dean_number=dean_number(S["fluid"]["rho"], S["fluid"]["mu"], tube.mean_velocity,
                                              g["inner_diameter"], g["coil_diameter"]))


if __name__ == "__main__":
    study = Study("dtb", default_scene="yade_scripts/scenes/dtb_case_I.toml")
    study.run(*study.build(geometry))
