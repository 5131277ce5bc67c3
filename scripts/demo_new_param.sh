#!/usr/bin/env bash
# The cost of a new scalar parameter, shown: in a scratch copy of HEAD, add one (a tangential
# restitution in [-1, 1], default -1, entering the state hash, with a public setter and
# getter) by exactly the four C edits docs/design.md's "where to change what" names, then
# build and run test_params, which checks the new row's path through edmd_create, the
# setters, the getters, the snapshot and the hash, and test_snapshot, whose forged
# snapshots follow the new layout. The copy is removed afterwards.
#   bash scripts/demo_new_param.sh
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/edmd-new-param.XXXXXX")
trap 'rm -rf "$work"' EXIT
git -C "$repo" archive HEAD | tar -x -C "$work"
cd "$work"

python3 - <<'PY'
import re

def edit(path, old, new):
    text = open(path).read()
    if text.count(old) != 1:
        raise SystemExit(f"{path}: the anchor {old!r} is not there exactly once")
    open(path, "w").write(text.replace(old, new))

# 1. the table's row
edit("libedmd/src/param.h",
     "    PARAM(tc, \"t_c\"",
     "    PARAM(tangential_restitution, \"tangential restitution\", -1.0, '[', -1.0, 1.0, ']', \\\n"
     "          EDMD_ERESTITUTION, FACTOR, HASH, PARAMS, SETGET)                              \\\n"
     "    PARAM(tc, \"t_c\"")
# 2. the field of edmd_def
edit("libedmd/include/edmd.h",
     "    double tc;                /* TC-model time",
     "    double tangential_restitution; /* in [-1, 1] (default -1) */\n"
     "    double tc;                /* TC-model time")
# 3. the public setter's and getter's declarations
edit("libedmd/include/edmd.h",
     "EDMD_API int edmd_set_tc(edmd_sim *sim, double tc);",
     "EDMD_API int edmd_set_tc(edmd_sim *sim, double tc);\n"
     "EDMD_API int edmd_set_tangential_restitution(edmd_sim *sim, double v);\n"
     "EDMD_API double edmd_tangential_restitution(const edmd_sim *sim);")
# 4. the snapshot format
text = open("libedmd/src/snapshot.c").read()
m = re.search(r"#define SNAP_VERSION (\d+)u", text)
edit("libedmd/src/snapshot.c", m.group(0), f"#define SNAP_VERSION {int(m.group(1)) + 1}u")
PY
echo "demo: the four edits, against HEAD:"
git -C "$repo" archive HEAD | tar -x -C "$work/.." --transform "s,^,$(basename "$work").orig/," 2>/dev/null || true
diff -ru "$work.orig/libedmd" "$work/libedmd" | grep '^[-+][^-+]' || true
rm -rf "$work.orig"

cmake -S . -B build -DEDMD_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target test_params test_snapshot >/dev/null
./build/tests/c/test_params
./build/tests/c/test_snapshot
