#!/bin/sh
# Builds the perception libFuzzer target with clang (ASan + UBSan) from the sources and runs it
# briefly. Usage: run_fuzzer.sh [BUILD_DIR] [SECONDS]. Exits 0 (skipped) when clang++ is absent.
set -eu
SRC=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=${1:-/tmp/polygmap-fuzz}
SECS=${2:-20}
CXX=${CLANGXX:-clang++}
if ! command -v "$CXX" >/dev/null 2>&1; then
  echo "run_fuzzer.sh: $CXX not found, skipping"
  exit 0
fi
mkdir -p "$OUT/corpus"
"$CXX" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$SRC/include" -I/usr/include/eigen3 -I/usr/include/opencv4 \
  "$SRC/tests/perception/fuzz/depth_fuzzer.cpp" "$SRC"/src/perception/*.cpp "$SRC"/src/core/*.cpp \
  -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -o "$OUT/depth_fuzzer"
# A few seeds: a small 16-bit PNG and raw frames.
cp "$SRC/tests/data/real/tum_fr2_desk/1_depth.png" "$OUT/corpus/seed_png" 2>/dev/null || true
printf '\030\020\001\020' > "$OUT/corpus/seed_raw"
# A fixed seed, so that a finding in CI can be replayed (crash-* files land in $OUT).
cd "$OUT"
exec "$OUT/depth_fuzzer" -seed=1 -max_total_time="$SECS" -max_len=20000 -rss_limit_mb=1024 "$OUT/corpus"
