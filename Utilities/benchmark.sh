#!/usr/bin/env bash
# The benchmark suite, one command: builds the benchmark programs, runs them (model generation at 64^3 to 512^3
# with its peers, one process per case and size so the memory peak is per size; registration speed; the ITK
# segmentation peers) and writes Documentation/benchmarks/results.md, results.csv and time-vs-size.png.
#
# Usage: bash Utilities/benchmark.sh [BUILD_DIR] [--mesh3] [--sizes "64 128 256 512"] [--repeats R]
#        bash Utilities/benchmark.sh --real [--smsm PATH] [--labels "1 3 4 37 45 147 153 196"] [BUILD_DIR]
#        bash Utilities/benchmark.sh --placement [--smsm PATH] [BUILD_DIR]
#        bash Utilities/benchmark.sh --skull [--smsm PATH] [--no-scaling] [BUILD_DIR]
#   BUILD_DIR   build directory (default: build-bench; with --real: build); configured here when needed
#   --mesh3     also build and run the CGAL Mesh_3 peer (-DSMSM_BENCHMARK_MESH3=ON; ~3 GB of compiler memory)
#   --sizes     grid sizes (voxels per axis) of the scaling study
#   --repeats   runs per measurement below 256^3 (default 5; 3 from 256^3 on; the peers run once from 512^3 on)
#   --real      instead: the real-MRI benchmark (Utilities/real-mri.py: INIA19 mirror protocol, ours and elastix)
#               -> Documentation/benchmarks/real-mri.md, real-mri.csv, real-mri/*.png; needs mricron-data, elastix,
#               python3-numpy, python3-nibabel; builds only the smsm target when there is no smsm program; with the
#               moved protocol (issue 19: the target moved 15 degrees and 20 mm, automatic placement, next to
#               elastix's affine stage on the same pair)
#   --placement instead: automatic placement on moved phantoms (Utilities/placement-benchmark.py: capture range,
#               Dice next to the true transform, time) -> Documentation/benchmarks/placement.md
#   --skull     instead: the skull CT with the defaults (Utilities/skull-ct-benchmark.py: Debian's
#               invesalius-examples, bone at 300 HU as the sample, a moved copy as the target; generate and
#               segment times, peak memory, Dice, and the growth exponent of segmentation time against the
#               number of masses at four model sizes) -> Documentation/benchmarks/skull-ct.md; skipped (exit 77)
#               without the package; --no-scaling measures only the defaults
#   --smsm      (--real, --placement, --skull) the smsm program to measure (default: BUILD_DIR's smsm, bin/ or Modules/)
#   --labels    (--real) the labels L to run (default: the eight of issue 16)
# Installs nothing beyond what Utilities/setup.sh installs (it runs setup.sh when one of those packages is missing).
# Not run by CI or ctest: it takes minutes, and its times depend on the machine's load.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

build_dir=build-bench
mesh3=""
sizes="64 128 256 512"
repeats=5
real=""
smsm=""
labels=""
build_dir_given=""
skull_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --mesh3) mesh3=ON ;;
    --sizes) sizes=$2; shift ;;
    --repeats) repeats=$2; shift ;;
    --real) real=1 ;;
    --placement) real=placement ;;
    --skull) real=skull ;;
    --no-scaling) skull_args+=(--no-scaling) ;;
    --smsm) smsm=$2; shift ;;
    --labels) labels=$2; shift ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) build_dir=$1; build_dir_given=1 ;;
  esac
  shift
done
[ -n "$real" ] && [ -z "$build_dir_given" ] && build_dir=build
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
out="$root/Documentation/benchmarks"

# The real-MRI benchmark: only an smsm program is needed (built here, only that target, when there is none).
if [ -n "$real" ]; then
  missing=()
  needed="mricron-data elastix python3-numpy python3-nibabel"
  [ "$real" = skull ] && needed="invesalius-examples python3-numpy python3-nibabel"
  for p in $needed; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "Missing Debian packages: ${missing[*]} (install them: sudo apt-get install ${missing[*]}," \
      "or run Utilities/setup.sh)." >&2
  fi
  if [ -z "$smsm" ]; then
    for candidate in "$build_dir/bin/smsm" "$build_dir/Modules/smsm"; do
      [ -x "$candidate" ] && smsm=$candidate && break
    done
    if [ -z "$smsm" ] && [ -d "$build_dir" ]; then
      smsm=$(find "$build_dir" -name smsm -type f -perm -u+x | head -n 1)
    fi
    if [ -z "$smsm" ]; then
      mkdir -p "$build_dir"
      echo "No smsm program in $build_dir: building the smsm target (Utilities/setup.sh's configure) ..."
      # shellcheck disable=SC2086
      cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${SMSM_CMAKE_OPTIONS:-} \
        > "$build_dir/smsm-configure.log" 2>&1 || { cat "$build_dir/smsm-configure.log"; exit 1; }
      cmake --build "$build_dir" -j "$(nproc)" --target smsm
      smsm=$(find "$build_dir" -name smsm -type f -perm -u+x | head -n 1)
    fi
  fi
  python=python3
  /usr/bin/python3 -c "import numpy, nibabel" 2>/dev/null && python=/usr/bin/python3
  if [ "$real" = skull ]; then
    exec "$python" Utilities/skull-ct-benchmark.py --smsm "$smsm" --out "$out" --work "$build_dir/skull-ct" \
      --label "commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)" ${skull_args[@]+"${skull_args[@]}"}
  fi
  if [ "$real" = placement ]; then
    exec "$python" Utilities/placement-benchmark.py --smsm "$smsm" --out "$out" --work "$build_dir/placement-benchmark"
  fi
  real_args=(--smsm "$smsm" --out "$out" --work "$build_dir/real-mri")
  [ -n "$labels" ] && real_args+=(--labels "$labels")
  exec "$python" Utilities/real-mri.py "${real_args[@]}"
fi
mkdir -p "$out" "$build_dir"

# 1. Build (only the benchmark targets).
missing=0
for p in cmake ninja-build g++ libinsighttoolkit5-dev libvtk9-dev libcgal-dev libeigen3-dev libcli11-dev \
  libgtest-dev libbenchmark-dev xvfb xauth; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing=1
done
if [ "$missing" -eq 1 ]; then
  echo "Some packages of Utilities/setup.sh are missing: running it first."
  bash Utilities/setup.sh "$build_dir"
fi
cmake_args=(-S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSMSM_BUILD_BENCHMARKS=ON)
[ -n "$mesh3" ] && cmake_args+=(-DSMSM_BENCHMARK_MESH3=ON)
cmake "${cmake_args[@]}" > "$build_dir/benchmark-configure.log" 2>&1 ||
  { cat "$build_dir/benchmark-configure.log"; exit 1; }
echo "Building the benchmark programs in $build_dir ..."
cmake --build "$build_dir" -j "$(nproc)" --target StableMassSpringModels smsmBenchmarkPlot
# The suite's translation units are heavy (the Mesh_3 one alone needs ~3 GB): build them one at a time.
cmake --build "$build_dir" -j 1 --target smsmSuiteBenchmark
bench="$build_dir/Testing/Benchmarks/smsmSuiteBenchmark"
plotter="$build_dir/Testing/Benchmarks/smsmBenchmarkPlot"

# 2. Run: one child process per preset and size.
raw="$build_dir/benchmark-raw.csv"
log="$build_dir/benchmark.log"
: > "$raw"
: > "$log"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
started=$(date -u +"%Y-%m-%d %H:%M UTC")
for preset in ventricle cartilage; do
  for n in $sizes; do
    r=$repeats
    peer_r=$repeats
    # 256^3: twice the runs plus one for the generation (about 30 ms each: the median of a shared machine's
    # noisy runs needs many), the peers as at the smaller sizes; 512^3: 3 runs, the peers once.
    [ "$n" -eq 256 ] && r=$((2 * repeats + 1))
    [ "$n" -ge 512 ] && r=$((repeats < 3 ? repeats : 3)) && peer_r=1
    echo "generation $preset ${n}^3 ($r runs, peers $peer_r) ..."
    "$bench" generation --preset "$preset" --size "$n" --repeats "$r" --peer-repeats "$peer_r" >> "$raw" 2>> "$log" ||
      echo "  failed (see $log)"
  done
done
echo "segmentation (registration and ITK peers) ..."
"$bench" segmentation --repeats "$repeats" >> "$raw" 2>> "$log" || echo "  failed (see $log)"
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

# 3. Report and plot.
busy=$(awk -v c="$(nproc)" '{ if ($1 > 0.5 * c) print "busy"; else print "quiet" }' /proc/loadavg)
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
mesh3_state="not built"
grep -q "SMSM_BENCHMARK_MESH3:BOOL=ON" "$build_dir/CMakeCache.txt" && mesh3_state="built"
"$bench" report "$raw" "$out" \
  --note "Run $started on commit $commit: $cpu, $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GB, Release build, ITK default thread count." \
  --note "Machine load (1/5/15-min load average) before: $load_before; after: $load_after. The machine was $busy during the run (shared with other people's builds and tests): absolute times are noisy, compare the ratios." \
  --note "CGAL Mesh_3 peer: $mesh3_state (configure option SMSM_BENCHMARK_MESH3)."
if [ -x "$plotter" ]; then
  if [ -n "${DISPLAY:-}" ]; then
    "$plotter" "$out/plot-data.tsv" "$out/time-vs-size.png"
  elif command -v xvfb-run > /dev/null; then
    xvfb-run -a -s "-screen 0 1600x1000x24" "$plotter" "$out/plot-data.tsv" "$out/time-vs-size.png"
  else
    echo "No X display and no xvfb-run (install xvfb, see Utilities/setup.sh): plot skipped."
  fi
fi
echo "Results: $out/results.md, $out/results.csv, $out/time-vs-size.png (raw rows: $raw, log: $log)"
