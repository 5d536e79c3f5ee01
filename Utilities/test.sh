#!/usr/bin/env bash
# Builds the module (installing what is missing) and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash Utilities/setup.sh build
ctest --test-dir build -j "$(nproc)" --output-on-failure --timeout 900
