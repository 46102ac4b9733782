"""What a growing deposit costs (issue 13, item 1): the DTB case I validation set-up of
bench/deposit_setup.py (the deposit benches' set-up: capture model, mu_r 0.2, crystal rate unscaled) over t_end, with the
deposit felt as particles (every deposit crystal a YADE body and a coupled particle) and as the
wall layer (deposit crystals out of the coupling), its surface as static bodies (wallLayer: buried
crystals out of YADE) or held by CaptureEngine (held: every deposit crystal out of YADE). Wall time per
simulated millisecond over the windows 5-15%, 45-55% and 85-95% of the run (from series.csv's
wall clock), and their ratio to the first. Writes bench/deposit_cost.json.
    /usr/bin/python3 bench/deposit_cost.py [t_end=0.03] [seeds=1] [models=particles,wallLayer,held] [out=bench/deposit_cost.json]
(models: the runs to make; those already in the JSON are kept. `comparison`: held against wallLayer,
the same deposit physics, seed means and spreads.)
(The crystals in flight take about 6 ms to fill the 5 mm piece: a shorter run measures that, not the deposit.)"""
import os
import sys
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
from bench.deposit_setup import dtb_capture_cmd  # noqa: E402
from bench.harness import Record, run_checked  # noqa: E402
from scaledem.foamio.foam_fields import read_csv, region_names  # noqa: E402
from scaledem.study.scene_tools import parse_args  # noqa: E402

P = parse_args(dict(t_end=0.03, seeds="1", models="particles,wallLayer,held", out="bench/deposit_cost.json"), sys.argv[1:])
MODELS = {"particles": ["deposit.model=particles"], "wallLayer": ["deposit.model=wallLayer", "deposit.surface=bodies"],
          "held": ["deposit.model=wallLayer", "deposit.surface=held"]}
WINDOWS = ((0.05, 0.15), (0.45, 0.55), (0.85, 0.95))
work = tempfile.mkdtemp(prefix="deposit_cost_")
rec = Record(P["out"], "bench/deposit_cost.py", P)
runs = rec.runs


def run(model, seed):
    out = os.path.join(work, f"{model}_{seed}")
    cmd = dtb_capture_cmd(out, seed, P["t_end"], *MODELS[model], "timing=1")
    stopped = run_checked(cmd)   # a capture run that left its validity: measure what it reached
    s, g = read_csv(os.path.join(out, "series.csv")), read_csv(os.path.join(out, "regions.csv"))
    t, w = s["t"], s["wall_s"]
    per_ms = []
    for a, b in WINDOWS:
        k = (t >= a * t[-1]) & (t <= b * t[-1])
        per_ms.append(float(np.polyfit(t[k] * 1e3, w[k], 1)[0]))
    # where the time goes, per fluid step (coupling.csv): YADE's turn (DEM steps and the study's
    # Python between them), the fluid solve, the exchange
    c = read_csv(os.path.join(out, "case", "postProcessing", "coupling.csv"))
    split = {}
    for key in ("t_wait_s", "t_fluid_s", "t_exchange_s"):
        split[key[:-2] + "_ms_per_step"] = [float(1e3 * np.mean(c[key][(c["time"] >= a * t[-1]) & (c["time"] <= b * t[-1])]))
                                            for a, b in WINDOWS]
    # where YADE's turn goes, per simulated ms (engines.csv: each engine, and the study's outputs)
    e = read_csv(os.path.join(out, "engines.csv"))
    per_engine = {}
    for key in e:
        if key.endswith("_s") and key != "wall_s":
            per_engine[key[:-2]] = [float(np.sum(e[key][(e["t"] > a * t[-1]) & (e["t"] <= b * t[-1])]) / (1e3 * (b - a) * t[-1]))
                                    for a, b in WINDOWS]
    return dict(wall_s_per_ms=per_ms, ratio_to_first=[x / per_ms[0] for x in per_ms],
                per_fluid_step=split, engine_s_per_ms={k: v for k, v in per_engine.items() if max(v) >= 0.01},
                n_bodies=[float(np.interp(0.5 * (a + b) * t[-1], t, s["n_bodies"])) for a, b in WINDOWS],
                adhered_count_end=float(s["adhered_count"][-1]), archived_mass_end_kg=float(s["archived_mass_kg"][-1]),
                adhered_mass_end_kg=float(s["adhered_mass_kg"][-1]), dp_end_Pa=float(s["dp_Pa"][-1]),
                dp_start_Pa=float(s["dp_Pa"][0]), wall_s=float(w[-1]), t_reached=float(t[-1]), stopped=stopped,
                injection_deferred_end=float(s["injection_deferred"][-1]),
                regions_end_kg={n: float(g[n][-1]) for n in region_names(g)})


seeds = [int(x) for x in str(P["seeds"]).split(",")]
for seed in seeds:
    for model in str(P["models"]).split(","):
        if model not in MODELS:
            raise SystemExit(f"deposit_cost: unknown model {model!r}; known: {sorted(MODELS)}")
        key = f"{model} {seed}"
        if key not in runs:
            runs[key] = run(model, seed)
            print(key, runs[key], flush=True)
            rec.save()


def seed_stats(model, value):
    x = np.array([value(runs[f"{model} {s}"]) for s in seeds if f"{model} {s}" in runs])
    return dict(mean=float(x.mean()), sd=float(x.std(ddof=1)) if len(x) > 1 else None, n=len(x))


# held against the surface as bodies: the same deposit physics (seed means, spreads), and the cost
quantities = {"adhered_mass_end_kg": lambda r: r["adhered_mass_end_kg"], "dp_end_Pa": lambda r: r["dp_end_Pa"],
              "largest_region_kg": lambda r: max(r["regions_end_kg"].values()),
              "wall_s": lambda r: r["wall_s"], "ratio_90_to_10": lambda r: r["ratio_to_first"][-1]}
if all(f"{m} {s}" in runs for m in ("wallLayer", "held") for s in seeds):
    rec.data["comparison"] = {q: {m: seed_stats(m, f) for m in ("wallLayer", "held")} for q, f in quantities.items()}
    rec.save()
