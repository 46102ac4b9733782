"""Where crystals land: the capture positions of a run's checkpoint (where each adhered
crystal was first seen adhered) in the tube's frame: along the centreline (arc length) and
around the section (angle from the inner side, the side towards a helix's axis). Works for any
geometry with Tube.section_coordinates."""
import os

import numpy as np


def edges_along(length, first):
    """Bin edges 0, first, 2 first, 5 first, 10 first, ... up to length: deposits crowd at the
    inlet, so bins widen downstream."""
    e, k = [0.0], 0
    while True:
        x = first * (1, 2, 5)[k % 3] * 10 ** (k // 3)
        if x >= length:
            break
        e.append(x)
        k += 1
    return np.array(e + [length])


def landing(tube, folder, rho, first_bin):
    """Capture mass per arc-length bin, inner/outer half of the section, and per 30-degree
    sector; None if the run folder has no checkpoint with capture positions."""
    path = os.path.join(folder, "checkpoint.npz")
    if not os.path.exists(path):
        return None
    arr = np.load(path)
    if "capture_pos" not in arr.files or len(arr["capture_index"]) == 0:
        return None
    m = rho * 4 / 3 * np.pi * arr["radius"][arr["capture_index"]] ** 3
    s, x1, x2, _ = tube.section_coordinates(arr["capture_pos"])
    ang = np.degrees(np.arctan2(x2, x1)) % 360   # 0: inner side (n1), 180: outer
    e = edges_along(tube.centreline.length, first_bin)
    inner = x1 > 0
    per_bin = [dict(s0_m=float(a), s1_m=float(b), inner_kg=float(m[(s >= a) & (s < b) & inner].sum()),
                    outer_kg=float(m[(s >= a) & (s < b) & ~inner].sum())) for a, b in zip(e[:-1], e[1:])]
    sectors = np.histogram(ang, bins=np.arange(0, 361, 30), weights=m)[0]
    order = np.argsort(s)
    cum = np.cumsum(m[order]) / m.sum()
    return dict(n=int(len(m)), mass_kg=float(m.sum()), outer_fraction=float(m[~inner].sum() / m.sum()),
                s_median_m=float(s[order][np.searchsorted(cum, 0.5)]), s_p90_m=float(s[order][np.searchsorted(cum, 0.9)]),
                bins=per_bin, sector_deg=list(range(0, 360, 30)), sector_kg=[float(x) for x in sectors])


def plot(land, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    b = land["bins"]
    x = np.arange(len(b))
    ax[0].bar(x - 0.2, [1e9 * r["inner_kg"] for r in b], 0.4, label="inner half (towards the coil axis)")
    ax[0].bar(x + 0.2, [1e9 * r["outer_kg"] for r in b], 0.4, label="outer half")
    ax[0].set(xticks=x, xticklabels=[f"{1e3 * r['s0_m']:.2g}-{1e3 * r['s1_m']:.2g}" for r in b],
              xlabel="arc length from the inlet [mm]", ylabel="captured mass [ug]", title=title)
    ax[0].tick_params(axis="x", labelrotation=45, labelsize=7)
    ax[0].legend(fontsize=8)
    ax[1].bar(np.array(land["sector_deg"]) + 15, 1e9 * np.array(land["sector_kg"]), 28)
    ax[1].set(xlabel="angle around the section from the inner side [deg] (180 = outer)", ylabel="captured mass [ug]",
              xticks=range(0, 361, 60), title=f"outer half: {100 * land['outer_fraction']:.0f}% of the mass")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
