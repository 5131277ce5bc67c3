#!/usr/bin/env bash
# Run libedmd's C programs under valgrind memcheck (leaks included).
#
# Usage: bash tests/fuzz/valgrind.sh [BUILD_DIR]
#
#   BUILD_DIR  a CMake build directory configured with -DEDMD_BUILD_TESTS=ON (any build type;
#              RelWithDebInfo gives the best traces). Without it, build/valgrind is configured
#              and built here (RelWithDebInfo, tests and examples, no sanitizers).
# Runs, each under `valgrind --leak-check=full --error-exitcode=1`, one program per core:
#   * every C test that ctest knows in BUILD_DIR, with its own arguments, except that a count
#     above 200000 is lowered to 200000 (memcheck is some 30-50x slower: test_ledger's 10^7
#     collisions would take an hour);
#   * the example program (examples/gas.c: 500 discs, 20 collisions per disc);
#   * the fuzz harnesses built as plain programs (-DFUZZ_STANDALONE, no sanitizers), replaying
#     their seed corpora: tests/fuzz/corpus/ (creation, runs, every getter, snapshots, clones)
#     and tests/fuzz/corpus_snapshot/ (edited snapshots loaded and run).
# Exits non-zero if any program reports a memory error or a leak, or fails by itself, and
# when it cannot run at all (valgrind not installed: Debian apt-get install valgrind, which
# scripts/setup.sh does; no ctest tests in BUILD_DIR).
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if ! command -v valgrind >/dev/null 2>&1; then
  echo "valgrind: FAILED: cannot run: valgrind is not installed (run scripts/setup.sh;" \
       "Debian: apt-get install valgrind)" >&2
  exit 1
fi
build=${1:-}
if [ -z "$build" ]; then
  build="$root/build/valgrind"
  echo "valgrind: building $build"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEDMD_BUILD_TESTS=ON \
    -DEDMD_BUILD_EXAMPLES=ON -DEDMD_BUILD_BENCH=OFF -DEDMD_SANITIZE=OFF >/dev/null || exit 1
  cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" >/dev/null || exit 1
fi
build=$(cd "$build" && pwd)
logdir="$build/valgrind-logs"
mkdir -p "$logdir"
vg=(valgrind -q --leak-check=full --error-exitcode=1 --track-origins=yes)

# The programs run side by side, one per core (memcheck itself is single-threaded); each
# writes its verdict into $logdir/NAME.status, which the summary counts at the end.
jobs=$(nproc 2>/dev/null || echo 2)
failed=0
rm -f "$logdir"/*.status
run_one() { # name command...
  local name=$1
  shift
  local log="$logdir/$name.log"
  local t0=$SECONDS
  if "${vg[@]}" --log-file="$log" "$@" >"$logdir/$name.out" 2>&1; then
    echo "valgrind: ok     $name ($((SECONDS - t0)) s)"
    echo ok >"$logdir/$name.status"
  else
    local status=$?
    { echo "valgrind: FAILED $name (exit status $status; $log)"
      sed 's/^/    /' "$log" | head -n 40
      tail -n 5 "$logdir/$name.out" | sed 's/^/    /'; } | cat
    echo failed >"$logdir/$name.status"
  fi
}
# a stopped script stops the programs it started
trap 'kill $(jobs -p) 2>/dev/null' EXIT
trap 'exit 130' INT TERM
run() { # name command...: started in the background once a core is free
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n; done
  run_one "$@" </dev/null &
}

# 1. the C tests, as ctest would run them (EDMD_TEST_LIGHT: tests that honour it do less work)
export EDMD_TEST_LIGHT=1
tests=$(ctest --test-dir "$build" --show-only=json-v1 2>/dev/null | python3 -c '
import json, shlex, sys
for t in json.load(sys.stdin).get("tests", []):
    cmd = [a if not a.isdigit() or int(a) <= 200000 else "200000" for a in t.get("command", [])]
    if cmd:
        print(t["name"], shlex.join(cmd))
' 2>/dev/null)
if [ -z "$tests" ]; then
  echo "valgrind: FAILED: no ctest tests in $build (configure it with -DEDMD_BUILD_TESTS=ON)" >&2
  failed=$((failed + 1))
fi
while read -r name cmd; do
  [ -n "$name" ] || continue
  eval "run $name $cmd"
done <<<"$tests"

# 2. the example
example="$build/examples/edmd_example_gas"
if [ ! -x "$example" ]; then
  example="$logdir/edmd_example_gas"
  cc -g -O1 -I"$root/libedmd/include" "$root/examples/gas.c" "$build/libedmd/libedmd.a" \
    -lgsl -lgslcblas -lm -o "$example" || { echo "valgrind: cannot build the example"; exit 1; }
fi
run example_gas "$example" 500 1 20

# 3. the fuzz harness as a plain program over the seed corpus
harness="$logdir/fuzz_create_run_standalone"
if cc -g -O1 -DFUZZ_STANDALONE -I"$root/libedmd/include" "$root/tests/fuzz/fuzz_create_run.c" \
     "$build/libedmd/libedmd.a" -lgsl -lgslcblas -lm -o "$harness"; then
  run fuzz_corpus "$harness" "$root"/tests/fuzz/corpus/*
else
  echo "valgrind: cannot build the standalone fuzz harness"
  failed=$((failed + 1))
fi

snap_harness="$logdir/fuzz_snapshot_standalone"
if cc -g -O1 -DFUZZ_STANDALONE -I"$root/libedmd/include" -I"$root/libedmd/src" -I"$root/tests/c" \
     "$root/tests/fuzz/fuzz_snapshot.c" "$build/libedmd/libedmd.a" -lgsl -lgslcblas -lm \
     -o "$snap_harness"; then
  run fuzz_snapshot_corpus "$snap_harness" "$root"/tests/fuzz/corpus_snapshot/*
else
  echo "valgrind: cannot build the standalone snapshot fuzz harness"
  failed=$((failed + 1))
fi

wait
passed=$(cat "$logdir"/*.status 2>/dev/null | grep -c '^ok$')
failed=$((failed + $(cat "$logdir"/*.status 2>/dev/null | grep -c '^failed$')))
echo "valgrind: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
