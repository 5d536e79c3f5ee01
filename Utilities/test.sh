#!/usr/bin/env bash
# Builds the module (installing what is missing) and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
# The report's browser test needs Debian's chromium (a test dependency only: setup.sh does not install it).
if ! command -v chromium >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends chromium >/dev/null ||
    echo "test.sh: chromium could not be installed: the report's browser test will be skipped"
fi
bash Utilities/setup.sh build
ctest --test-dir build -j "$(nproc)" --output-on-failure --timeout 900
