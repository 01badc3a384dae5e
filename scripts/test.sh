#!/usr/bin/env bash
# Second command of the README: install, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
# Serially: each test already uses every core through OpenMP, and two threaded tests sharing
# two cores slow each other down many times over (spinning barriers).
ctest --output-on-failure --timeout 900
