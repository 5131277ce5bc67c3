"""The import graph of the pyedmd modules has no cycle, deferred imports included; nor has
the call graph between libedmd's C modules (scripts/call_cycles.py).

Every module of the package is parsed (not imported) and every import statement in it counts,
at module level or inside a function: ``from . import x``, ``from .x import y``, ``import
pyedmd.x``, ``from pyedmd import x``, and ``pyedmd.x`` reached as an attribute after ``import
pyedmd`` (the package imports its heavier submodules on first attribute access). A deferred
import only postpones a cycle: the modules still cannot be understood or moved apart one
without the other.
"""

import ast
import importlib.util
import os
import subprocess
import sys

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "pyedmd")
PACKAGE = "pyedmd"


def _modules():
    """{dotted name: path} of every module of the package (a package is its __init__.py)."""
    out = {}
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if not d.startswith((".", "__pycache__"))]
        rel = os.path.relpath(folder, ROOT)
        parts = [PACKAGE] + ([] if rel == "." else rel.split(os.sep))
        for f in files:
            if not f.endswith(".py"):
                continue
            name = parts if f == "__init__.py" else parts + [f[:-3]]
            out[".".join(name)] = os.path.join(folder, f)
    return out


MODULES = _modules()


def _is_package(name):
    return MODULES[name].endswith("__init__.py")


def _known(name):
    """The module ``name`` imports: itself when it is one of ours, else the longest of our
    modules it lies in (``pyedmd.io.FrameLimit`` -> ``pyedmd.io``), None outside."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _resolve(module, level, target):
    """The absolute name of ``from <level dots><target>`` in ``module``."""
    if level == 0:
        return target
    base = module.split(".") if _is_package(module) else module.split(".")[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def _attribute_chain(node):
    """``a.b.c`` of an attribute access as ['a', 'b', 'c'] (None for anything else)."""
    names = []
    while isinstance(node, ast.Attribute):
        names.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    return [node.id] + names[::-1]


def imports(module, source=None):
    """The set of our modules that ``module`` imports anywhere in its source (default: its
    file's)."""
    if source is None:
        with open(MODULES[module], encoding="utf-8") as f:
            source = f.read()
    tree = ast.parse(source, MODULES[module])
    found, aliases = set(), {}  # aliases: a local name bound to a package of ours
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                hit = _known(a.name)
                if hit:
                    found.add(hit)
                    # `import pyedmd.x` binds pyedmd; `import pyedmd.x as y` binds the module
                    aliases[a.asname or a.name.partition(".")[0]] = a.name if a.asname else \
                        a.name.partition(".")[0]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node.level, node.module or "")
            for a in node.names:
                # `from pkg import x` is the submodule pkg.x when there is one
                sub = f"{base}.{a.name}"
                hit = sub if sub in MODULES else _known(base)
                if hit:
                    found.add(hit)
                    if sub in MODULES and _is_package(sub):
                        aliases[a.asname or a.name] = sub
    for node in ast.walk(tree):
        chain = _attribute_chain(node) if isinstance(node, ast.Attribute) else None
        if chain and chain[0] in aliases:
            hit = _known(".".join([aliases[chain[0]]] + chain[1:]))
            if hit:
                found.add(hit)
    found.discard(module)
    return found


def graph():
    return {m: imports(m) for m in MODULES}


def _load_call_cycles():
    """scripts/call_cycles.py as a module: its cycle finder serves both graphs."""
    path = os.path.join(ROOT, os.pardir, "scripts", "call_cycles.py")
    spec = importlib.util.spec_from_file_location("call_cycles", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


cycles = _load_call_cycles().cycles


@pytest.mark.parametrize("source, expected", [
    ("from ..io import Output", {"pyedmd.io"}),
    ("from ._maxwell import maxwell", {"pyedmd.experiments._maxwell"}),
    ("def f():\n    from .. import scan, theory\n", {"pyedmd.scan", "pyedmd.theory"}),
    ("def f():\n    from . import _crater\n", {"pyedmd.experiments._crater"}),
    ("def f():\n    import pyedmd.thermo\n", {"pyedmd.thermo"}),
    ("def f():\n    from pyedmd import scan\n", {"pyedmd.scan"}),
    ("def f():\n    import pyedmd\n    return pyedmd.scan.grid, pyedmd.Gas\n",
     {"pyedmd", "pyedmd.scan"}),
    ("def f():\n    import pyedmd as p\n    return p.experiments.maxwell\n",
     {"pyedmd", "pyedmd.experiments"}),
    ("import numpy\nfrom os import path\n", set()),
])
def test_every_kind_of_import_is_an_edge(source, expected):
    # as if it were a module of the experiments package (relative imports resolve from there)
    assert imports("pyedmd.experiments._common", source) == expected


def test_a_package_imports_its_submodules():
    assert "pyedmd.experiments._maxwell" in graph()["pyedmd.experiments"]


def test_cycle_finder_finds_a_planted_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(g) == [["a", "b", "c"]]


def test_no_import_cycle():
    found = cycles(graph())
    assert found == [], f"import cycles among pyedmd modules: {found}"


def test_no_call_cycle_between_the_c_modules():
    """scripts/call_cycles.py: GCC's call graph of every libedmd source, header inlines
    included, folded onto modules (a file's stem); it exits 1 and names the calls of a cycle."""
    script = os.path.join(ROOT, os.pardir, "scripts", "call_cycles.py")
    done = subprocess.run([sys.executable, script], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "no call cycle" in done.stdout
