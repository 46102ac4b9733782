"""Mass budget of a deposition study (any tube-like scene): what was injected against the tube,
what was captured, the deposit as a wall layer per region, the deposit that a measured pressure
rise implies if the deposit narrows the tube, and the transit time. Reads run.json and the
series/regions rows of a run folder; no scene-specific code.

Deposit as a layer: volume = mass / (rho_crystal * PACKING), mean thickness = volume / region
area. Narrowing: laminar dp ~ R^-4, so a rise dp/dp_clean = r means a uniform layer
h = R (1 - r^-1/4) (R = 2 V / A_wall of the simulated tube)."""
import math

# solid fraction of a deposit: random close packing of equal spheres (Scott & Kilgour 1969),
# an assumption of the budget, not a result
PACKING = 0.64


def narrowing_layer(R, ratio):
    """Uniform layer thickness that raises the laminar dp of a tube of radius R by dp/dp_clean = ratio."""
    if ratio < 1:
        raise ValueError(f"dp ratio must be >= 1, got {ratio}")
    return R * (1 - ratio ** -0.25)


def budget(run, series, regions, rise=None):
    """rise: (dp/dp_clean, time [s]) a reference reached over the full length (e.g. the seed's
    curve), for the deposit it implies; None to skip."""
    S, R_sc = run["scene_data"], run["scale"]
    rho_c = S["crystals"]["rho"]
    V, areas = run["tube_volume_m3"], run["region_area_m2"]
    A_wall = sum(areas.values())
    R = 2 * V / A_wall
    L, U = run["simulated_length_m"], run["mean_velocity"]
    L_full = L / run["simulated_length_fraction"]
    injected, adhered = float(series["injected_mass_kg"][-1]), float(series["adhered_mass_kg"][-1])
    t_end = float(series["t"][-1])
    layer = {}
    for name, area in areas.items():
        m = float(regions[name][-1]) if name in regions else 0.0
        vol = m / (rho_c * PACKING)
        layer[name] = dict(mass_kg=m, area_m2=area, volume_m3=vol, mean_thickness_m=vol / area if area > 0 else 0.0)
    solid_volume = injected / rho_c
    res = dict(
        packing_assumed=PACKING, tube_radius_m=R, tube_volume_m3=V, wall_area_m2=A_wall,
        injected_mass_kg=injected, injected_solid_volume_over_tube_volume=solid_volume / V,
        # the volume fraction of the passing suspension: solids over the fluid volume that flowed in
        injected_solid_volume_fraction=solid_volume / (U * math.pi * R ** 2 * t_end) if t_end > 0 else 0.0,
        captured_fraction=adhered / injected if injected > 0 else 0.0,
        deposit_volume_m3=adhered / (rho_c * PACKING),
        mean_thickness_m=adhered / (rho_c * PACKING) / A_wall, regions=layer,
        transit_time_simulated_s=L / U, transit_time_full_s=L_full / U, simulated_over_transit=t_end / (L / U),
        dp_ratio=float(series["dp_Pa"][-1] / series["dp_Pa"][0]))
    # the part of the rise that narrowing explains: the dp ratio of the deposit as a uniform layer
    h_mean = res["mean_thickness_m"]
    res["narrowing_dp_ratio"] = (R / (R - h_mean)) ** 4 if h_mean < R else math.inf
    res["layer_for_this_rise_m"] = narrowing_layer(R, max(1.0, res["dp_ratio"]))
    if rise is not None:
        ratio, T = rise
        h = narrowing_layer(R, ratio)
        m_full = rho_c * PACKING * math.pi * (R ** 2 - (R - h) ** 2) * L_full
        real_rate = run["mass_rate_kg_s"] / R_sc["injection"]   # the experiment's crystal supply, kg/s
        res["implied_by_reference"] = dict(
            dp_ratio=ratio, time_s=T, layer_m=h, layer_over_d=h / S["crystals"]["d"], deposit_mass_kg=m_full,
            injected_mass_kg=real_rate * T, captured_fraction=m_full / (real_rate * T) if real_rate > 0 else None)
    return res
