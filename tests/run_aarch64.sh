#!/usr/bin/env bash
# The aarch64 (64-bit ARM Linux) pass of the test suite (issue 17):
#   1. installs Debian's cross compiler, QEMU's user emulation and the :arm64
#      libraries the devices and the service link (as root, or through sudo);
#   2. cross-builds the project into build-aarch64 (Release, no sanitizer, no
#      benchmarks, no fuzzers) with cmake/toolchain-aarch64-linux-gnu.cmake;
#   3. runs, each program through qemu-aarch64, the parity tests against
#      ../shared/official, the features, engine, weights, IK, pipeline and
#      C API tests, and the session parity tests: whole sessions retargeted
#      here and by the host's own build of `deixis` (build/cli/deixis, built
#      if missing) agree (tests/aarch64/).
# Nothing here needs binfmt_misc: ctest puts qemu-aarch64 in front of each
# test program (CMAKE_CROSSCOMPILING_EMULATOR, set by the toolchain file).
# The x86-64 passes are tests/run_all.sh, which calls this script last.
# Set DEIXIS_WERROR=ON to make warnings errors (CI does); DEIXIS_JOBS as there.
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${DEIXIS_WERROR:-OFF}"
jobs="${DEIXIS_JOBS:-2}"
host_build="${DEIXIS_HOST_BUILD:-build}"
build="${DEIXIS_AARCH64_BUILD:-build-aarch64}"
started=$SECONDS

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "== adding the arm64 architecture to dpkg (for the :arm64 libraries)"
  $sudo dpkg --add-architecture arm64
  need_update=1
fi
packages=(cmake make ninja-build g++ pkg-config libeigen3-dev nlohmann-json3-dev catch2 python3 python3-torch python3-numpy
          g++-aarch64-linux-gnu qemu-user
          libhidapi-dev:arm64 libusb-1.0-0-dev:arm64 zlib1g-dev:arm64 libsodium-dev:arm64 libenet-dev:arm64
          libhidapi-dev libusb-1.0-0-dev zlib1g-dev libsodium-dev libenet-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "== installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
elif [ -n "${need_update:-}" ]; then
  $sudo apt-get update -qq
fi

# The reference of the session parity tests: the host's own deixis.
if [ ! -f "$host_build/CMakeCache.txt" ]; then
  echo "== host build of deixis (the reference of the aarch64 session tests)"
  cmake -S . -B "$host_build" -DCMAKE_BUILD_TYPE=Release -DDEIXIS_WERROR="$werror" > /dev/null
fi
cmake --build "$host_build" -j"$jobs" --target deixis > /dev/null

echo "== aarch64 cross build (g++-aarch64-linux-gnu, Release)"
# Ninja: the Makefile generator builds the targets named on its command line
# one after another (.NOTPARALLEL), and most here are one source file each,
# so -j2 would not run two compilers; Ninja builds them all side by side.
generator=()
[ -f "$build/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchain-aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DDEIXIS_SANITIZE=OFF -DDEIXIS_FUZZ=OFF -DDEIXIS_BUILD_BENCH=OFF \
  -DDEIXIS_BUILD_DEVICES=ON -DDEIXIS_WERROR="$werror" -DDEIXIS_HOST_CLI="$PWD/$host_build/cli/deixis" > /dev/null
# The tests run here: the code a headset runs (features, engine, weights
# with the official parity, IK, pipeline, C API) and tests/aarch64 (whole
# sessions against the host's deixis; the C API's command-line checks with
# every program through the emulator). Left out, and not built:
# - tests that start an aarch64 program from a shell, which the kernel cannot
#   run without binfmt_misc: capi_readme_example_c, capi_c99_equals_cli and
#   capi_c99_equals_cli_settings (run as aarch64_capi_* through the
#   emulator), weights_hostile_input_test and ik_hostile_input_test (they
#   run the CLI; their parsers are the same code on every architecture and
#   the sanitizer pass runs them), capi_csharp_mono (the host's Mono cannot
#   load an aarch64 library; capi_c_layout is its helper);
# - weights_export_test: the host's Python, no aarch64 code;
# - ik_bvh_test, ik_skeleton_test: the BVH and skeleton-file text formats,
#   the same parsing code on every architecture (both x86-64 passes run
#   them); their compile was 85 CPU-s of this pass. The IK solver, rig and
#   official-output tests run here;
tests='^(weights_|features_|engine_|ik_|pipeline_|capi_|aarch64_)'
skip='^(weights_export_test|weights_hostile_input_test|ik_hostile_input_test|capi_readme_example_c|capi_c99_equals_cli|capi_c99_equals_cli_settings|capi_csharp_mono|ik_bvh_test|ik_skeleton_test)$'
mapfile -t run < <(ctest --test-dir "$build" -N -R "$tests" -E "$skip" | sed -n 's/^ *Test *#[0-9]*: \([A-Za-z0-9_]*\)$/\1/p')
# What a headset runs (the CLI, libdeixis.so, deixisd), the programs of the
# tests above (a test program is the target of its name; the aarch64_capi_
# tests run the C clients and the CLI) and nothing else: not the device,
# scene and service tests, which would double the build under CI's time
# budget without running here.
if [ -f "$build/build.ninja" ]; then
  mapfile -t all_targets < <(ninja -C "$build" -t targets all | sed -n 's/^\([A-Za-z0-9_]*\): phony$/\1/p')
else  # a build folder made earlier with Makefiles
  mapfile -t all_targets < <(cmake --build "$build" --target help | sed -n 's/^\.\.\. \([A-Za-z0-9_]*\).*/\1/p')
fi
wanted=" deixis deixisd deixis_shared capi_c99_client capi_readme_example_c ${run[*]} "
targets=()
for t in "${all_targets[@]}"; do
  [[ "$wanted" == *" $t "* ]] && targets+=("$t")
done
build_started=$SECONDS
cmake --build "$build" -j"$jobs" --target "${targets[@]}"
echo "   built ${#targets[@]} targets in $((SECONDS - build_started)) s"
# The programs a headset runs, where this tree has them, are aarch64 code.
for program in cli/deixis service/deixisd; do
  if [ -f "$build/$program" ]; then
    aarch64-linux-gnu-readelf -h "$build/$program" | grep -q 'Machine:.*AArch64' \
      || { echo "$build/$program is not an aarch64 program"; exit 1; }
    echo "   $program: aarch64, $(stat -c %s "$build/$program") bytes"
  fi
done

echo "== aarch64 tests under qemu-aarch64 (${#run[@]} tests)"
tests_started=$SECONDS
ctest --test-dir "$build" -j"$jobs" --output-on-failure -R "$tests" -E "$skip"
echo "   tests: $((SECONDS - tests_started)) s"
echo "== aarch64 pass: $((SECONDS - started)) s"
