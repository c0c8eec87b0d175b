#!/bin/sh
# Builds the input-reader libFuzzer target with clang (ASan + UBSan) from the sources and runs it
# briefly. Usage: run_fuzzer.sh [BUILD_DIR] [SECONDS] [POLYGMAP]. Exits 0 (skipped) when clang++
# is absent, and 1 on a finding (the crash-* file that replays it is in BUILD_DIR).
# The seed corpus, each file prefixed with the two selector bytes of input_fuzzer.cpp: the tree's
# configuration and scenario YAML files, small files of each dataset format, a map, an MJCF scene
# and a run folder's files; with POLYGMAP (the built program) also the files of a real recording
# (`sim record`, 0.3 s of stairs_4), its `map` output and the scenario's MJCF (`sim mjcf`).
# POLYGMAP_FUZZ_TARGET=k (0 YAML, 1 camera.yaml, 2 dataset file, 3 map, 4 scenario / MJCF, 5 run
# folder) fuzzes one reader alone.
set -eu
SRC=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=${1:-/tmp/polygmap-input-fuzz}
SECS=${2:-20}
POLYGMAP=${3:-}
CXX=${CLANGXX:-clang++}
if ! command -v "$CXX" >/dev/null 2>&1; then
  echo "run_fuzzer.sh: $CXX not found, skipping"
  exit 0
fi
mkdir -p "$OUT/corpus" "$OUT/obj"
# One object per source, through ccache when there is one (the CI reruns hit its cache; from one
# working directory, which -g puts in the objects and ccache in its key), then the link.
cd "$OUT"
CC_WRAP=$(command -v ccache || true)
FLAGS="-std=c++20 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
OBJS=""
for src in "$SRC/tests/io/fuzz/input_fuzzer.cpp" "$SRC/io/input_file.cpp" "$SRC/io/dataset.cpp" "$SRC/io/png16.cpp" \
           "$SRC/io/plan_json.cpp" "$SRC/io/kuavo_targets.cpp" "$SRC/io/atomic_file.cpp" "$SRC"/src/core/*.cpp "$SRC"/src/mapping/*.cpp \
           "$SRC"/src/foothold/*.cpp "$SRC"/src/planning/*.cpp "$SRC/io/config.cpp" "$SRC/sim/scenario.cpp" \
           "$SRC/sim/scene.cpp" "$SRC/sim/stair_scene.cpp" "$SRC/sim/scene_import.cpp" "$SRC/sim/mujoco_world.cpp" \
           "$SRC/apps/cmd_report.cpp"; do
  obj="$OUT/obj/$(echo "${src#$SRC/}" | tr / _).o"
  $CC_WRAP "$CXX" $FLAGS -I"$SRC" -I"$SRC/include" -I/usr/include/eigen3 -I/usr/include/opencv4 -c "$src" -o "$obj"
  OBJS="$OBJS $obj"
done
"$CXX" -fsanitize=fuzzer,address,undefined $OBJS \
  -lmujoco -lpolyclipping -lyaml-cpp -lpng16 -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -o "$OUT/input_fuzzer"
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
printf '\004\001<mujoco model="step"><worldbody><geom name="floor" type="plane" size="3 3 0.1"/><geom name="tread_1" type="box" pos="0.14 0 0.065" size="0.14 0.5 0.065"/></worldbody></mujoco>\n' > "$OUT/corpus/mjcf"
for f in "$SRC"/scenarios/*.yaml; do seed '\004\000' "$f" "scenario_$(basename "$f")"; done
printf '\005\000{"polygmap_version": "0", "scenario": "stairs_4", "scenario_path": "scenarios/stairs_4.yaml", "gait": "DS", "robot": "kinematic", "success": true, "fall": false, "safe_stop": false, "reason": "", "metrics": {"steps": 8, "e_m_mm": 1.2, "min_support": 0.9}}' > "$OUT/corpus/run_json"
printf '\005\001{"cases": [{"index": 0, "seed": 1, "gait": "DS", "state": "finished"}], "summary": {"n": 1}}' > "$OUT/corpus/suite_json"
if [ -n "$POLYGMAP" ] && [ -x "$POLYGMAP" ]; then
  REC="$OUT/recording"
  rm -rf "$REC"
  mkdir -p "$REC"
  if "$POLYGMAP" sim record --scenario stairs_4 --out "$REC/ds" --duration 0.3 >/dev/null 2>&1 &&
     "$POLYGMAP" map --dataset "$REC/ds" --out "$REC/map" >/dev/null 2>&1; then
    i=0
    for f in depth.txt groundtruth.txt base_groundtruth.txt treads.json imu.csv joints.csv contacts.csv lio.csv; do
      { printf "\002\\$(printf %03o $i)"; head -c 16000 "$REC/ds/$f"; } > "$OUT/corpus/rec_$f"
      i=$((i + 1))
    done
    seed '\001\000' "$REC/ds/camera.yaml" rec_camera
    seed '\003\000' "$REC/map/map.json" rec_map
    seed '\005\002' "$REC/map/map.json" rec_run_map
    seed '\005\004' "$REC/map/footholds.json" rec_run_footholds
  fi
  "$POLYGMAP" sim mjcf --scenario stairs_4 > "$REC/scene.xml" 2>/dev/null && seed '\004\001' "$REC/scene.xml" rec_mjcf
fi
cd "$OUT"
exec "$OUT/input_fuzzer" -seed=1 -max_total_time="$SECS" -max_len=20000 -rss_limit_mb=1024 "$OUT/corpus"
