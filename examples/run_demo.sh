#!/usr/bin/env bash
# The README's first command: installs what building and running the main
# job needs (Debian 12, as root or through sudo), builds only the `deixis`
# program (with the web viewer for the HTML report), and runs the main job
# on the built-in model and the demo session. The test suite's extra
# packages (PyTorch, clang, Catch2, ...) are installed by tests/run_all.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo > /dev/null || { echo "run_demo.sh: not root and no sudo; run it as root" >&2; exit 1; }
  as_root=(sudo)
fi
packages=(cmake make g++ pkg-config libeigen3-dev nlohmann-json3-dev)
# The viewer's bundle (three.js, esbuild) comes from npm at build time, from viewer/package-lock.json.
command -v node > /dev/null || packages+=(nodejs)
command -v npm > /dev/null || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq "${missing[@]}"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDEIXIS_BUILD_TESTS=OFF -DDEIXIS_BUILD_BENCH=OFF \
  -DDEIXIS_BUILD_DEVICES=OFF -DDEIXIS_BUILD_SERVICE=OFF > /dev/null
cmake --build build -j"$(nproc)" --target deixis
build/cli/deixis retarget --bvh demo-avatar.bvh --html demo-avatar.html --out demo-avatar.csv examples/demo-session.csv
