#!/usr/bin/env bash
# Install what the project needs from Debian 12's packages, only what is missing.
set -euo pipefail
PKGS=(cmake g++ make pkg-config
      libopencv-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev liberfa-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib  # the Python module, its tests, its plot
      gstreamer1.0-plugins-base ffmpeg  # live-input tests: videotestsrc, a loopback UDP sender
      nodejs  # the MAVLink tests' independent peer (node-mavlink, from the npm registry)
      clang-format clang-tidy  # CI's style and function-size checks
      clang libclang-rt-14-dev)  # the sanitizer build and libFuzzer (make test-sanitize, make fuzz)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  if [ -n "$SUDO" ] && ! command -v sudo >/dev/null; then
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm: Debian's package, unless the installed nodejs brings its own (NodeSource's does, and
# conflicts with Debian's npm).
if ! command -v npm > /dev/null; then
  $SUDO apt-get install -y -qq --no-install-recommends npm ||
    echo "setup: cannot install npm; the MAVLink interoperability test will be skipped" >&2
fi
# node-mavlink, pinned in tests/mavlink/package.json, into tests/mavlink/node_modules (ignored by
# git). Without the registry the MAVLink interoperability test says it is skipped.
MAVLINK_DIR="$(dirname "$0")/../tests/mavlink"
if [ ! -d "$MAVLINK_DIR/node_modules/node-mavlink" ]; then
  echo "setup: npm install node-mavlink (tests/mavlink)"
  command -v npm > /dev/null && (cd "$MAVLINK_DIR" && npm install --no-audit --no-fund --loglevel=error --no-package-lock) ||
    echo "setup: npm install failed; the MAVLink interoperability test will be skipped" >&2
fi
