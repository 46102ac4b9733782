"""The package's layers (scaledem/__init__.py): a module imports only from its own layer or those
below it, the module graph has no circle, and library code never edits sys.path. The graph is
read from the sources (every import, at module level or inside a function), so it also covers
modules that only run inside YADE."""
import ast
import os

import pytest

from conftest import REPO

PKG = os.path.join(REPO, "scaledem")
LAYERS = ("foamio", "geometry", "coupling", "study", "analysis")


def modules(root=PKG):
    """{dotted name: path} of every module of the package."""
    out = {}
    for d, _, files in os.walk(root):
        for f in files:
            if f.endswith(".py"):
                rel = os.path.relpath(os.path.join(d, f), os.path.dirname(root))[:-3].replace(os.sep, ".")
                out[rel[:-len(".__init__")] if rel.endswith(".__init__") else rel] = os.path.join(d, f)
    return out


def imports_of(path, name, known):
    """The package modules that the module at path imports (`from scaledem.x import y` counts as
    scaledem.x.y where that is a module, else scaledem.x)."""
    tree = ast.parse(open(path).read(), path)
    package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "scaledem"}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            if base.split(".")[0] != "scaledem":
                continue
            for a in node.names:
                out.add(f"{base}.{a.name}" if f"{base}.{a.name}" in known else base)
    return out


def layer(name):
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else -1   # scaledem itself: below all


def graph(root=PKG):
    mods = modules(root)
    return {m: imports_of(p, m, mods) - {m} for m, p in mods.items()}


def violations(g):
    """(upward imports, a circle or None) of an import graph."""
    upward = sorted((a, b) for a, deps in g.items() for b in deps if layer(b) > layer(a))
    state, stack = {}, []

    def visit(m):   # depth-first; a grey node met again closes a circle
        state[m] = "grey"
        stack.append(m)
        for d in sorted(g.get(m, ())):
            if state.get(d) == "grey":
                return stack[stack.index(d):] + [d]
            if d not in state:
                c = visit(d)
                if c:
                    return c
        state[m] = "black"
        stack.pop()
        return None

    for m in sorted(g):
        if m not in state:
            c = visit(m)
            if c:
                return upward, c
    return upward, None


def test_every_module_is_in_a_layer():
    """A module sits in a layer's folder, or at the package's root below every layer (physics.py,
    schema.py: the formulas and value types all layers share), importing nothing of the package."""
    g = graph()
    stray = [m for m in g if m != "scaledem" and layer(m) < 0 and (m.count(".") != 1 or g[m] - {"scaledem"})]
    assert not stray, f"modules outside the layers {LAYERS} (or root modules that import the package): {stray}"


def test_no_upward_import_and_no_circle():
    """The package's import graph: no module imports a higher layer, and no circle of imports."""
    upward, circle = violations(graph())
    assert not upward, "upward imports (a layer may use only itself and those below):\n" + "\n".join(
        f"  {a} -> {b}" for a, b in upward)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_the_check_catches_an_upward_import_and_a_circle(tmp_path):
    """The rule itself, on a package made here: geometry importing analysis is upward; two study
    modules importing each other are a circle (each inside a function, as the old code hid them)."""
    root = tmp_path / "scaledem"
    for d in LAYERS:
        (root / d).mkdir(parents=True)
        (root / d / "__init__.py").write_text("")
    (root / "__init__.py").write_text("")
    (root / "analysis" / "fit.py").write_text("import math\n")
    (root / "geometry" / "tube.py").write_text("def f():\n    from scaledem.analysis.fit import math\n")
    (root / "study" / "a.py").write_text("from scaledem.study import b\n")
    (root / "study" / "b.py").write_text("def g():\n    from . import a\n")
    upward, circle = violations(graph(str(root)))
    assert upward == [("scaledem.geometry.tube", "scaledem.analysis.fit")]
    assert circle and set(circle) == {"scaledem.study.a", "scaledem.study.b"}


@pytest.mark.parametrize("name", sorted(modules()))
def test_library_code_leaves_sys_path_alone(name):
    """bin/yade, pytest.ini and the Makefile put the repository on the path; a module that edits
    sys.path hides an import that only works from one place."""
    tree = ast.parse(open(modules()[name]).read())
    edits = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "path"
             and isinstance(n.value, ast.Name) and n.value.id == "sys"]
    assert not edits, f"{name} touches sys.path at lines {edits}"


MAX_LINES = 400


def test_no_module_of_the_package_is_long():
    """A module over MAX_LINES mixes concerns a reader should find apart (the old study.py had 1050)."""
    long = {m: n for m, p in modules().items() if (n := sum(1 for _ in open(p))) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"
