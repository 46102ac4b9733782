"""The set-up the deposit benches share (deposit_cost, flow_hold, resume_match): DTB case I at the
default scale with the capture model, mu_r 0.2 (at 0.1 the capture model leaves its validity once
the deposit grows past the entrance) and the crystal rate unscaled."""
import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(REPO, "yade_scripts", "scenes", "dtb_case_I.toml")


def lengths():
    """(simulated piece, whole coil) lengths [m] of the set-up, from the scene file."""
    import sys
    sys.path.insert(0, REPO)
    from scaledem.study import scene_file
    S = scene_file.load(SCENE)
    return scene_file.scale(S, "default")["length"], S["geometry"]["coil"]["length"]


def dtb_capture_cmd(out, seed, t_end, *extra):
    """bin/yade command of one run of the set-up into out; extra: more key=value arguments."""
    return [os.path.join(REPO, "bin", "yade"), "-n", "-x", os.path.join(REPO, "yade_scripts", "dtb.py"), f"scene={SCENE}",
            "scale=default", f"out={out}", f"seed={seed}", f"t_end={t_end}", "injection=1", "contact.mu_r=0.2",
            "contact.model=capture", *extra]
