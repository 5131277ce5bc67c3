"""List the imports among a package's modules, deferred (function-level) ones included, and
print every cycle among them; exit 1 when there is one.

    python3 scripts/import_cycles.py [package_dir]     (default: pyedmd)

A deferred import hides a cycle from the interpreter, not from the design: the modules still
need each other, so both kinds count. Read with ast, nothing is imported or run.
"""

from __future__ import annotations

import ast
import os
import sys


def module_name(package, root, path):
    rel = os.path.relpath(path, root)[:-3].replace(os.sep, ".")
    if rel.endswith("__init__"):
        rel = rel[: -len("__init__")].rstrip(".")
    return package + ("." + rel if rel else "")


def imports(package_dir):
    """{module: {imported module of the package: first line number}}, over every import
    statement at any depth of each module under ``package_dir``."""
    root = os.path.abspath(package_dir)
    package = os.path.basename(root)
    found = {}
    paths = {}
    for top, _dirs, files in os.walk(root):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(top, f)
                paths[module_name(package, root, path)] = path
    for mod, path in paths.items():
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), path)
        is_pkg = path.endswith("__init__.py")
        base = mod if is_pkg else mod.rpartition(".")[0]
        edges = found.setdefault(mod, {})
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    anchor = base
                    for _ in range(node.level - 1):
                        anchor = anchor.rpartition(".")[0]
                    stem = anchor + ("." + node.module if node.module else "")
                else:
                    stem = node.module or ""
                # `from . import x` and `from .m import name`: a submodule x, else module m
                targets = [stem + "." + a.name if stem + "." + a.name in paths else stem
                           for a in node.names]
            for t in targets:
                while t and t not in paths:  # `import pkg.a.b` needs pkg.a.b; a name: its module
                    t = t.rpartition(".")[0]
                # a package's __init__ runs before any submodule: not an edge of the submodule
                if t and t != mod and not mod.startswith(t + "."):
                    edges.setdefault(t, node.lineno)
    return found


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def main(argv):
    package_dir = argv[1] if len(argv) > 1 else os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pyedmd")
    graph = imports(package_dir)
    found = cycles(graph)
    for comp in found:
        print("cycle: " + ", ".join(comp))
        for m in comp:
            for t, line in sorted(graph[m].items()):
                if t in comp:
                    print(f"    {m} -> {t}  (line {line})")
    if not found:
        print(f"no import cycle among the {len(graph)} modules of {package_dir}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
