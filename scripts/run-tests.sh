#!/usr/bin/env bash
# Every test: the C tests (ctest) in a release build, in an EDMD_NATIVE build, again under AddressSanitizer +
# UndefinedBehaviorSanitizer and under valgrind, a bounded libFuzzer run over the C API, then
# the Python tests (pytest), which include the quick validation checks. Installs what is missing first (scripts/setup.sh).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
bash scripts/setup.sh

jobs=$(nproc 2>/dev/null || echo 2)
echo "== C tests (release)"
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DEDMD_BUILD_TESTS=ON >/dev/null
cmake --build build/release -j "$jobs" >/dev/null
ctest --test-dir build/release --output-on-failure -j "$jobs"

echo "== C tests (EDMD_NATIVE: -march=native)"
cmake -S . -B build/native -DCMAKE_BUILD_TYPE=Release -DEDMD_NATIVE=ON -DEDMD_BUILD_TESTS=ON \
  -DEDMD_BUILD_BENCH=OFF -DEDMD_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build/native -j "$jobs" >/dev/null
ctest --test-dir build/native --output-on-failure -j "$jobs"

echo "== C tests (AddressSanitizer + UndefinedBehaviorSanitizer)"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEDMD_SANITIZE=ON \
  -DEDMD_BUILD_TESTS=ON -DEDMD_BUILD_BENCH=OFF -DEDMD_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build/asan -j "$jobs" >/dev/null
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan --output-on-failure -j "$jobs"

echo "== C tests under valgrind memcheck (leaks included)"
bash tests/fuzz/valgrind.sh build/release

echo "== fuzzing the C API (libFuzzer + ASan + UBSan, 60 s)"
bash tests/fuzz/run.sh 60

echo "== Python tests"
.venv/bin/pytest -q tests/python validation/test_quick.py
