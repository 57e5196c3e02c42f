#!/usr/bin/env bash
# Install what the project needs from Debian 12's packages, only what is missing.
set -euo pipefail
PKGS=(cmake g++ make pkg-config
      libopencv-dev libeigen3-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
      libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev liberfa-dev)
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
