#!/usr/bin/env bash
# First command of the README: install, build, and run the default job (the built-in
# "pour" scenario) into ./results/pour.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/wheatdem "$@"
