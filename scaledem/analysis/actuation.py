"""Valve actuation risk (issue 16, item 6): could the deposit jam the sliding sleeve? The deposit
on the port walls within gap_band of the sliding gap (the cylinder r = sleeve_od/2 where the
sleeve's port edge slides past the housing's; the clearance itself is not meshed, so crystals that
would enter it are counted at its mouth) must be cut along that cylinder when the sleeve shifts.
Spread evenly over the band (bulk volume V = m / (rho_p (1 - porosity))), its mean thickness is
V / A_band and the cut area V / (2 gap_band) (the band's length around the ports times the
thickness), so the force to shear it is F = tau V / (2 gap_band), given as a range from the
scale's shear strength tau (it spans decades) against an actuator's force range: the stuck-risk
ratio F / F_actuator. Every number of [actuation] is an assumption and the report says so."""
import numpy as np


def shear_force(mass_kg, rho_p, porosity, band, tau):
    """Force [N] to cut a deposit of mass_kg spread over the band (tau [Pa] a number or array)."""
    volume = mass_kg / (rho_p * (1 - porosity))
    return np.asarray(tau, float) * volume / (2 * band)


def risk(mass_kg, S):
    """The force range and the stuck-risk ratio range for a deposit mass in the gap band."""
    A, rho = S["actuation"], S["crystals"]["rho"]
    phi = S["deposit"]["porosity"]   # the scene's deposit porosity (a required key of [deposit])
    F = shear_force(mass_kg, rho, phi, A["gap_band"], A["shear_strength"])
    lo_act, hi_act = A["actuator_force"]
    return dict(mass_kg=float(mass_kg), bulk_volume_m3=float(mass_kg / (rho * (1 - phi))), porosity=float(phi),
                force_N=[float(F[0]), float(F[1])], ratio=[float(F[0] / hi_act), float(F[1] / lo_act)])


def assess(S, valve, tris, deposit_kg, area, scale_to):
    """Gap-band deposit of the run (facet masses deposit_kg, whole-valve equivalents) and, scaled to
    masses of the whole deposit (scale_to: {label: kg}), with the run's distribution over the walls,
    and the worst case: all of that mass in the band."""
    A = S["actuation"]
    band = valve.sliding_gap_facets(tris, A["gap_band"])
    total = float(deposit_kg.sum())
    m_gap = float(deposit_kg[band].sum())
    share = m_gap / total if total > 0 else None
    out = dict(gap_radius_m=valve.g["sleeve_od"] / 2, gap_band_m=A["gap_band"], band_area_m2=float(area[band].sum()),
               band_facets=int(band.sum()), shear_strength_Pa=list(A["shear_strength"]),
               actuator_force_N=list(A["actuator_force"]), share_of_deposit_in_band=share,
               run=risk(m_gap, S), scaled={}, worst_case={})
    for label, m in scale_to.items():
        if m is None:
            continue
        out["worst_case"][label] = risk(m, S)
        if share is not None:
            out["scaled"][label] = risk(share * m, S)
    return out


def text(a):
    """The report's section."""
    def line(name, r):
        return (f"| {name} | {1e3 * r['mass_kg']:.3g} g | {1e6 * r['bulk_volume_m3']:.3g} cm3 | "
                f"{r['force_N'][0]:.3g}-{r['force_N'][1]:.3g} N | {r['ratio'][0]:.2g}-{r['ratio'][1]:.2g} |")
    rows = [line("this run, at its end", a["run"])]
    rows += [line(f"{k}, the run's distribution", r) for k, r in a["scaled"].items()]
    rows += [line(f"{k}, all in the band (worst case)", r) for k, r in a["worst_case"].items()]
    share = a["share_of_deposit_in_band"]
    verdict = max((r["ratio"][1] for r in [a["run"], *a["scaled"].values()]), default=0)
    return f"""## Actuation risk (could the deposit jam the sleeve?)

Assumed (scene [actuation], [geometry.valve] sleeve_od): the sliding gap crosses each port wall at
r = {1e3 * a['gap_radius_m']:.4g} mm; the deposit on the port walls within {1e3 * a['gap_band_m']:.3g} mm of it
({a['band_facets']} facets, {1e4 * a['band_area_m2']:.3g} cm2 in the sector) is cut along that cylinder when the
sleeve shifts (the clearance itself is not meshed: deposit that would enter it is counted at its mouth).
Force = shear strength x bulk volume / (2 x band); shear strength {a['shear_strength_Pa'][0]:.2g}-{a['shear_strength_Pa'][1]:.2g} Pa (scale's
strength spans decades), actuator {a['actuator_force_N'][0] / 1e3:.3g}-{a['actuator_force_N'][1] / 1e3:.3g} kN (a shifting tool's
or hydraulic actuator's force, assumed typical). Share of this run's deposit in the band:
{'no deposit yet' if share is None else f'{100 * share:.3g}%'}.

| deposit | mass in the band | bulk volume | force to shear it | force / actuator force |
|---|---|---|---|---|
{chr(10).join(rows)}

Stuck risk from the run's distribution: force / actuator force up to {verdict:.2g} (above 1: the
actuator may not shift the sleeve). The worst case puts the whole mass in the band; a ratio below 1
there means no jam whatever the distribution, under these assumptions.
"""
