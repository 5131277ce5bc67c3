#!/usr/bin/env bash
# Fuzz libedmd with libFuzzer + AddressSanitizer + UndefinedBehaviorSanitizer: two targets.
#
# Usage: bash tests/fuzz/run.sh [SECONDS]      (default 60, shared by the two targets)
#
#   1. builds with clang -fsanitize=fuzzer,address,undefined into $EDMD_FUZZ_BUILD (build/fuzz)
#        fuzz_create_run  tests/fuzz/fuzz_create_run.c: the C API from creation to snapshots
#        fuzz_snapshot    tests/fuzz/fuzz_snapshot.c: structure-aware, real snapshots edited
#                         field by field (checksum recomputed), loaded and run
#      each together with the library sources (libedmd/src/*.c);
#   2. replays every input tests/fuzz/regressions/*.bin once through fuzz_create_run and
#      tests/fuzz/regressions/snapshot/*.bin through fuzz_snapshot (each must run cleanly);
#   3. fuzzes fuzz_create_run for SECONDS / 2 seconds (-max_total_time), starting from the
#      committed seed corpus tests/fuzz/corpus/ plus the inputs earlier runs found (kept in
#      build/fuzz/corpus), then fuzz_snapshot for the rest (corpus build/fuzz/corpus_snapshot
#      and tests/fuzz/corpus_snapshot/).
# Exits non-zero on any crash, sanitizer report, broken guarantee, leak, timeout (a single
# input running longer than 10 s: a hang) or out-of-memory; the offending input is then in
# build/fuzz/artifacts/. Fails (exit 1, with the reason) when clang or its fuzzer runtime is
# not installed (Debian 12: apt-get install clang libclang-rt-14-dev; scripts/setup.sh does):
# a fuzz stage that cannot run is a failure, not a skip.
#
# Environment:
#   EDMD_FUZZ_BUILD     build and working directory (default <repo>/build/fuzz)
#   EDMD_FUZZ_JOBS      parallel fuzzing processes (default 1; > 1 uses libFuzzer's -fork)
#   EDMD_FUZZ_FORGED=1  also fuzz edmd_load behind a recomputed checksum with raw bytes in
#                       fuzz_create_run and replay tests/fuzz/regressions/forged/
#   EDMD_FUZZ_TOLERATE  known-bug tags the harness steers around (see fuzz_create_run.c and
#                       tests/fuzz/regressions/README.md), e.g. "placerandom", for exploring
#                       past a bug that is not fixed yet; never set it in CI
#   CC                  the clang to use (default: clang)
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
here="$root/tests/fuzz"
seconds=${1:-60}
case "$seconds" in
  '' | *[!0-9]*) echo "usage: $0 [SECONDS]" >&2; exit 2 ;;
esac

cc=${CC:-clang}
case "$(basename "$cc")" in clang*) ;; *) cc=clang ;; esac
if ! command -v "$cc" >/dev/null 2>&1; then
  echo "fuzz: FAILED: cannot run: clang is not installed (run scripts/setup.sh;" \
       "Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
build=${EDMD_FUZZ_BUILD:-$root/build/fuzz}
mkdir -p "$build/corpus" "$build/artifacts"

# A compiler that cannot link -fsanitize=fuzzer lacks the runtime (libclang-rt-*-dev).
probe="$build/probe.c"
printf '#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' >"$probe"
if ! "$cc" -fsanitize=fuzzer,address,undefined "$probe" -o "$build/probe" >"$build/probe.log" 2>&1; then
  echo "fuzz: FAILED: cannot run: $cc cannot link -fsanitize=fuzzer,address,undefined," \
       "its libFuzzer runtime is missing (run scripts/setup.sh; Debian 12: apt-get install" \
       "libclang-rt-14-dev for clang-14). The linker said:" >&2
  sed 's/^/    /' "$build/probe.log" | tail -n 5 >&2
  exit 1
fi

# the library's version, from its one source (CMakeLists.txt), as the CMake build passes it
version=$(sed -n 's/^project(edmd VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")
defines=(-DEDMD_VERSION_STRING="\"$version\"")
[ "${EDMD_FUZZ_FORGED:-0}" = 1 ] && defines+=(-DFUZZ_FORGE_CHECKSUM)
bin="$build/fuzz_create_run"
snap_bin="$build/fuzz_snapshot"
flags=(-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -I"$root/libedmd/include")
echo "fuzz: building $bin and $snap_bin"
if ! "$cc" "${flags[@]}" "${defines[@]}" "$here/fuzz_create_run.c" "$root"/libedmd/src/*.c \
     -lgsl -lgslcblas -lm -o "$bin" ||
   ! "$cc" "${flags[@]}" "${defines[0]}" -I"$root/libedmd/src" -I"$root/tests/c" "$here/fuzz_snapshot.c" \
     "$root"/libedmd/src/*.c -lgsl -lgslcblas -lm -o "$snap_bin"; then
  echo "fuzz: FAILED to build the harnesses" >&2
  exit 1
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# 2. regressions: each input once
status=0
regressions=("$here"/regressions/*.bin)
[ "${EDMD_FUZZ_FORGED:-0}" = 1 ] && regressions+=("$here"/regressions/forged/*.bin)
regressions+=("$here"/regressions/snapshot/*.bin) # (inputs of fuzz_snapshot)
for input in "${regressions[@]}"; do
  [ -f "$input" ] || continue
  replay=$bin
  case "$input" in */regressions/snapshot/*) replay=$snap_bin ;; esac
  if "$replay" -runs=1 -timeout=10 -rss_limit_mb=2048 "$input" >"$build/replay.log" 2>&1; then
    echo "fuzz: regression ok:     ${input#"$root"/}"
  else
    echo "fuzz: regression FAILED: ${input#"$root"/}"
    grep -E -m 3 "runtime error|guarantee failed|ERROR:|SUMMARY|timeout" "$build/replay.log" | sed 's/^/    /'
    status=1
  fi
done

# 3. fuzzing: each target for half the time
first=$((seconds / 2))
fuzz() { # name binary seconds corpus-dirs...
  local name=$1 binary=$2 secs=$3
  shift 3
  local log="$build/$name.log"
  local opts=(-max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=16384
              -artifact_prefix="$build/artifacts/" -print_final_stats=1)
  local jobs=${EDMD_FUZZ_JOBS:-1}
  [ "$jobs" -gt 1 ] 2>/dev/null && opts+=(-fork="$jobs")
  mkdir -p "$@"
  echo "fuzz: $name for $secs s (log: ${log#"$root"/})"
  local before after rc
  before=$(ls "$build/artifacts" | wc -l)
  "$binary" "${opts[@]}" "$@" >"$log" 2>&1
  rc=$?
  after=$(ls "$build/artifacts" | wc -l)
  if [ "$rc" -ne 0 ] || [ "$after" -ne "$before" ]; then
    echo "fuzz: $name FAILED (libFuzzer exit status $rc); the end of the log:" >&2
    tail -n 40 "$log" >&2
    echo "fuzz: the offending input is in ${build#"$root"/}/artifacts/; reproduce with" \
         "$binary <file>, shrink with $binary -minimize_crash=1 -runs=10000 <file>, and" \
         "keep it in tests/fuzz/regressions/ (fuzz_snapshot's in regressions/snapshot/)" >&2
    return 1
  fi
  { grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|DONE|Done " "$log" ||
    grep -E "^#[0-9]+: cov" "$log" | tail -n 1; } | sed "s/^/fuzz: $name: /"
  echo "fuzz: $name: corpus: $(ls "$1" | wc -l) inputs; no crash in $secs s"
}
fuzz fuzz_create_run "$bin" "$first" "$build/corpus" "$here/corpus" || exit 1
fuzz fuzz_snapshot "$snap_bin" "$((seconds - first))" "$build/corpus_snapshot" \
  "$here/corpus_snapshot" || exit 1
exit "$status"
