#!/usr/bin/env bash
# tools/fuzz.sh — builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan,
# -fno-sanitize-recover=all) in build-fuzz/ and runs each for a bounded time. Any finding fails
# the script and is copied into fuzz/corpus/<target>/ as a regression file (commit it).
#
#   bash tools/fuzz.sh [TARGET...]      targets: base64 zfp_stream segment segment_mutation
#                                       zfp_differential bvh (default: all)
#   FUZZ_SECONDS=60                     wall-clock seconds per target (default 60)
#   FUZZ_RUNS=N                         stop a target after N executions instead (long runs)
#   FUZZ_CPU_SECONDS=N                  stop a target after N seconds of CPU time (long runs on a
#                                       shared machine); FUZZ_SECONDS then bounds the wall time
#   FUZZ_LOG_DIR=DIR                    keep each target's libFuzzer output in DIR/<target>.log
#
# The zfp targets decode every stream with the default zfp kernel (SIMD: SSE2 here) and with the
# scalar one and require the same errors and bits (src/simd/simd.h), so both kernels are fuzzed.
#
# Seeds: the checked-in corpus, seeds made by fuzz_seeds (the project's own encoder), and, for the
# run only, the JSONTestSuite files and shared BVH clips cut short from ../shared/data. New corpus
# entries stay in build-fuzz/fuzz-work/ (not committed). Runs of different targets may overlap.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="$root/build-fuzz"
seconds="${FUZZ_SECONDS:-60}"
runs="${FUZZ_RUNS:--1}"
shared="$root/../shared/data"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(base64 zfp_stream segment segment_mutation zfp_differential bvh)

if [ ! -x "$build/fuzz_seeds" ] || [ "${FUZZ_REBUILD:-1}" = 1 ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIGSTREAM_FUZZ=ON \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
  cmake --build "$build" --target rigstream_fuzzers -j 2 >/dev/null
fi

# Seeds in a folder of this run's own, so that runs of different targets may overlap.
seeds="$build/fuzz-seeds.$$"
trap 'rm -rf "$seeds"' EXIT
if [ -d "$shared" ]; then
  "$build/fuzz_seeds" "$seeds" "$shared"
else
  "$build/fuzz_seeds" "$seeds"
fi

# CPU seconds (user + system) a process has used so far; empty once it is gone.
cpu_seconds() {
  local t
  t="$(ps -o times= -p "$1" 2>/dev/null | tr -d ' ')" || return 0
  echo "$t"
}

# Interrupts process $1 (libFuzzer prints its final stats) once it has used $2 CPU seconds;
# meanwhile records its CPU time in $log.cpu.
stop_after_cpu() {
  local pid="$1" limit="$2" used
  while kill -0 "$pid" 2>/dev/null; do
    used="$(cpu_seconds "$pid")"
    if [ -n "$used" ] && [ "$used" -ge "$limit" ]; then
      echo "$used" >"$log.cpu"
      kill -INT "$pid" 2>/dev/null
      return
    fi
    echo "$used" >"$log.cpu"
    sleep 5
  done
}

cpu_seconds_of_log() { cat "$1.cpu" 2>/dev/null || echo "?"; }

status=0
for target in "${targets[@]}"; do
  binary="$build/fuzz_$target"
  [ -x "$binary" ] || { echo "fuzz: no target $target" >&2; exit 2; }
  work="$build/fuzz-work/$target"
  findings="$build/fuzz-findings/$target"
  mkdir -p "$work" "$findings"
  cp -n "$root/fuzz/corpus/$target/"* "$work/" 2>/dev/null || true
  cp -n "$seeds/$target/"* "$work/" 2>/dev/null || true
  options=(-max_total_time="$seconds" -runs="$runs" -print_final_stats=1 -timeout=60
           -rss_limit_mb=2048 -artifact_prefix="$findings/")
  [ "$target" = segment ] && options+=(-dict="$root/fuzz/segment.dict")
  log="${FUZZ_LOG_DIR:-$build/fuzz-logs}/$target.log"
  mkdir -p "$(dirname "$log")"
  echo "== fuzz $target (${seconds}s, runs $runs)"
  set +e
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$binary" "${options[@]}" "$work" >"$log" 2>&1 &
  pid=$!
  stop_after_cpu "$pid" "${FUZZ_CPU_SECONDS:-999999999}"
  wait "$pid"
  rc=$?
  set -e
  # libFuzzer exits 72 when interrupted: the CPU budget ran out, which is not a finding.
  [ "$rc" -eq 72 ] && grep -q "libFuzzer: run interrupted" "$log" && rc=0
  echo "cpu seconds: $(cpu_seconds_of_log "$log")" >>"$log"
  grep -E "^#[0-9]+[[:space:]]+DONE|stat::number_of_executed_units|stat::peak_rss_mb" "$log" || true
  shopt -s nullglob
  found=("$findings"/crash-* "$findings"/leak-* "$findings"/timeout-* "$findings"/oom-* "$findings"/slow-unit-*)
  shopt -u nullglob
  if [ "$rc" -ne 0 ] || [ ${#found[@]} -gt 0 ]; then
    echo "fuzz: $target FAILED (exit $rc); log: $log" >&2
    grep -E "ERROR|invariant|SUMMARY" "$log" | head -5 >&2 || true
    for f in "${found[@]}"; do
      cp "$f" "$root/fuzz/corpus/$target/regress-$(basename "$f")"
      echo "fuzz: regression file fuzz/corpus/$target/regress-$(basename "$f")" >&2
      rm -f "$f"
    done
    status=1
  fi
done
exit "$status"
