"""Sliding-sleeve valve mock-up study (seed table 2, geometry SPEC.md 3b): crystals enter the
annulus near the trim, the coupled flow carries them through the ports into the bore and up the
duct; adhered mass per wall region (trim, ledge, sump, annulus, bore, duct), pressure drop over
time. A 45 deg sector with rotational periodic seams (fluid: cyclic patches; DEM: SectorSeams).

    bin/yade -n -x yade_scripts/ssv.py scene=yade_scripts/scenes/ssv.toml scale=default out=runs/ssv
    ... resume=1, t_end=, parcel_weight=, fluid_dt=, n_procs=, seed=   (yade_scripts/study.py)

Writes in <out> what every study writes (series.csv, regions.csv, vtk/, case/, checkpoint, run.json
with the valve's Reynolds numbers and time scales); the report: postproc/ssv_report.py <out>.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from geometry.valve import Valve, coarsened  # noqa: E402
from yade_scripts.study import Study, StudyError  # noqa: E402

# pipe-flow transition: above it a laminar model of the passage is wrong
RE_LAMINAR_MAX = 2300.0


def valve_numbers(S, geo, Q):
    """Reynolds numbers of the passages and the crystals' time scales at flow rate Q [m3/s] of
    the whole valve (SPEC.md 3b's derived numbers)."""
    g, r = geo.g, geo.r
    rho, mu = S["fluid"]["rho"], S["fluid"]["mu"]
    n_ports = int(g["ports_per_row"]) * len(g["row_z"])
    u = dict(annulus=Q / (math.pi * (r["casing"] ** 2 - r["housing"] ** 2)), ports=Q / (n_ports * math.pi * r["port"] ** 2),
             bore=Q / (math.pi * r["bore"] ** 2), duct=Q / (math.pi * r["duct"] ** 2))
    D = dict(annulus=2 * (r["casing"] - r["housing"]), ports=2 * r["port"], bore=2 * r["bore"], duct=2 * r["duct"])
    Re = {k: rho * u[k] * D[k] / mu for k in u}
    z_port = min(g["row_z"]) - r["port"]
    whole = geo.volume * 360.0 / g["sector"]
    # plug-flow estimates at the passages' mean velocities, leg by leg
    to_ports = (z_port - g["injection_z"][1]) / u["annulus"]
    to_ledge = to_ports + (g["ledge_z"] - z_port) / u["bore"]
    return dict(
        reynolds=Re, mean_velocity_m_s=u, hydraulic_diameter_m=D,
        transit_to_ports_s=to_ports, transit_to_ledge_s=to_ledge,
        transit_to_outlet_s=to_ledge + (g["duct_top"] - g["ledge_z"]) / u["duct"],
        residence_s=whole / Q, valve_volume_m3=whole,
        hydrostatic_head_Pa=rho * abs(S["gravity"][2]) * g["duct_top"],
        geometry="assumed (SPEC.md 3b): the seed gives only the 16 x 32 mm ports")


study = Study("ssv", default_scene="yade_scripts/scenes/ssv.toml")
S, f = study.scene, study.scale["mesh_factor"]
g = coarsened(S["geometry"]["valve"], f)
valve = Valve(g, flow_rate=study.flow_rate)
numbers = valve_numbers(S, valve, study.flow_rate)
Re_max = max(numbers["reynolds"].values())
if S["flow"]["model"] == "laminar" and Re_max > RE_LAMINAR_MAX:
    raise StudyError(f"ssv: [flow] model = \"laminar\" at a passage Reynolds number of {Re_max:.0f} (> {RE_LAMINAR_MAX:g}: "
                     f"{', '.join(f'{k} {v:.0f}' for k, v in numbers['reynolds'].items())}); use model = \"realizableKE\"")
print("ssv: Reynolds numbers " + ", ".join(f"{k} {v:.0f}" for k, v in numbers["reynolds"].items())
      + f" ([flow] model = {S['flow']['model']}); residence {numbers['residence_s']:.1f} s")
study.run(valve, info=dict(valve=numbers, mesh_factor=f, sector_deg=g["sector"]))
