#!/usr/bin/env bash
# Figures of an aarch64 build that an emulator does not distort (issue 17):
# program sizes, memory per avatar, and instructions per frame counted by a
# QEMU plugin (qemu_insn_count.c). Not timings: those need ARM hardware.
#   tests/aarch64/measure.sh [AARCH64_BUILD [HOST_BUILD]]   (defaults: build-aarch64, build)
# Needs the cross build's avatar_footprint target (built here if missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build-aarch64}"
host_build="${2:-build}"
qemu=(qemu-aarch64 -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH=/usr/aarch64-linux-gnu/lib)  # as the toolchain file

cmake --build "$build" --target avatar_footprint > /dev/null
plugin="$build/tests/aarch64/libqemu_insn_count.so"
cc -O2 -shared -fPIC -Wall -Wextra -Werror -o "$plugin" tests/aarch64/qemu_insn_count.c

echo "-- program sizes (bytes: file, then text / data / bss of the loaded image)"
for f in cli/deixis service/deixisd tests/aarch64/avatar_footprint; do
  for b in "$build" "$host_build"; do
    [ -f "$b/$f" ] || continue
    size_tool=size
    [ "$b" = "$build" ] && size_tool=aarch64-linux-gnu-size
    read -r text data bss _ < <($size_tool "$b/$f" | tail -1)
    printf '   %-40s %9s   %s / %s / %s\n' "$b/$f" "$(stat -c %s "$b/$f")" "$text" "$data" "$bss"
  done
done
while IFS= read -r -d '' lib; do
  printf '   %-40s %9s\n' "$lib" "$(stat -c %s "$lib")"
done < <(find "$build" "$host_build" -maxdepth 3 -name 'libdeixis*.so*' -type f -print0 2>/dev/null)

echo "-- memory per avatar, aarch64 (under qemu-aarch64)"
"${qemu[@]}" "$build/tests/aarch64/avatar_footprint" engine 0 | sed 's/^/   /'
if [ -x "$host_build/tests/aarch64/avatar_footprint" ]; then
  echo "-- memory per avatar, this host (native)"
  "$host_build/tests/aarch64/avatar_footprint" engine 0 | sed 's/^/   /'
fi

echo "-- aarch64 instructions per frame (demo session, 570 frames, built-in model)"
count() {
  "${qemu[@]}" -plugin "$plugin" -d plugin "$build/tests/aarch64/avatar_footprint" "$@" 2>&1 >/dev/null \
    | sed -n 's/^guest instructions: //p'
}
base=$(count engine 0)
engine=$(count engine 570)
with_ik=$(count engine+ik 570)
printf '   Retargeter step (features + network + autoregression): %d\n' $(((engine - base) / 570))
printf '   upper-body IK solve (CCD, warm-started):                %d\n' $(((with_ik - engine) / 570))
printf '   (start-up, model load and the 100 avatars above:        %d)\n' "$base"
echo "-- aarch64 instructions per whole-window forward (570 forwards of one avatar's windows)"
kernels=$(count window 570)
plain=$(count window-plain 570)
isa=$("${qemu[@]}" "$build/tests/aarch64/avatar_footprint" window 1 | sed -n 's/.*kernels \([a-z0-9]*\);.*/\1/p')
printf '   %-55s %d\n' "the dispatched kernels ($isa, forward_window):" $(((kernels - base) / 570))
printf '   %-55s %d\n' "the plain Eigen path (forward_window_plain):" $(((plain - base) / 570))
