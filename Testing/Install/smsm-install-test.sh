#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, moves the prefix elsewhere (so nothing can refer to the first
# place or to the build tree), and runs what a user runs from there: `smsm --version`, a tiny phantom, generate
# and segment (every image read goes through the installed smsm-image-reader), and `import smsm` with a generate
# and a segment from the installed Python package (when it was built).
# Usage: smsm-install-test.sh BUILD_DIR WORK_DIR [PYTHON]
set -euo pipefail
build=$1
work=$2
python=${3:-}
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/moved"
prefix=$work/moved
# Nothing but the installed files: no library path, no reader named by the environment.
unset LD_LIBRARY_PATH SMSM_IMAGE_READER PYTHONPATH
cd "$work"

fail() {
  echo "smsm-install-test: $*" >&2
  exit 1
}

"$prefix/bin/smsm" --version | grep -q "^smsm " || fail "the installed smsm --version does not print its version"
# The libraries the installed program loads (the module's and the application's) are the installed ones.
for library in libStableMassSpringModels libSMSMApplication; do
  ldd "$prefix/bin/smsm" | grep "$library" | grep -q "$prefix/" ||
    fail "the installed smsm does not load the installed $library: $(ldd "$prefix/bin/smsm" | grep -E 'StableMass|SMSM')"
done
[ -x "$prefix/libexec/smsm-image-reader" ] || fail "no installed smsm-image-reader in $prefix/libexec"

"$prefix/bin/smsm" --quiet phantom lv -o sample --size 32 --spacing 3
"$prefix/bin/smsm" --quiet generate sample/segmentation.nii.gz --image sample/image.nii.gz -o model.vtp
"$prefix/bin/smsm" --quiet segment model.vtp sample/image.nii.gz -o result.nii.gz --placement rest --iterations 20
"$prefix/bin/smsm" --json evaluate sample/segmentation.nii.gz result.nii.gz >evaluate.json
grep -q '"dice"' evaluate.json || fail "the installed smsm evaluate printed no Dice: $(cat evaluate.json)"

if [ -n "$python" ]; then
  site=$(ls -d "$prefix"/lib/python3*/*-packages 2>/dev/null | head -n 1 || true)
  if [ -n "$site" ] && [ -f "$site/smsm/__init__.py" ]; then
    PYTHONPATH=$site "$python" - "$prefix" <<'PYTHON'
import sys

import smsm

prefix = sys.argv[1]
assert smsm.__file__.startswith(prefix), smsm.__file__
model = smsm.generate("sample/segmentation.nii.gz", "sample/image.nii.gz")
result = smsm.segment(model, "sample/image.nii.gz", placement="rest", iterations=20)
with open("/proc/self/maps") as maps:
    libraries = [line.split()[-1] for line in maps if "libStableMassSpringModels" in line or "libSMSMApplication" in line]
assert {"libStableMassSpringModels", "libSMSMApplication"} <= {path.split("/")[-1].split(".")[0] for path in libraries}, libraries
assert all(path.startswith(prefix) for path in libraries), libraries
print("installed smsm", smsm.__version__, "from", prefix, ":", model.info()["sensors"], "sensors,",
      result.iterations, "iterations")
PYTHON
  fi
fi
# A downstream project without the C language is told what to declare (not FindHDF5's "Unknown extension .c").
mkdir -p downstream-cxx-only
printf 'cmake_minimum_required(VERSION 3.16.3)\nproject(x CXX)\nfind_package(StableMassSpringModels REQUIRED)\n' \
  >downstream-cxx-only/CMakeLists.txt
if cmake -S downstream-cxx-only -B downstream-cxx-only/build -DCMAKE_PREFIX_PATH="$prefix" >downstream.log 2>&1; then
  fail "a downstream project(x CXX) configured, but the package needs C"
fi
tr '\n' ' ' <downstream.log | grep -q "project(NAME *LANGUAGES *C *CXX)" ||
  fail "a downstream project(x CXX) fails without saying what to declare: $(cat downstream.log)"
echo "smsm-install-test: the install in $prefix works"
