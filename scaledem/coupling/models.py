"""The run-time selectable models of our solver that a scene names (coupling/scalePimpleFoam/):
the one list of each, which the scene schema validates against and the case writer fills in."""

# the flow model (constant/momentumTransport): laminar or realizable k-epsilon
FLOW_MODELS = ("laminar", "realizableKE")
# the turbulent fluctuation crystals see in a RAS flow (coupling/scalePimpleFoam/dispersion/dispersionModel.H)
DISPERSION_MODELS = ("none", "LangevinRAS")
# the walk's drift (dispersionModel.H): wellMixed meets Thomson's well-mixed condition where k and
# nu_t vary; none is the uncorrected walk (collects crystals where they are small: at walls)
DISPERSION_DRIFTS = ("wellMixed", "none")
