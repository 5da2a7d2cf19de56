#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything in Release with warnings
# as errors, checks the formatting, and runs every test (ctest). Benchmarks are built, not run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=${PDSFEM_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DPDSFEM_WERROR=ON -DPDSFEM_MPI=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
bash scripts/check-format.sh
cd "$build"
ctest --output-on-failure -j"$(nproc)" --timeout 900
