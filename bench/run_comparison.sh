#!/usr/bin/env bash
# Engine benchmarks against ONNX Runtime and the PyTorch model, in one run, on one core
# (bench/README.md, "## Engine").
#
#   bench/run_comparison.sh [--shared DIR] [--build-dir DIR] [--repetitions N] [--no-build] [--native]
#                           [--install-ort] [--no-ort]
#
#   --shared DIR      reference material (default: ../shared next to the repo); the official right
#                     checkpoint there is exported to a temporary .bin for the C++ side and loaded
#                     by the PyTorch side. Without it: C++ on seeded random weights, no PyTorch.
#   --build-dir DIR   Release build to use (default: build-bench in the repo); configured and
#                     built unless --no-build.
#   --repetitions N   Google Benchmark repetitions of 0.1 s each (default 20); the PyTorch side
#                     times 3000 single calls. Medians are the headline, minima the best case.
#   --cpu N           core to pin both sides to (default 0).
#   --native          also build DIR-native with -march=native and time it (an extra, labelled
#                     figure: the project's own build does not use -march=native).
#   --install-ort     run `npm ci --ignore-scripts` in bench/ort first (the ONNX Runtime CPU
#                     library from the npm registry, pinned by bench/ort/package-lock.json).
#   --no-ort          skip ONNX Runtime. It is skipped anyway, with a message, when its C API
#                     headers (DIR/peers/onnxruntime) or its library (bench/ort/node_modules) are absent.
#
# ONNX Runtime: bench/export_onnx.py exports the official module and its rewrites to a temporary
# folder (parity with the reference windows checked in PyTorch), then bench/ort/ort_window_forward
# checks them again under ORT and times each with one thread (fastest configuration = baseline).
#
# Both sides are pinned to one core (taskset -c 0, when available). Nothing is downloaded;
# the converted weights live in a temporary directory removed on exit.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
shared="$repo/../shared"
build="$repo/build-bench"
reps=20
cpu=0
do_build=1
native=0
install_ort=0
use_ort=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --shared) shared=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --repetitions) reps=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --native) native=1; shift ;;
    --install-ort) install_ort=1; shift ;;
    --no-ort) use_ort=0; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "run_comparison.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

py=/usr/bin/python3  # Debian's python3 with python3-torch, not a pyenv one
[[ -x $py ]] || { echo "run_comparison.sh: $py not found (needs Debian's python3-torch)" >&2; exit 2; }
pin=()
if command -v taskset >/dev/null 2>&1; then pin=(taskset -c "$cpu"); fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

build_one() {  # dir, extra CXX flags
  local dir=$1 flags=$2
  if [[ $do_build == 1 ]]; then
    cmake -S "$repo" -B "$dir" -DDEIXIS_WERROR=ON -DDEIXIS_BUILD_DEVICES=OFF -DCMAKE_BUILD_TYPE=Release \
      ${flags:+-DCMAKE_CXX_FLAGS="$flags"} >"$tmp/cmake-$(basename "$dir").log" \
      || { cat "$tmp/cmake-$(basename "$dir").log" >&2; exit 1; }
    cmake --build "$dir" -j2 --target bench_engine engine_calls >&2
    if cmake --build "$dir" --target help | grep -q bench_pipeline; then
      cmake --build "$dir" -j2 --target bench_pipeline >&2
    fi
    if [[ $use_ort == 1 ]] && cmake --build "$dir" --target help | grep -q ort_window_forward; then
      cmake --build "$dir" -j2 --target ort_window_forward >&2
    fi
  fi
  [[ -x $dir/bench/bench_engine ]] || { echo "run_comparison.sh: no $dir/bench/bench_engine" >&2; exit 1; }
}

if [[ $install_ort == 1 ]]; then
  (cd "$repo/bench/ort" && npm ci --ignore-scripts --no-audit --no-fund >&2)
fi
build_one "$build" ""
# GCC 12's AVX-512 headers trip -Wuninitialized on their own `__m512 __Y = __Y;`
# (GCC bug 105593, fixed in GCC 13), so this extra build keeps those as warnings.
[[ $native == 1 ]] && build_one "$build-native" "-march=native -Wno-error=uninitialized -Wno-error=maybe-uninitialized"

pt="$shared/official/ismar2023-right.pt"
ref="$shared/official/ismar2023-right.reference.json"
weights="seeded random"
if [[ -f $pt && -f $ref ]]; then
  "$py" "$repo/weights/export.py" "$pt" --bin "$tmp/right.bin" >&2
  export DEIXIS_BENCH_WEIGHTS="$tmp/right.bin"
  weights="official right checkpoint (exported at run time)"
else
  unset DEIXIS_BENCH_WEIGHTS
  echo "run_comparison.sh: $pt not found: C++ on seeded random weights, PyTorch baseline skipped" >&2
fi

load() { cut -d' ' -f1-3 /proc/loadavg; }

run_cpp() {  # dir, output json; the two-thread batch runs unpinned below (pinned, both threads share a core)
  "${pin[@]}" "$1/bench/bench_engine" --benchmark_filter=-threads:2 --benchmark_repetitions="$reps" --benchmark_min_time=0.1 \
    --benchmark_display_aggregates_only=true \
    --benchmark_out="$2" --benchmark_out_format=json >&2
}

echo "== $(date -u +%FT%TZ)  $(lscpu | sed -n 's/^Model name: *//p')  load: $(load)" >&2
loads="C++ $(load)"
run_cpp "$build" "$tmp/cpp.json"
loads="$loads; C++ per call $(load)"
"${pin[@]}" "$build/bench/engine_calls" >"$tmp/calls.json"
# Scaling to both cores: one batch of 64 per thread, not pinned (the pinned
# run above puts both threads on one core), beside one batch in the same run.
loads="$loads; both cores $(load)"
"$build/bench/bench_engine" --benchmark_filter='^BM_RetargeterBatch/64(/real_time/threads:2)?$' \
  --benchmark_repetitions="$reps" --benchmark_min_time=0.1 --benchmark_display_aggregates_only=true \
  --benchmark_out="$tmp/scaling.json" --benchmark_out_format=json >&2
echo '{}' >"$tmp/pipeline.json"
if [[ -x $build/bench/bench_pipeline ]]; then  # the Avatar frame (network + IK) beside the engine's
  loads="$loads; pipeline $(load)"
  "${pin[@]}" "$build/bench/bench_pipeline" --benchmark_filter='^BM_AvatarFrame30$' --benchmark_repetitions="$reps" \
    --benchmark_min_time=0.1 --benchmark_display_aggregates_only=true \
    --benchmark_out="$tmp/pipeline.json" --benchmark_out_format=json >&2
fi
echo '{}' >"$tmp/ort.json"
ort_bin="$build/bench/ort/ort_window_forward"
if [[ -n ${DEIXIS_BENCH_WEIGHTS:-} && $use_ort == 1 && -x $ort_bin ]]; then
  loads="$loads; ORT $(load)"
  "$py" "$repo/bench/export_onnx.py" "$pt" --reference "$ref" --out-dir "$tmp/onnx" >&2
  "${pin[@]}" "$ort_bin" "$ref" "$tmp"/onnx/*.onnx >"$tmp/ort.json"
elif [[ $use_ort == 1 ]]; then
  echo "run_comparison.sh: ONNX Runtime skipped (no $ort_bin: ORT headers in $shared/peers/onnxruntime" \
       "and bench/ort/node_modules are needed; --install-ort installs the library)" >&2
fi
if [[ -n ${DEIXIS_BENCH_WEIGHTS:-} ]]; then
  loads="$loads; PyTorch $(load)"
  "${pin[@]}" "$py" "$repo/bench/pytorch_baseline.py" "$pt" --reference "$ref" >"$tmp/torch.json"
else
  echo '{}' >"$tmp/torch.json"
fi
[[ $native == 1 ]] && run_cpp "$build-native" "$tmp/cpp-native.json"
[[ -f $tmp/cpp-native.json ]] || echo '{}' >"$tmp/cpp-native.json"

loads="$loads; end $(load)"
"$py" - "$tmp/cpp.json" "$tmp/torch.json" "$tmp/cpp-native.json" "$weights" "${pin[*]:-none}" "$tmp/ort.json" \
  "$loads" "$tmp/calls.json" "$tmp/pipeline.json" "$tmp/scaling.json" <<'EOF'
import json, statistics, sys
cpp_path, torch_path, native_path, weights, pin, ort_path, loads, calls_path, pipeline_path, scaling_path = sys.argv[1:11]

def per_rep(path):
    """run_name -> (real-time means, cpu-time means) of each repetition, microseconds."""
    try:
        data = json.load(open(path))
    except (OSError, ValueError):
        return {}
    out = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "iteration":
            assert b["time_unit"] == "ns", b["time_unit"]
            real, cpu = out.setdefault(b["run_name"], ([], []))
            real.append(b["real_time"] / 1e3)
            cpu.append(b["cpu_time"] / 1e3)
    return out

cpp, native, pipeline = per_rep(cpp_path), per_rep(native_path), per_rep(pipeline_path)
torch = json.load(open(torch_path))
rows = []  # label, wall median, wall min, cpu median, note

def cpp_row(label, name, src):
    if name not in src:
        return None
    real, cpu = src[name]
    r = (statistics.median(real), min(real), statistics.median(cpu))
    rows.append((label,) + r + (f"max {max(real):.2f}; {len(real)} reps",))
    return r

def items_row(label, name, path):
    """Throughput (items per second of CPU time and of real time) of a batch benchmark."""
    try:
        data = json.load(open(path))
    except (OSError, ValueError):
        data = {}
    its = [b for b in data.get("benchmarks", []) if b.get("run_type") == "iteration" and b["run_name"] == name]
    if not its:
        return None
    per_real = [b["items_per_second"] for b in its]
    # items_per_second is per real second with UseRealTime, per CPU second otherwise
    rows.append((label, statistics.median(per_real) / 1e3, min(per_real) / 1e3, None,
                 f"thousand avatar-frames/s (median, min of {len(its)} reps)"))
    return statistics.median(per_real)

fwd = cpp_row("C++ window forward (BM_WindowForward)", "BM_WindowForward", cpp)
frame = cpp_row("C++ Retargeter frame (BM_RetargeterFrame)", "BM_RetargeterFrame", cpp)
moving = cpp_row("C++ frame, moving targets (..MovingTarget)", "BM_RetargeterFrameMovingTarget", cpp)
cpp_row("C++ features, one row (BM_Features)", "BM_Features", cpp)
cpp_row("C++ Avatar pipeline frame: network + CCD IK (BM_AvatarFrame30, shipped model)", "BM_AvatarFrame30", pipeline)
for isa in ("sse2", "avx2", "avx512"):
    cpp_row(f"  C++ window forward, {isa} build (BM_WindowForwardIsa)", f"BM_WindowForwardIsa/{isa}", cpp)
for name in ("BM_RetargeterBatch/1", "BM_RetargeterBatch/8", "BM_RetargeterBatch/64"):
    items_row(f"C++ {name}", name, cpp_path)
one = items_row("C++ BM_RetargeterBatch/64, unpinned, one thread", "BM_RetargeterBatch/64", scaling_path)
two = items_row("C++ BM_RetargeterBatch/64/real_time/threads:2, unpinned: both cores, in total",
                "BM_RetargeterBatch/64/real_time/threads:2", scaling_path)
if one and two:
    rows.append(("  scaling to both cores", two / one, None, None, "x the one-thread figure of the same run"))
calls = json.load(open(calls_path))
per_call = {}
for key, label in (("window_forward", "C++ window forward, per call"), ("retargeter_frame", "C++ Retargeter frame, per call"),
                   ("retargeter_frame_moving", "C++ frame, moving targets, per call"),
                   ("batch64_per_avatar_frame", "C++ RetargeterBatch of 64, per avatar-frame")):
    c = calls.get(key)
    if c:
        per_call[key] = (c["median_us"], c["min_us"], c["cpu_median_us"])
        rows.append((label,) + per_call[key] + (f"engine_calls, {calls.get('isa')} kernels",))
        if key == "retargeter_frame" and "mean_us" in c:
            rows.append(("C++ Retargeter frame, per call, mean over the session", c["mean_us"], None, None,
                         "every frame, those recomputing the gates after a target switch included"))
ort = json.load(open(ort_path))
ox = None
if "median_us" in ort:
    v = ort["variants"][ort["variant"]]
    ox = (ort["median_us"], v["min_us"], ort["cpu_median_us"])
    rows.append((f"ONNX Runtime {ort['onnxruntime']} window forward, fastest",) + ox +
                (f"{ort['variant']}; {ort['calls']} calls",))
    for k, o in ort["variants"].items():
        if k != ort["variant"]:
            rows.append(("  ORT, " + k, o["median_us"], o["min_us"], o["cpu_median_us"], ""))
pt = None
if "median_us" in torch:
    v = torch["variants"][torch["variant"]]
    pt = (torch["median_us"], v["min_us"], torch["cpu_median_us"])
    rows.append(("PyTorch window forward, fastest variant",) + pt +
                (f"{torch['variant']}; q1 {v['q1_us']:.1f}, q3 {v['q3_us']:.1f}; {torch['repetitions']} calls",))
    for k, o in torch["variants"].items():
        if k != torch["variant"]:
            rows.append(("  PyTorch, " + k, o["median_us"], o["min_us"], o["cpu_median_us"], ""))
nfwd = cpp_row("[-march=native build] C++ window forward", "BM_WindowForward", native)
nframe = cpp_row("[-march=native build] C++ Retargeter frame", "BM_RetargeterFrame", native)
nmoving = cpp_row("[-march=native build] C++ frame, moving targets", "BM_RetargeterFrameMovingTarget", native)
cpp_row("[-march=native build] C++ features", "BM_Features", native)
rows.append(("Paper's budget per frame", 3700.0, None, None, ""))
ratios = []
# Like with like: per-call medians on every side (engine_calls, ort_window_forward, pytorch_baseline).
if ox and per_call:
    for label, key, note in (("ORT / C++ window forward (per call)", "window_forward", "target >= 5x"),
                             ("ORT / C++ Retargeter frame (per call)", "retargeter_frame", "target >= 15x"),
                             ("ORT / C++ frame, moving targets (per call)", "retargeter_frame_moving", "")):
        c = per_call[key]
        ratios.append((label, ox[0] / c[0], ox[1] / c[1], ox[2] / c[2], note))
if pt and per_call:
    for label, key, note in (("PyTorch / C++ Retargeter frame (per call)", "retargeter_frame", "target >= 200x"),
                             ("PyTorch / C++ frame, moving targets (per call)", "retargeter_frame_moving", "")):
        c = per_call[key]
        ratios.append((label, pt[0] / c[0], pt[1] / c[1], pt[2] / c[2], note))
if "batch64_per_avatar_frame" in per_call:
    c = per_call["batch64_per_avatar_frame"]
    rows.append(("RetargeterBatch of 64: thousand avatar-frames/s", 1e3 / c[0], 1e3 / c[1], 1e3 / c[2],
                 "one core, from the per-call median; target >= 300"))
if ox:
    for label, c, note in (("ORT / C++ window forward (Google Benchmark means)", fwd, ""),
                           ("ORT / C++ Retargeter frame (Google Benchmark means)", frame, ""),
                           ("ORT / C++ frame, moving targets (Google Benchmark means)", moving, "")):
        if c:
            ratios.append((label, ox[0] / c[0], ox[1] / c[1], ox[2] / c[2], note))
if pt:
    for label, c, note in (("PyTorch / C++ window forward", fwd, "target >= 50x"),
                           ("PyTorch / C++ Retargeter frame", frame, "target >= 200x"),
                           ("PyTorch / C++ frame, moving targets", moving, "target >= 200x"),
                           ("PyTorch / [-march=native] window forward", nfwd, ""),
                           ("PyTorch / [-march=native] Retargeter frame", nframe, ""),
                           ("PyTorch / [-march=native] moving targets", nmoving, "")):
        if c:
            ratios.append((label, pt[0] / c[0], pt[1] / c[1], pt[2] / c[2], note))
    e = torch["variants"].get("eager_blend_weights")
    if e and frame:
        ratios.append(("eager PyTorch (official layout) / C++ frame", e["median_us"] / frame[0], e["min_us"] / frame[1],
                       e["cpu_median_us"] / frame[2], "eager_blend_weights, not the fastest"))
if frame:
    ratios.append(("Budget 3.7 ms / C++ Retargeter frame", 3700 / frame[0], 3700 / frame[1], 3700 / frame[2],
                   "target: frame <= 4 us"))

def f(x, unit=""):
    return "" if x is None else f"{x:.2f}{unit}" if not unit else f"{x:.1f}{unit}"

w = max(len(r[0]) for r in rows + ratios)
print(f"weights: {weights}; pinned: {pin}; load average (1, 5, 15 min) at each stage: {loads}")
print("wall = real time; C++: median / min over repetitions of each repetition's mean; PyTorch: median / min of "
      "single calls; cpu = the process's (C++) or thread's (PyTorch) CPU time, median")
print(f"{'microseconds':{w}}  {'wall med':>9}  {'wall min':>9}  {'cpu med':>9}  notes")
for label, m, lo, c, note in rows:
    print(f"{label:{w}}  {f(m):>9}  {f(lo):>9}  {f(c):>9}  {note}")
for label, m, lo, c, note in ratios:
    print(f"{label:{w}}  {f(m, 'x'):>9}  {f(lo, 'x'):>9}  {f(c, 'x'):>9}  {note}")
EOF
