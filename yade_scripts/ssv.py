"""Sliding-sleeve valve mock-up study (seed table 2, geometry SPEC.md 3b): crystals enter the
annulus near the trim, the coupled flow carries them through the ports into the bore and up the
duct; adhered mass per wall region (trim, ledge, sump, annulus, bore, duct), pressure drop over
time. A 45 deg sector with rotational periodic seams (fluid: cyclic patches; DEM: SectorSeams).

    bin/yade -n -x yade_scripts/ssv.py scene=yade_scripts/scenes/ssv.toml scale=default out=runs/ssv
    ... resume=1, t_end=, parcel_weight=, fluid_dt=, n_procs=, seed=   (scaledem/study/study.py)

Writes in <out> what every study writes (series.csv, regions.csv, vtk/, case/, checkpoint, run.json
with the valve's Reynolds numbers and time scales); the report: postproc/ssv_report.py <out>.
"""

from scaledem.geometry.valve import Valve, coarsened
from scaledem.study.study import Study, StudyError

# pipe-flow transition: above it a laminar model of the passage is wrong
RE_LAMINAR_MAX = 2300.0


def geometry(study):
    """The valve (sector, mesh factor) of the study's scene and scale, and run.json's entries of its
    own (Reynolds numbers, transits); a laminar model above pipe-flow transition is refused."""
    S, f = study.scene, study.scale["mesh_factor"]
    g = coarsened(S["geometry"]["valve"], f)
    valve = Valve(g, flow_rate=study.flow_rate)
    numbers = valve.passage_numbers(S["fluid"]["rho"], S["fluid"]["mu"], S["gravity"][2])
    Re_max = max(numbers["reynolds"].values())
    if S["flow"]["model"] == "laminar" and Re_max > RE_LAMINAR_MAX:
        raise StudyError(f"ssv: [flow] model = \"laminar\" at a passage Reynolds number of {Re_max:.0f} (> {RE_LAMINAR_MAX:g}: "
                         f"{', '.join(f'{k} {v:.0f}' for k, v in numbers['reynolds'].items())}); use model = \"realizableKE\"")
    print("ssv: Reynolds numbers " + ", ".join(f"{k} {v:.0f}" for k, v in numbers["reynolds"].items())
          + f" ([flow] model = {S['flow']['model']}); residence {numbers['residence_s']:.1f} s")
    return valve, dict(valve=numbers, mesh_factor=f, sector_deg=g["sector"])


if __name__ == "__main__":
    study = Study("ssv", default_scene="yade_scripts/scenes/ssv.toml")
    study.run(*study.build(geometry))
