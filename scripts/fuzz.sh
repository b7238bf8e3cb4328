#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz/, clang, AddressSanitizer + UBSan) in build-fuzz/ and run
# each for SECONDS (default 30), one after the other, over its committed corpus and its
# dictionary. New inputs go to build-fuzz/found/<target>/, each run's output to
# build-fuzz/logs/<target>.log, and one line per target (executions, exec/s, seconds, cov, ft,
# corpus, crash files) to build-fuzz/logs/summary.tsv. A crash does not stop the other
# targets: its file is build-fuzz/found/crash-<target>-<hash> (fix the parser, then add the
# file to fuzz/corpus/<target>/), and the script exits 1 at the end.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Environment: FUZZ_RUNS=N stops a target after N executions as well (long runs: 10000000);
# FUZZ_NICE=N runs the fuzzers at that niceness; FUZZ_BUILD=0 skips the configure and build.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-30}
shift || true
RUNS=${FUZZ_RUNS:--1}
NICE=${FUZZ_NICE:-0}
if [ "${FUZZ_BUILD:-1}" != 0 ]; then
  bash scripts/install-deps.sh
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DTSEG_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    >/dev/null
  cmake --build build-fuzz -j"$(nproc)"
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/fuzz_*.c; do targets+=("$(basename "$f" .c)"); done
fi
mkdir -p build-fuzz/logs build-fuzz/found
summary=build-fuzz/logs/summary.tsv
[ -f "$summary" ] || printf 'target\texecs\texec_per_s\tseconds\tcov\tft\tcorpus\tcrashes\n' >"$summary"
failed=0
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/found/$t"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="../../fuzz/dict/$t.dict")
  log="build-fuzz/logs/$t.log"
  echo "fuzz: $t for ${SECONDS_EACH} s (runs ${RUNS})"
  start=$(date +%s)
  rc=0
  (cd build-fuzz/found && nice -n "$NICE" "../fuzz/$t" -max_total_time="$SECONDS_EACH" \
     -runs="$RUNS" -print_final_stats=1 -artifact_prefix="crash-$t-" "${dict[@]}" \
     "$t" "../../fuzz/corpus/$t") >"$log" 2>&1 || rc=$?
  took=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([^ ]*\).*/\1/p' <<<"$last")
  crashes=$(find build-fuzz/found -maxdepth 1 \( -name "crash-$t-*" -o -name "leak-$t-*" \
            -o -name "timeout-$t-*" -o -name "oom-$t-*" \) | wc -l)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${execs:-?}" "${rate:-?}" "$took" \
    "${cov:-?}" "${ft:-?}" "${corp:-?}" "$crashes" | tee -a "$summary"
  if [ "$rc" != 0 ]; then
    echo "fuzz: $t stopped with status $rc (see $log)" >&2
    failed=1
  fi
done
exit "$failed"
