#!/usr/bin/env bash
# Installs what the project needs from Debian 12's packages, only what is missing.
# Extra package names as arguments are installed the same way (scripts/fuzz.sh uses that).
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config git time
      libeigen3-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
      libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libbox2d-dev libboost-math-dev libhwy-dev
      python3 python3-matplotlib python3-numpy python3-scipy python3-vtk9 ffmpeg parallel "$@")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
