#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer (GCC, Debian's libasan8/libubsan1) on a fast subset of the tests.
# Usage: bash .ci/sanitizers.sh [BUILD_DIR]   (default: build-asan)
# Any sanitizer report (memory error, leak, undefined behaviour) stops the test and fails the stage.
# ITK and VTK come from Debian and are not instrumented: only the module's own code is checked.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
build_dir=${1:-build-asan}
case "$build_dir" in /*) ;; *) build_dir=$src/$build_dir ;; esac
stage_start=$(date +%s)

# The sanitizer runtimes normally come with g++ 12; install them when missing (CI runs as root).
missing=()
for p in libasan8 libubsan1 g++; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The fast subset. Each entry is a GoogleTest file name (without .cxx); entries whose file does not exist (yet)
# are skipped with a note. Chosen because together they run every hand-written data structure and parser of
# the module (the model and its Validate/Append/Anchor, the spatial hash, the .vtp reader/writer and its fuzz
# regression inputs, the generation filters: region marking and its exact convex hull, thinning, Delaunay springs, surface mesh and its
# quadric simplification, the line-scan and zeroed-buffer helpers, the concurrent step runner, assembly, the
# registration dynamics and the voxeliser on balls) on small grids in a few seconds each even when instrumented (the registration ball tests
# about 10 s). Left out: the phantom registration and whole-pipeline tests (minutes under ASan; the same code
# paths are reached by the ball tests) and the command-line tests (they start many processes).
# itkSMSMSegmentationMetricsGTest is in: ITK 5.2's own
# BinaryContourImageFilter (used by SignedMaurerDistanceMapImageFilter) builds a neighbourhood iterator over an
# image without a buffer, and UBSan reports that ITK header code ("applying non-zero offset to null pointer" in
# itkConstNeighborhoodIterator.hxx:705 and itkConstShapedNeighborhoodIterator.hxx:82); pointer-overflow is made
# recoverable below and suppressed for those two ITK files only (.ci/ubsan.supp). Any other report still halts.
subset=(
  itkStableMassSpringModelGTest
  itkSMSMPointLocatorGTest
  itkStableMassSpringModelFileIOGTest
  itkSMSMFuzzRegressionGTest
  itkSMSMLandmarkFileGTest
  itkSMSMSegmentationMetricsGTest
  itkRegionMarkingFilterGTest
  itkSensorCentroidThinningFilterGTest
  itkDelaunaySpringFilterGTest
  itkSurfaceSensorMeshFilterGTest
  itkSMSMQuadricSimplificationGTest
  itkSMSMImageBufferGTest
  itkModelAssemblyFilterGTest
  itkSMSMVoxelizeSurfaceGTest
  itkSMSMRegistrationFilterGTest
)
targets=()
for t in "${subset[@]}"; do
  if compgen -G "Modules/*/test/$t.cxx" >/dev/null; then
    targets+=("$t")
  else
    echo "sanitizers: $t.cxx does not exist, skipped"
  fi
done
if [ ${#targets[@]} -eq 0 ]; then
  echo "sanitizers: none of the listed tests exists; nothing to check"
  exit 1
fi

# -O1 keeps the instrumented code reasonably fast; -g1 (line tables only) is enough for symbolised stacks and
# keeps the CGAL translation units' compile time and memory down. The Python package is left out: an instrumented
# extension module would need the ASan runtime preloaded into the (uninstrumented) interpreter.
mkdir -p "$build_dir"
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -fsanitize-recover=pointer-overflow"
cmake -S "$src" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
  -DCMAKE_C_FLAGS_DEBUG="-O1 -g1" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DCMAKE_SHARED_LINKER_FLAGS="$san" -DSMSM_BUILD_EXAMPLES=OFF -DSMSM_BUILD_BENCHMARKS=OFF -DSMSM_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_COMPILER=g++ -DCMAKE_C_COMPILER=gcc >"$build_dir/configure.log" 2>&1 ||
  {
    cat "$build_dir/configure.log"
    exit 1
  }
# gtest_discover_tests runs each new executable once after linking: that run is instrumented too.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export ASAN_OPTIONS="$ASAN_OPTIONS:check_initialization_order=1:suppressions=$src/.ci/asan.supp"
export LSAN_OPTIONS="suppressions=$src/.ci/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$src/.ci/ubsan.supp"
cmake --build "$build_dir" -j "$(nproc)" --target "${targets[@]}"
build_end=$(date +%s)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=()
for t in "${targets[@]}"; do
  exe=$(find "$build_dir" -name "$t" -type f -perm -u+x | head -n 1)
  echo "--- $t"
  if ! (cd "$work" && "$exe" --gtest_brief=1 >"$work/$t.log" 2>&1); then
    tail -n 80 "$work/$t.log"
    failed+=("$t")
  else
    grep -E "^\[  (PASSED|SKIPPED) " "$work/$t.log" || true
  fi
done
end=$(date +%s)
echo "sanitizers: build $((build_end - stage_start)) s, tests $((end - build_end)) s, ${#targets[@]} executables"
if [ ${#failed[@]} -gt 0 ]; then
  echo "sanitizers: FAILED: ${failed[*]}"
  exit 1
fi
echo "sanitizers: no AddressSanitizer, LeakSanitizer or UndefinedBehaviorSanitizer report"
