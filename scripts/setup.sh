#!/usr/bin/env bash
# Install what the project needs from Debian 12's packages, only what is missing.
set -euo pipefail
PKGS=(cmake g++ make pkg-config
      libopencv-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev liberfa-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module and its tests
      gstreamer1.0-plugins-base ffmpeg  # live-input tests: videotestsrc, a loopback UDP sender
      clang-format clang-tidy)  # CI's style and function-size checks
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
