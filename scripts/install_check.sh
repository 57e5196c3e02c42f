#!/usr/bin/env bash
# The installed package as a user meets it (run by .ci/run after the tests):
#   scripts/install_check.sh [BUILD_DIR]
# 1. `cmake --install` into a scratch prefix;
# 2. examples/consumer, a project outside the tree, built with find_package(horizon) against it,
#    and the same program built with pkg-config; both run on rendered frames and must agree
#    with each other and with the renderer's truth;
# 3. the Python module imported from the prefix;
# 4. `cpack -G DEB`, and the package's contents checked;
# 5. under add_subdirectory, no tests or benchmarks are configured (configure only).
set -euo pipefail
B=$(realpath "${1:-build}")
SRC=$(realpath "$(dirname "$0")/..")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

cmake --install "$B" --prefix "$T/prefix" > "$T/install.log"
echo "install_check: installed $(wc -l < "$B/install_manifest.txt") files into a scratch prefix"

cmake -S "$SRC/examples/consumer" -B "$T/consumer" -DCMAKE_PREFIX_PATH="$T/prefix" -DCMAKE_BUILD_TYPE=Release > "$T/consumer.log"
cmake --build "$T/consumer" -j "$(nproc)" >> "$T/consumer.log"
LIBDIR=$(find "$T/prefix" -name horizon.pc -printf '%h\n' | head -1)
# shellcheck disable=SC2046
g++ -std=c++20 -O2 "$SRC/examples/consumer/roll_pitch.cpp" -o "$T/roll_pitch_pc" \
  $(PKG_CONFIG_PATH="$LIBDIR" pkg-config --cflags --libs horizon) -Wno-deprecated-enum-enum-conversion

"$T/prefix/bin/horizon" --version
"$T/prefix/bin/horizon" simulate "$T/sim" --frames 6 --seed 3 --max-roll 40 > /dev/null
"$T/consumer/roll_pitch" "$T/sim/images" "$T/sim/camera.yaml" > "$T/cmake.csv"
"$T/roll_pitch_pc" "$T/sim/images" "$T/sim/camera.yaml" > "$T/pc.csv"
cmp "$T/cmake.csv" "$T/pc.csv" || { echo "install_check: find_package and pkg-config builds disagree" >&2; exit 1; }
python3 - "$T/cmake.csv" "$T/sim/truth.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
truth = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == len(truth) == 6, (len(rows), len(truth))
for r, t in zip(rows, truth):
    assert r["roll_deg"], f"frame {r['frame']}: no attitude ({r['reason']})"
    err = abs(float(r["roll_deg"]) - float(t["roll_deg"]))
    assert err < 0.5, f"frame {r['frame']}: roll {r['roll_deg']} against truth {t['roll_deg']}"
print(f"install_check: the consumer (find_package and pkg-config) reads {len(rows)} frames within 0.5 deg of the truth")
PY

PYDIR=$(find "$T/prefix" -name 'horizon*.so' -path '*dist-packages*' -printf '%h\n' | head -1)
if [ -n "$PYDIR" ]; then
  PYTHONPATH="$PYDIR" /usr/bin/python3 -c 'import horizon; print("install_check: Python module", horizon.__version__, "from the prefix")'
else
  echo "install_check: the build has no Python module (pybind11 missing); not checked"
fi

(cd "$B" && cpack -G DEB -B "$T/deb" > "$T/cpack.log")
DEB=$(ls "$T"/deb/*.deb)
dpkg-deb -c "$DEB" > "$T/deb.txt"
for f in ./usr/bin/horizon ./usr/include/horizon/pipeline.hpp ./usr/include/horizon/version.hpp \
         /libhorizon.a /cmake/horizon/horizonConfig.cmake /pkgconfig/horizon.pc; do
  grep -q -- "$f" "$T/deb.txt" || { echo "install_check: $(basename "$DEB") lacks $f" >&2; exit 1; }
done
echo "install_check: $(basename "$DEB") holds the CLI, headers, libraries, CMake package and .pc"

mkdir -p "$T/parent"
cat > "$T/parent/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(parent LANGUAGES CXX)
add_subdirectory("$SRC" horizon)
add_executable(app "$SRC/examples/consumer/roll_pitch.cpp")
target_link_libraries(app PRIVATE horizon::horizon horizon::io)
CMAKE
cmake -S "$T/parent" -B "$T/parent/build" > "$T/parent.log"
if [ -e "$T/parent/build/horizon/tests" ] || [ -e "$T/parent/build/horizon/bench" ]; then
  echo "install_check: add_subdirectory configured Horizon's tests or benchmarks" >&2
  exit 1
fi
echo "install_check: under add_subdirectory only the libraries and the CLI are configured"
