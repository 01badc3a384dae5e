#!/usr/bin/env bash
# Installs every Debian package wheatdem needs to build, test and benchmark.
# Idempotent: packages already present are left as they are. Needs root (or sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libtomlplusplus-dev   # scenario files (TOML)
  libcli11-dev          # command line
  libfmt-dev            # formatting
  libeigen3-dev         # small dense linear algebra (inertia tensors, eigen-decomposition)
  libgtest-dev googletest
  libbenchmark-dev      # Google Benchmark micro-benchmarks
  libomp-dev            # OpenMP runtime headers (GCC's libgomp ships with g++)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
