#!/usr/bin/env bash
# cmake --install, then build and run the consumers (consumer/CMakeLists.txt):
# the engine alone without nlohmann-json, everything with find_package, the
# C API through pkg-config, and the README's snippet against <prefix>/include.
set -euo pipefail
build_dir="$1"; source_dir="$2"; weights="$3"
prefix="$build_dir/tests/install-prefix"
work="$build_dir/tests/install-consumer"
rm -rf "$prefix" "$work"
mkdir -p "$work"
cmake --install "$build_dir" --prefix "$prefix" > /dev/null
libdir=lib
[ -d "$prefix/lib64" ] && libdir=lib64
for f in include/deixis/engine/retargeter.hpp include/deixis/pipeline/avatar.hpp include/deixis.h \
         "$libdir/libdeixis.so" "$libdir/libdeixis.a" "$libdir/pkgconfig/deixis.pc" \
         "$libdir/cmake/deixis/deixisConfig.cmake" share/deixis/deixis-default.bin share/doc/deixis/LICENSE; do
  test -e "$prefix/$f" || { echo "not installed: $f"; exit 1; }
done
# The installed weights file is the built-in model.
cmp "$prefix/share/deixis/deixis-default.bin" "$source_dir/weights/deixis-default.bin"
# Only the C API leaves the shared library.
if nm -D --defined-only "$prefix/$libdir/libdeixis.so" | awk '{print $3}' | grep -v '^deixis_' | grep -q .; then
  echo "libdeixis.so exports more than deixis_*:"; nm -D --defined-only "$prefix/$libdir/libdeixis.so" | grep -v ' deixis_'
  exit 1
fi
cmake -DREADME="$source_dir/README.md" -DNAME=avatar -DOUT="$work/readme_snippet.cpp" \
      -P "$source_dir/tests/embed/extract_snippet.cmake"

cmake -S "$source_dir/tests/install/consumer" -B "$work/engine" -DDEIXIS_CONSUMER_KIND=engine \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/engine" > /dev/null
"$work/engine/consumer_engine"

cmake -S "$source_dir/tests/install/consumer" -B "$work/full" -DREADME_SNIPPET="$work/readme_snippet.cpp" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/full" > /dev/null
"$work/full/consumer" "$weights"
"$work/full/consumer_snippet"
LD_LIBRARY_PATH="$prefix/$libdir" "$work/full/consumer_c"
[ -x "$work/full/consumer_devices" ] && "$work/full/consumer_devices"

# Plain C with pkg-config, as a Makefile would (the prefix moved: --define-prefix).
flags=$(PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig" pkg-config --define-prefix --cflags --libs deixis)
cc -std=c99 -Wall -Wextra -Werror -pedantic "$source_dir/tests/install/consumer/c_client.c" -o "$work/c_pkgconfig" $flags
LD_LIBRARY_PATH="$prefix/$libdir" "$work/c_pkgconfig"
