#!/usr/bin/env bash
# Every test: the C tests (ctest) in a release build, in an EDMD_NATIVE build, again under AddressSanitizer +
# UndefinedBehaviorSanitizer (with the engine's invariants checked during runs) and under
# valgrind, bounded libFuzzer runs (the C API, and edited snapshots), then the Python tests
# (pytest), which include the quick validation checks, and the quick validation on
# deliberately broken copies of the library (validation/mutants.py).
# Installs what is missing first (scripts/setup.sh). Every stage runs, even after one failed;
# the summary at the end lists each stage as passed or FAILED, and the exit status is non-zero
# if any failed. No stage skips: one that cannot run (a tool missing) fails and says why.
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
bash scripts/setup.sh || { echo "run-tests: scripts/setup.sh failed" >&2; exit 1; }

jobs=$(nproc 2>/dev/null || echo 2)
summary=()
failures=0
stage() { # title command...
  local title=$1
  shift
  echo "== $title"
  local t0=$SECONDS
  if "$@"; then
    summary+=("passed  $title ($((SECONDS - t0)) s)")
  else
    summary+=("FAILED  $title ($((SECONDS - t0)) s)")
    failures=$((failures + 1))
  fi
}

ctest_build() { # build-dir ctest-environment... -- cmake-options...
  local dir=$1
  shift
  local env=()
  while [ "$1" != "--" ]; do env+=("$1"); shift; done
  shift
  cmake -S . -B "$dir" -DEDMD_BUILD_TESTS=ON "$@" >/dev/null &&
    cmake --build "$dir" -j "$jobs" >/dev/null &&
    env "${env[@]}" ctest --test-dir "$dir" --output-on-failure -j "$jobs"
}

stage "C tests (release)" ctest_build build/release -- -DCMAKE_BUILD_TYPE=Release
stage "C tests (EDMD_NATIVE: -march=native)" ctest_build build/native -- \
  -DCMAKE_BUILD_TYPE=Release -DEDMD_NATIVE=ON -DEDMD_BUILD_BENCH=OFF -DEDMD_BUILD_EXAMPLES=OFF
# (with the engine's invariants checked during every run: libedmd/src/invariants.h)
stage "C tests (AddressSanitizer + UndefinedBehaviorSanitizer, invariants checked)" ctest_build build/asan \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 -- \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEDMD_SANITIZE=ON -DEDMD_CHECK_INVARIANTS=ON \
  -DEDMD_BUILD_BENCH=OFF -DEDMD_BUILD_EXAMPLES=OFF
stage "C tests under valgrind memcheck (leaks included)" bash tests/fuzz/valgrind.sh build/release
stage "fuzzing (libFuzzer + ASan + UBSan: C API 30 s, edited snapshots 30 s)" \
  bash tests/fuzz/run.sh 60
# -rs: the reason of every skipped test is printed in pytest's summary; -n: one worker per
# core (pytest-xdist; every test keeps its files in its own tmp_path)
stage "Python tests" .venv/bin/pytest -q -rs -n "$jobs" tests/python validation/test_quick.py \
  validation/test_mutants.py
# every experiment must fail on the broken libraries of validation/mutants.toml
stage "validation against deliberately broken engines" .venv/bin/python validation/mutants.py

echo "== summary"
printf '  %s\n' "${summary[@]}"
if [ "$failures" -gt 0 ]; then
  echo "run-tests: $failures stage(s) FAILED"
  exit 1
fi
echo "run-tests: every stage passed"
