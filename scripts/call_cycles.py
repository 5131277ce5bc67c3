#!/usr/bin/env python3
"""Call cycles between the C files of libedmd, from the object files of a build.

A file calls another when one of its undefined symbols is defined there (`nm`; calls between
translation units cannot be inlined without LTO, so each one stays a symbol reference, and a
header's static inline functions count for the files that use them). Prints each file's
callees and every strongly connected group of more than one file; exits 1 if there is one.

    python3 scripts/call_cycles.py build/release/libedmd/CMakeFiles/edmd_static.dir/src
"""
import pathlib
import subprocess
import sys


def symbols(obj):
    out = subprocess.run(["nm", "-P", str(obj)], check=True, capture_output=True, text=True)
    defined, used = set(), set()
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        name, kind = parts[0], parts[1]
        if kind == "U":
            used.add(name)
        elif kind in "TDBR":  # (global text, data, bss, read-only)
            defined.add(name)
    return defined, used


def groups(graph):
    """Tarjan's strongly connected components."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            found.append(sorted(part))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1].strip())
    objs = sorted(pathlib.Path(argv[1]).glob("*.o"))
    if not objs:
        sys.exit(f"no object files in {argv[1]}")
    tables = {o.name.split(".")[0] + ".c": symbols(o) for o in objs}
    owner = {s: f for f, (defined, _) in tables.items() for s in defined}
    graph = {f: sorted({owner[s] for s in used if s in owner} - {f})
             for f, (_, used) in tables.items()}
    for f in sorted(graph):
        print(f"{f} -> {' '.join(graph[f]) or '(none)'}")
    cycles = [g for g in groups(graph) if len(g) > 1]
    for g in cycles:
        print("cycle:", " ".join(g))
    print(f"{len(cycles)} call cycle(s) between {len(graph)} C files")
    return 1 if cycles else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
