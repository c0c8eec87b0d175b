#!/bin/sh
# Builds the input-reader libFuzzer target with clang (ASan + UBSan) from the sources and runs it
# briefly. Usage: run_fuzzer.sh [BUILD_DIR] [SECONDS]. Exits 0 (skipped) when clang++ is absent.
# The seed corpus: the tree's configuration and scenario YAML files and small files of each dataset
# format and a map, each prefixed with the two selector bytes of input_fuzzer.cpp.
set -eu
SRC=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=${1:-/tmp/polygmap-input-fuzz}
SECS=${2:-20}
CXX=${CLANGXX:-clang++}
if ! command -v "$CXX" >/dev/null 2>&1; then
  echo "run_fuzzer.sh: $CXX not found, skipping"
  exit 0
fi
mkdir -p "$OUT/corpus"
"$CXX" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$SRC" -I"$SRC/include" -I/usr/include/eigen3 -I/usr/include/opencv4 \
  "$SRC/tests/io/fuzz/input_fuzzer.cpp" "$SRC/io/input_file.cpp" "$SRC/io/dataset.cpp" "$SRC/io/png16.cpp" \
  "$SRC/io/plan_json.cpp" "$SRC/io/kuavo_targets.cpp" "$SRC"/src/core/*.cpp "$SRC"/src/mapping/*.cpp \
  "$SRC"/src/foothold/*.cpp "$SRC"/src/planning/*.cpp \
  -lpolyclipping -lyaml-cpp -lpng16 -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -o "$OUT/input_fuzzer"
# Seeds: selector bytes (target, dataset file) + a real file.
seed() { { printf "$1"; cat "$2"; } > "$OUT/corpus/$3" 2>/dev/null || true; }
seed '\000\000' "$SRC/config/default.yaml" yaml_default
for f in "$SRC"/scenarios/*.yaml; do seed '\000\000' "$f" "yaml_$(basename "$f")"; done
printf '\001\000width: 640\nheight: 480\nfx: 520.9\nfy: 521.0\ncx: 325.1\ncy: 249.7\ndepth_scale: 5000\ncamera_in_base: {translation: [0.1, 0, 1.2], quaternion: [0, 0, 0, 1]}\n' > "$OUT/corpus/camera"
printf '\002\000# t file\n0.1 depth/1.png\n' > "$OUT/corpus/depth_txt"
printf '\002\001# t tx ty tz qx qy qz qw\n0.1 0 0 1.2 0 0 0 1\n0.2 0.01 0 1.2 0 0 0.0998 0.995\n' > "$OUT/corpus/groundtruth"
printf '\002\004t,ax,ay,az,gx,gy,gz\n0.1,0,0,9.8,0,0,0\n0.2,0.1,0,9.7,0.01,0,0\n' > "$OUT/corpus/imu"
printf '\002\006t,left,right\n0.1,1,1\n0.2,1,0\n' > "$OUT/corpus/contacts"
printf '\002\007t,t_arrival,tx,ty,tz,qx,qy,qz,qw\n0.1,0.12,0,0,1,0,0,0,1\n' > "$OUT/corpus/lio"
printf '\002\003{"surfaces": [{"id": 1, "name": "floor", "height": 0, "material": "matte", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]}]}' > "$OUT/corpus/treads"
printf '\003\000{"polygons": [{"id": 1, "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]}, {"id": 2, "normal": [0,0,1], "offset": 0.13, "vertices": [[1,0,0.13],[2,0,0.13],[2,1,0.13],[1,1,0.13]]}]}' > "$OUT/corpus/map"
cd "$OUT"
exec "$OUT/input_fuzzer" -seed=1 -max_total_time="$SECS" -max_len=20000 -rss_limit_mb=1024 "$OUT/corpus"
