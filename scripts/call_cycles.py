"""The call graph between libedmd's modules, and its cycles.

    python3 scripts/call_cycles.py [--edges]

Compiles every libedmd/src/*.c with GCC's -fcallgraph-info (into a temporary folder; nothing of
the tree is written) and reads the calls it records, static inline functions of headers
included. A module is a file's stem: grid.h and grid.c are one module, internal.h belongs to
sim (the handle it declares). A call from a function defined in module A to one defined in
module B is an arrow A -> B. Prints the modules that call one another in a circle (strongly
connected components of more than one module) with the calls that tie each, and exits 1 if
there is any; --edges prints every arrow too. Calls into the C library or GSL are left out.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "libedmd" / "src"
#: headers whose module is not their stem (none today)
HEADER_MODULE: dict[str, str] = {}

_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"\\]+)\\n([^":]+):\d+:\d+"( shape : ellipse)?')
_EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def module_of(path: str) -> str | None:
    """The module of a source or header path, None outside libedmd."""
    p = Path(path)
    try:
        p.resolve().relative_to(ROOT / "libedmd")
    except ValueError:
        return None
    stem = p.stem
    return HEADER_MODULE.get(stem, stem)


def callgraph(cc: str = "gcc") -> dict[tuple[str, str], set[str]]:
    """Arrows (caller module, callee module) -> the calls behind each, as 'f -> g'."""
    defined: dict[str, str] = {}   # global function name -> its module
    local: dict[str, str] = {}     # node title of a static function -> its module
    calls: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for c in sorted(SRC.glob("*.c")):
            obj = Path(tmp) / (c.stem + ".o")
            subprocess.run([cc, "-std=c99", "-O0", "-fcallgraph-info", f"-I{ROOT / 'libedmd' / 'include'}",
                            "-c", str(c), "-o", str(obj)], check=True, cwd=tmp)
            text = (Path(tmp) / (c.stem + ".ci")).read_text()
            for title, _name, where, external in _NODE.findall(text):
                if external:
                    continue
                mod = module_of(where)
                if mod is None:
                    continue
                if ":" in title:
                    local[title] = mod
                else:
                    defined[title] = mod
            calls += _EDGE.findall(text)

    def owner(title: str) -> str | None:
        return local.get(title) or defined.get(title)

    arrows: dict[tuple[str, str], set[str]] = defaultdict(set)
    for src, dst in calls:
        a, b = owner(src), owner(dst)
        if a and b and a != b:
            arrows[(a, b)].add(f"{src.rsplit(':', 1)[-1]} -> {dst.rsplit(':', 1)[-1]}")
    return arrows


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node of ``graph`` (node: the nodes
    it points at), each sorted, in sorted order (Tarjan). tests/python/test_structure.py
    uses it for pyedmd's imports."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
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
    return sorted(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--edges", action="store_true", help="print every arrow")
    ap.add_argument("--cc", default=os.environ.get("CC", "gcc"), help="a GCC (default: gcc)")
    args = ap.parse_args()
    arrows = callgraph(args.cc)
    if args.edges:
        for (a, b), why in sorted(arrows.items()):
            print(f"{a} -> {b}: {', '.join(sorted(why))}")
    graph = defaultdict(set)
    for a, b in arrows:
        graph[a].add(b)
    found = cycles(graph)
    for comp in found:
        print("circle: " + " ".join(comp))
        for (a, b), why in sorted(arrows.items()):
            if a in comp and b in comp:
                print(f"  {a} -> {b}: {', '.join(sorted(why))}")
    if not found:
        print(f"no call cycle between libedmd's modules ({len({m for e in arrows for m in e})} "
              f"modules, {len(arrows)} arrows)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
