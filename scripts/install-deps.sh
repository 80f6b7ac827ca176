#!/usr/bin/env bash
# Installs every build and test dependency of seedlab from Debian 12's packages.
# Idempotent: packages already present are left alone. Run as root.
# Usage: scripts/install-deps.sh [--with-peers]
#   liggghts + openmpi-bin are default packages (the --engine liggghts tests run them);
#   --with-peers is kept for old scripts and adds nothing more.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libbullet-dev libosmesa6-dev libpng-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev catch2
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libfmt-dev libspdlog-dev
  libboost-math-dev libsqlite3-dev libcairo2-dev fonts-dejavu-core
  ffmpeg sqlite3 python3
  liggghts openmpi-bin
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=300 update -qq
$SUDO apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends "${missing[@]}"
