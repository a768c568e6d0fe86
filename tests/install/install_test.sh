#!/usr/bin/env bash
# cmake --install, then build and run a consumer with find_package(deixis).
set -euo pipefail
build_dir="$1"; source_dir="$2"; weights="$3"
prefix="$build_dir/tests/install-prefix"
rm -rf "$prefix" "$build_dir/tests/install-consumer"
cmake --install "$build_dir" --prefix "$prefix" > /dev/null
test -f "$prefix/include/deixis/engine/retargeter.hpp"
test -f "$prefix/include/deixis/features/angle_features.hpp"
test -f "$prefix/lib/cmake/deixis/deixisConfig.cmake" || test -f "$prefix/lib64/cmake/deixis/deixisConfig.cmake"
cmake -S "$source_dir/tests/install/consumer" -B "$build_dir/tests/install-consumer" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Debug > /dev/null
cmake --build "$build_dir/tests/install-consumer" > /dev/null
"$build_dir/tests/install-consumer/consumer" "$weights"
