# Cross build for 64-bit ARM Linux (a headset's or a board's own processor)
# with Debian's cross compiler and Debian's multiarch :arm64 libraries:
#
#   apt-get install g++-aarch64-linux-gnu qemu-user pkg-config \
#       libhidapi-dev:arm64 libusb-1.0-0-dev:arm64 zlib1g-dev:arm64   # after dpkg --add-architecture arm64
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake
#
# No sysroot: Debian's multiarch layout keeps the arm64 libraries in
# /usr/lib/aarch64-linux-gnu beside the host's, and the header-only
# dependencies (Eigen, nlohmann-json, Catch2) are the host's, which are the
# same for every architecture. tests/run_aarch64.sh uses this file.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(DEIXIS_CROSS_TRIPLET aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${DEIXIS_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${DEIXIS_CROSS_TRIPLET}-g++)
# find_library looks in /usr/lib/aarch64-linux-gnu, never in the host's x86_64 folder.
set(CMAKE_LIBRARY_ARCHITECTURE ${DEIXIS_CROSS_TRIPLET})

# Libraries, headers and CMake packages come from the cross compiler's own
# tree first, then from the multiarch folders under /; programs run during
# the build or the tests (python3 for the exporter) are the host's.
set(CMAKE_FIND_ROOT_PATH /usr/${DEIXIS_CROSS_TRIPLET} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (hidapi) reads the arm64 .pc files only.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${DEIXIS_CROSS_TRIPLET}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# ctest and add_custom_command run the target's programs through QEMU's user
# emulation (no binfmt_misc needed); -L is where it finds the arm64 loader,
# the cross compiler's. That loader must get the C library of its own build:
# the :arm64 packages above bring another glibc build into
# /lib/aarch64-linux-gnu, which the host's ld.so.cache lists first, and the
# mismatched pair hangs in the first pthread_create. LD_LIBRARY_PATH (the
# guest's, -E) puts the cross tree's libc and libstdc++ first.
find_program(DEIXIS_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(DEIXIS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${DEIXIS_QEMU_AARCH64} -L /usr/${DEIXIS_CROSS_TRIPLET}
      -E LD_LIBRARY_PATH=/usr/${DEIXIS_CROSS_TRIPLET}/lib)
endif()
