#!/usr/bin/env bash
# The whole test suite, as the README's second command and CI run it:
#   1. a Release build (GCC) and every test, including the parity tests
#      against ../shared/official and the device-capture tests;
#   2. a Clang build with AddressSanitizer and UndefinedBehaviorSanitizer,
#      which also builds the libFuzzer targets, and every C++ test again,
#      plus a short run of each fuzzer;
#   3. an aarch64 cross build tested under QEMU (tests/run_aarch64.sh).
# Set DEIXIS_WERROR=ON to make warnings errors (CI does).
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${DEIXIS_WERROR:-OFF}"
jobs="${DEIXIS_JOBS:-2}"

packages=(cmake make ninja-build g++ clang libclang-rt-dev pkg-config libeigen3-dev nlohmann-json3-dev catch2
          libbenchmark-dev libhidapi-dev libusb-1.0-0-dev zlib1g-dev python3 python3-torch python3-numpy
          python3-scipy nodejs chromium mono-mcs mono-runtime libsodium-dev libenet-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Debian's npm, unless a nodejs that carries its own npm (NodeSource's conflicts with the package) is there.
command -v npm > /dev/null || missing+=(npm)
if ((${#missing[@]})); then
  echo "== installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi

# Ninja for every pass: it keeps both cores compiling across targets (make
# waits at each library's link), and its .ninja_log gives each step's time.
generator=()
[ -f build/CMakeCache.txt ] || generator=(-G Ninja)
echo "== release build (gcc)"
# The benchmark programs are not built here: no test runs them, and their
# compile (about 4 CPU-minutes) is what the aarch64 pass needed of CI's
# budget. They are built by default elsewhere (DEIXIS_BUILD_BENCH=ON) and
# their figures are in bench/README.md.
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DDEIXIS_BUILD_DEVICES=ON -DDEIXIS_BUILD_BENCH=OFF -DDEIXIS_SANITIZE=OFF -DDEIXIS_FUZZ=OFF -DDEIXIS_WERROR="$werror" > /dev/null
cmake --build build -j"$jobs"
# Label "performance": frame-rate checks that only mean something on a quiet
# machine (viewer/README.md); run them with ctest -L performance.
ctest --test-dir build -j"$jobs" --output-on-failure -LE performance

echo "== sanitizer build (clang, address + undefined, fuzzers)"
# Line tables are all a sanitizer report needs (file:line in every frame);
# full debug info only makes the compile and the links of this pass slower.
generator=()
[ -f build-sanitize/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build-sanitize "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DDEIXIS_SANITIZE=ON -DDEIXIS_FUZZ=ON -DDEIXIS_BUILD_DEVICES=ON -DDEIXIS_BUILD_BENCH=OFF -DDEIXIS_WERROR="$werror" > /dev/null
cmake --build build-sanitize -j"$jobs"
# Left to the first pass, as they run no C++ of ours that the sanitizers
# would check beyond what the other tests run: the Python training and export
# tests; the install test (it builds a consumer against the installed
# package); the browser test of the viewer (Chromium and JavaScript; the
# report writer's C++ is tested by viewer_report_test and
# viewer_make_report_test here).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize -j"$jobs" --output-on-failure -LE performance \
    -E '^(training_.*|weights_export_test|install_find_package|viewer_browser_test)$'

# The aarch64 pass (issue 17): a cross build of what a headset runs and the
# tests of the engine, weights, IK, pipeline and C API, run under QEMU, and
# whole sessions against this pass's build/cli/deixis (cmake/README-aarch64.md).
echo "== aarch64 cross build, tests under qemu-aarch64 (tests/run_aarch64.sh)"
DEIXIS_HOST_BUILD=build bash tests/run_aarch64.sh
