#!/usr/bin/env bash
# Bounded libFuzzer run of the module's file parsers (Testing/Fuzzing): builds the fuzz targets with clang,
# replays the regression inputs (Testing/Fuzzing/Regression), then fuzzes each target for SMSM_FUZZ_SECONDS
# (default 60) from a seed corpus with a fixed seed (SMSM_FUZZ_SEED, default 1), so the CI run is bounded and
# reproducible. Any crash, sanitizer report, leak, time-out (> 10 s for one input) or out-of-memory (> 2 GB; the
# model reader > 512 MB, peak or in one allocation)
# fails the stage, a new find as much as a regression replay; the input that caused it is kept in
# BUILD_DIR/artifacts. SMSM_FUZZ_STRICT=0 reports new finds without failing (for exploring with other seeds).
# Usage: bash .ci/fuzz.sh [BUILD_DIR]   (default: build-fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
build_dir=${1:-build-fuzz}
seconds=${SMSM_FUZZ_SECONDS:-60}
stage_start=$(date +%s)

missing=()
for p in clang libclang-rt-14-dev cmake ninja-build; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

mkdir -p "$build_dir"
cmake -S Testing/Fuzzing -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang >"$build_dir/configure.log" 2>&1 || {
  cat "$build_dir/configure.log"
  exit 1
}
cmake --build "$build_dir" -j "$(nproc)"
build_end=$(date +%s)

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:suppressions=$src/.ci/asan.supp"
export LSAN_OPTIONS="suppressions=$src/.ci/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$src/.ci/ubsan.supp"
export TMPDIR=${TMPDIR:-/tmp}

# Seed corpora: model files written at build time by smsmFuzzSeeds with the library's writer (it fails when
# one does not read back), the committed seeds (Testing/Fuzzing/Seeds: the same model also in VTK's other
# encodings, which the reader refuses; text transforms; landmark files); the regression inputs join the corpora
# so the fuzzer starts from every input that once broke something.
corpus=$build_dir/corpus
rm -rf "$corpus" "$build_dir/artifacts"
mkdir -p "$corpus/model" "$corpus/transform" "$corpus/landmarks" "$corpus/image" "$build_dir/artifacts"
cp Testing/Fuzzing/Seeds/model/* "$corpus/model/"
"$build_dir/smsmFuzzSeeds" "$corpus/model"
cp Testing/Fuzzing/Seeds/transforms/* "$corpus/transform/"
cp Testing/Fuzzing/Seeds/landmarks/* "$corpus/landmarks/"
# Image input seeds (NIfTI headers in both byte orders and NIfTI-2, .nii, .nii.gz, NRRD, MetaImage): written at
# run time by smsmImageFuzzSeeds, which fails when a good seed does not pass the checks.
"$build_dir/smsmImageFuzzSeeds" "$corpus/image"

declare -A regression=([smsmModelFileFuzzer]=model [smsmTransformFileFuzzer]=transform [smsmLandmarkFileFuzzer]=landmarks
  [smsmImageHeaderFuzzer]=image)
declare -A max_len=([smsmModelFileFuzzer]=16384 [smsmTransformFileFuzzer]=2048 [smsmLandmarkFileFuzzer]=2048
  [smsmImageHeaderFuzzer]=4096)
# The image input checks are small (about 1,400 inputs/s instrumented, each writing a file): 30 s
# (SMSM_FUZZ_IMAGE_SECONDS) keep the stage, build included, within a minute of what it was.
declare -A target_seconds=([smsmImageHeaderFuzzer]=${SMSM_FUZZ_IMAGE_SECONDS:-30})
# Memory per input: a model file of at most 16 kB (max_len) needs a few MB; 512 MB (peak RSS and any single
# allocation) makes a memory bomb of the model reader (a compression header or placement image that declares far
# more than the file holds) fail the run.
declare -A rss_limit=([smsmModelFileFuzzer]=512)
failed=()
for target in smsmModelFileFuzzer smsmTransformFileFuzzer smsmLandmarkFileFuzzer smsmImageHeaderFuzzer; do
  exe=$build_dir/$target
  if [ ! -x "$exe" ]; then
    echo "fuzz: $target was not built"
    failed+=("$target (not built)")
    continue
  fi
  if [ "$target" = smsmTransformFileFuzzer ] && [ "${SMSM_FUZZ_TRANSFORMS:-0}" != 1 ]; then
    # ITK 5.2's own text transform reader crashes on malformed parameter lines within seconds of fuzzing
    # (Testing/Fuzzing/ITKDefects): fuzzing it here would only re-find that. Replay the regression inputs only;
    # fuzz it with SMSM_FUZZ_TRANSFORMS=1, or point the target at the module's own validating reader.
    inputs=(Testing/Fuzzing/Regression/transform/*)
    if [ -e "${inputs[0]}" ] && ! "$exe" -timeout=10 -rss_limit_mb=2048 "${inputs[@]}" >"$build_dir/$target.regression.log" 2>&1; then
      tail -n 60 "$build_dir/$target.regression.log"
      failed+=("$target (regression)")
    fi
    echo "--- $target: replayed ${#inputs[@]} regression inputs; not fuzzed (ITK defect, see Testing/Fuzzing/ITKDefects)"
    continue
  fi
  kind=${regression[$target]}
  inputs=(Testing/Fuzzing/Regression/"$kind"/*)
  if [ -e "${inputs[0]}" ]; then
    echo "--- $target: replaying ${#inputs[@]} regression inputs"
    if ! "$exe" -timeout=10 -rss_limit_mb=2048 "${inputs[@]}" >"$build_dir/$target.regression.log" 2>&1; then
      tail -n 60 "$build_dir/$target.regression.log"
      failed+=("$target (regression)")
      continue
    fi
    cp "${inputs[@]}" "$corpus/$kind/"
  fi
  target_time=${target_seconds[$target]:-$seconds}
  echo "--- $target: fuzzing for $target_time s"
  # A fixed seed (SMSM_FUZZ_SEED, default 1) makes the CI run reproducible; set another one to explore further.
  rss=${rss_limit[$target]:-2048}
  if ! "$exe" -seed="${SMSM_FUZZ_SEED:-1}" -max_total_time="$target_time" -timeout=10 -rss_limit_mb="$rss" \
    -malloc_limit_mb="$rss" -max_len="${max_len[$target]}" \
    -print_final_stats=1 -artifact_prefix="$build_dir/artifacts/$target-" "$corpus/$kind" \
    >"$build_dir/$target.log" 2>&1; then
    tail -n 80 "$build_dir/$target.log"
    ls -l "$build_dir/artifacts"
    # Regression replays above always fail the stage; a new find does too unless SMSM_FUZZ_STRICT=0.
    if [ "${SMSM_FUZZ_STRICT:-1}" = "1" ]; then
      failed+=("$target")
    else
      echo "fuzz: $target found a new crashing input (kept in $build_dir/artifacts); not fatal with SMSM_FUZZ_STRICT=0"
    fi
  else
    grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|cov: .* ft: " "$build_dir/$target.log" | tail -n 3
  fi
done
end=$(date +%s)
echo "fuzz: build $((build_end - stage_start)) s, fuzzing $((end - build_end)) s"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}; add the input from $build_dir/artifacts to Testing/Fuzzing/Regression/ once fixed"
  exit 1
fi
echo "fuzz: no crash, leak, time-out or sanitizer report"
