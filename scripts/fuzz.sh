#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz/, clang, AddressSanitizer + UBSan) in build-fuzz/ and run
# each for SECONDS (default 30), one after the other, over its committed corpus and its
# dictionary. New inputs go to build-fuzz/found/<target>/; a crash stops with the target's
# crash file named (fix the parser, then add the file to fuzz/corpus/<target>/).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-30}
shift || true
bash scripts/install-deps.sh
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DTSEG_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  >/dev/null
cmake --build build-fuzz -j"$(nproc)"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in fuzz/fuzz_*.c; do targets+=("$(basename "$f" .c)"); done
fi
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/found/$t"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  echo "fuzz: $t for ${SECONDS_EACH} s"
  (cd build-fuzz/found && "../fuzz/$t" -max_total_time="$SECONDS_EACH" -print_final_stats=1 \
     "${dict[@]/#-dict=/-dict=../../}" "$t" "../../fuzz/corpus/$t" 2>&1 | tail -12)
done
