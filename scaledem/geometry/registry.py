"""The study geometries by scene kind, as OpenFOAM's run-time selection tables: each geometry module
registers its [geometry.<kind>] keys (scaledem/schema.py types) and its check of the relations
between them; the scene schema reads them here and imports no geometry module itself. The
modules of this package are imported on the first lookup, so a new geometry is one new module."""
import importlib
import pkgutil
from typing import Callable, NamedTuple


class Kind(NamedTuple):
    schema: dict                 # key -> (check, description, type)
    check: Callable[[dict], None]   # raises ValueError naming [geometry.<kind>] and the key
    module: str


_KINDS = {}
_found = {"modules": False}


def register(kind, schema, check=None, module=None):
    """Called by a geometry module at import (module: its __name__): its scene section's keys and
    their relations' check."""
    if kind in _KINDS and _KINDS[kind].module != module:
        raise ValueError(f"geometry kind {kind!r} is registered twice ({_KINDS[kind].module}, {module})")
    _KINDS[kind] = Kind(dict(schema), check or (lambda g: None), module)


def kinds():
    """{kind: Kind} of every geometry module of the package."""
    if not _found["modules"]:
        import scaledem.geometry as pkg
        for m in pkgutil.iter_modules(pkg.__path__):
            importlib.import_module(f"{pkg.__name__}.{m.name}")
        _found["modules"] = True
    return _KINDS
