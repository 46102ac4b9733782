"""scaledem: CFD-DEM prediction of inorganic scale in downhole valves (YADE + OpenFOAM).

The package's folders are its layers, lowest first; a module imports only from its own layer
or those below it (tests/test_architecture.py enforces it):

    foamio     OpenFOAM and mesh I/O: polyMesh files, field and table readers, case folders
    geometry   the studies' conduits (tube, coil, pipe, box, valve) and triangle geometry
    coupling   the fluid side: case writing, the solver process, the deposit file
    study      the study machinery: scene schema, DEM set-up, the run loop, checkpoints, outputs
    analysis   fits, calibration arithmetic and the studies' reports

Below every layer, at the root: physics.py (the formulas and constants used in more than one
place, each once) and schema.py (the scene files' value types). Runners (yade_scripts/,
postproc/), bench/ and tests/ sit above the package.
"""
import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAYERS = ("foamio", "geometry", "coupling", "study", "analysis")
