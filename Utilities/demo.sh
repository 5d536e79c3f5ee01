#!/usr/bin/env bash
# The main job on the built-in example: builds the module (installing what is missing), then makes a sample
# ventricle phantom and a different "patient", generates the model and segments the patient.
# Usage: bash Utilities/demo.sh [OUTPUT_DIR] [smsm demo options...]   (default OUTPUT_DIR: smsm-demo)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-smsm-demo}
shift || true
bash Utilities/setup.sh build >/dev/null
./build/Modules/smsm demo -o "$out" "$@"
