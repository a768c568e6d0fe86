// ONNX Runtime peer for BM_WindowForward (bench/README.md, "ONNX Runtime"):
// one window forward (user window + avatar window -> y, batch 1) through the
// ORT C API, timed the way a C++ user would run it at its fastest.
//
//   ort_window_forward REFERENCE.json MODEL.onnx [MODEL.onnx ...] [--calls N] [--warmup N]
//
// For every model and every session configuration below: check all reference
// windows to 1e-5 (max abs; exit 1 otherwise), then time N single Run() calls
// after a warm-up. Sessions: one intra-op and one inter-op thread, sequential
// execution, spinning off (one thread has nothing to spin for), the CPU
// arena, inputs and the output as OrtValues created once over this
// program's own buffers (Run writes into the preallocated output). The
// configurations differ in the graph optimisation level (ORT_ENABLE_ALL,
// and EXTENDED / BASIC in case a fusion does not pay at this size); the
// fastest is the baseline. Prints one line per configuration on stderr and
// one JSON object on stdout. Per call: wall clock (steady_clock) and the
// thread's CPU time, medians in microseconds.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/file_io.hpp"
#include "onnxruntime_c_api.h"

namespace {

constexpr int kFrames = 20, kRow = 16, kOutputs = 21;
constexpr double kTolerance = 1e-5;

const OrtApi* g_ort = nullptr;

/// Ends the program with ORT's message when a call fails (a benchmark that
/// cannot set up has nothing to time).
void check(OrtStatus* status, const char* what) {
  if (status == nullptr) return;
  std::fprintf(stderr, "ort_window_forward: %s: %s\n", what, g_ort->GetErrorMessage(status));
  g_ort->ReleaseStatus(status);
  std::exit(2);
}

struct Case {
  std::vector<float> user, avatar, expected;  // 20x16 row-major, 20x16, 21
};

std::vector<Case> read_reference(const std::string& path) {
  std::string text;
  const deixis::Status st = deixis::read_file(path, text);
  if (!st.is_ok()) {
    std::fprintf(stderr, "ort_window_forward: %s\n", st.message().c_str());
    std::exit(2);
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.contains("cases") || !j["cases"].is_array()) {
    std::fprintf(stderr, "ort_window_forward: %s: not a reference file (no \"cases\" array)\n", path.c_str());
    std::exit(2);
  }
  std::vector<Case> cases;
  for (std::size_t c = 0; c < j["cases"].size(); ++c) {
    const auto& jc = j["cases"][c];
    Case k;
    for (const char* key : {"local", "remote"}) {
      std::vector<float>& dst = std::strcmp(key, "local") == 0 ? k.user : k.avatar;
      if (!jc.contains(key) || jc[key].size() != kFrames) {
        std::fprintf(stderr, "ort_window_forward: %s: case %zu: \"%s\" is not %d rows\n", path.c_str(), c, key,
                     kFrames);
        std::exit(2);
      }
      for (const auto& row : jc[key]) {
        if (row.size() != kRow) {
          std::fprintf(stderr, "ort_window_forward: %s: case %zu: a \"%s\" row is not %d numbers\n", path.c_str(),
                       c, key, kRow);
          std::exit(2);
        }
        for (const auto& v : row) dst.push_back(v.get<float>());
      }
    }
    if (!jc.contains("output") || jc["output"].size() != kOutputs) {
      std::fprintf(stderr, "ort_window_forward: %s: case %zu: \"output\" is not %d numbers\n", path.c_str(), c,
                   kOutputs);
      std::exit(2);
    }
    for (const auto& v : jc["output"]) k.expected.push_back(v.get<float>());
    cases.push_back(std::move(k));
  }
  if (cases.empty()) {
    std::fprintf(stderr, "ort_window_forward: %s: no cases\n", path.c_str());
    std::exit(2);
  }
  return cases;
}

double thread_cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Timing {
  std::string model, level;
  double wall_median_us, wall_min_us, cpu_median_us, max_abs_error;
};

Timing run_one(OrtEnv* env, const std::string& model_path, GraphOptimizationLevel level, const char* level_name,
               const std::vector<Case>& cases, int warmup, int calls) {
  OrtSessionOptions* opt = nullptr;
  check(g_ort->CreateSessionOptions(&opt), "CreateSessionOptions");
  check(g_ort->SetIntraOpNumThreads(opt, 1), "SetIntraOpNumThreads");
  check(g_ort->SetInterOpNumThreads(opt, 1), "SetInterOpNumThreads");
  check(g_ort->SetSessionExecutionMode(opt, ORT_SEQUENTIAL), "SetSessionExecutionMode");
  check(g_ort->SetSessionGraphOptimizationLevel(opt, level), "SetSessionGraphOptimizationLevel");
  check(g_ort->AddSessionConfigEntry(opt, "session.intra_op.allow_spinning", "0"), "allow_spinning");
  if (const char* prefix = std::getenv("DEIXIS_ORT_PROFILE")) check(g_ort->EnableProfiling(opt, prefix), "EnableProfiling");
  OrtSession* session = nullptr;
  check(g_ort->CreateSession(env, model_path.c_str(), opt, &session), model_path.c_str());

  OrtMemoryInfo* mem = nullptr;
  check(g_ort->CreateCpuMemoryInfo(OrtArenaAllocator, OrtMemTypeDefault, &mem), "CreateCpuMemoryInfo");
  // Our own buffers; the OrtValues view them, so a new window is a memcpy.
  std::vector<float> user(kFrames * kRow), avatar(kFrames * kRow), y(kOutputs);
  const int64_t window_shape[3] = {1, kFrames, kRow}, out_shape[2] = {1, kOutputs};
  OrtValue *in_user = nullptr, *in_avatar = nullptr, *out_y = nullptr;
  check(g_ort->CreateTensorWithDataAsOrtValue(mem, user.data(), user.size() * sizeof(float), window_shape, 3,
                                              ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT, &in_user),
        "user tensor");
  check(g_ort->CreateTensorWithDataAsOrtValue(mem, avatar.data(), avatar.size() * sizeof(float), window_shape, 3,
                                              ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT, &in_avatar),
        "avatar tensor");
  check(g_ort->CreateTensorWithDataAsOrtValue(mem, y.data(), y.size() * sizeof(float), out_shape, 2,
                                              ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT, &out_y),
        "output tensor");
  const char* input_names[2] = {"user", "avatar"};
  const char* output_names[1] = {"y"};
  const OrtValue* inputs[2] = {in_user, in_avatar};
  auto call = [&](const Case& c) {
    std::memcpy(user.data(), c.user.data(), user.size() * sizeof(float));
    std::memcpy(avatar.data(), c.avatar.data(), avatar.size() * sizeof(float));
    check(g_ort->Run(session, nullptr, input_names, inputs, 2, output_names, 1, &out_y), "Run");
  };

  double worst = 0.0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    call(cases[c]);
    for (int k = 0; k < kOutputs; ++k) {
      const double e = std::abs(static_cast<double>(y[static_cast<std::size_t>(k)]) - cases[c].expected[static_cast<std::size_t>(k)]);
      if (!(e <= kTolerance)) {
        std::fprintf(stderr, "ort_window_forward: %s (%s): case %zu output %d: %.7g, reference %.7g: FAILS 1e-5\n",
                     model_path.c_str(), level_name, c, k, static_cast<double>(y[static_cast<std::size_t>(k)]),
                     static_cast<double>(cases[c].expected[static_cast<std::size_t>(k)]));
        std::exit(1);
      }
      worst = std::max(worst, e);
    }
  }
  for (int k = 0; k < warmup; ++k) call(cases[static_cast<std::size_t>(k) % cases.size()]);
  std::vector<double> wall, cpu;
  wall.reserve(static_cast<std::size_t>(calls));
  cpu.reserve(static_cast<std::size_t>(calls));
  for (int k = 0; k < calls; ++k) {
    const Case& c = cases[static_cast<std::size_t>(k) % cases.size()];
    const double c0 = thread_cpu_ns();
    const auto t0 = std::chrono::steady_clock::now();
    call(c);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_ns();
    wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    cpu.push_back((c1 - c0) / 1e3);
  }
  g_ort->ReleaseValue(out_y);
  g_ort->ReleaseValue(in_avatar);
  g_ort->ReleaseValue(in_user);
  g_ort->ReleaseMemoryInfo(mem);
  g_ort->ReleaseSession(session);
  g_ort->ReleaseSessionOptions(opt);
  const std::string base = model_path.substr(model_path.find_last_of('/') + 1);
  return {base, level_name, median(wall), *std::min_element(wall.begin(), wall.end()), median(cpu), worst};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> models;
  std::string reference;
  int calls = 5000, warmup = 500;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if ((a == "--calls" || a == "--warmup") && k + 1 < argc) {
      const int v = std::atoi(argv[++k]);
      if (v <= 0) {
        std::fprintf(stderr, "ort_window_forward: %s needs a positive number\n", a.c_str());
        return 2;
      }
      (a == "--calls" ? calls : warmup) = v;
    } else if (reference.empty()) {
      reference = a;
    } else {
      models.push_back(a);
    }
  }
  if (reference.empty() || models.empty()) {
    std::fprintf(stderr, "usage: ort_window_forward REFERENCE.json MODEL.onnx [MODEL.onnx ...] [--calls N] [--warmup N]\n");
    return 2;
  }
  const OrtApiBase* base = OrtGetApiBase();
  g_ort = base->GetApi(ORT_API_VERSION);
  if (g_ort == nullptr) {
    std::fprintf(stderr, "ort_window_forward: the library (%s) does not offer API version %d\n",
                 base->GetVersionString(), ORT_API_VERSION);
    return 2;
  }
  const std::vector<Case> cases = read_reference(reference);
  OrtEnv* env = nullptr;
  check(g_ort->CreateEnv(ORT_LOGGING_LEVEL_ERROR, "deixis-bench", &env), "CreateEnv");

  const struct {
    GraphOptimizationLevel level;
    const char* name;
  } levels[] = {{ORT_ENABLE_ALL, "ORT_ENABLE_ALL"}, {ORT_ENABLE_EXTENDED, "ORT_ENABLE_EXTENDED"},
                {ORT_ENABLE_BASIC, "ORT_ENABLE_BASIC"}};
  std::vector<Timing> results;
  for (const std::string& m : models) {
    for (const auto& l : levels) {
      results.push_back(run_one(env, m, l.level, l.name, cases, warmup, calls));
      const Timing& t = results.back();
      std::fprintf(stderr, "ort_window_forward: %-14s %-20s median %7.2f us (min %.2f, cpu-time median %.2f; "
                   "max abs err vs reference %.2g over %zu windows)\n",
                   t.model.c_str(), t.level.c_str(), t.wall_median_us, t.wall_min_us, t.cpu_median_us,
                   t.max_abs_error, cases.size());
    }
  }
  g_ort->ReleaseEnv(env);

  std::size_t best = 0, best_cpu = 0;
  for (std::size_t k = 1; k < results.size(); ++k) {
    if (results[k].wall_median_us < results[best].wall_median_us) best = k;
    if (results[k].cpu_median_us < results[best_cpu].cpu_median_us) best_cpu = k;
  }
  nlohmann::json out;
  out["benchmark"] = "ort_window_forward";
  out["onnxruntime"] = base->GetVersionString();
  out["median_us"] = results[best].wall_median_us;
  out["min_us"] = results[best].wall_min_us;
  out["variant"] = results[best].model + " " + results[best].level;
  out["cpu_median_us"] = results[best_cpu].cpu_median_us;
  out["cpu_variant"] = results[best_cpu].model + " " + results[best_cpu].level;
  out["calls"] = calls;
  out["warmup"] = warmup;
  out["reference_cases"] = cases.size();
  for (const Timing& t : results)
    out["variants"][t.model + " " + t.level] = {{"median_us", t.wall_median_us},
                                                 {"min_us", t.wall_min_us},
                                                 {"cpu_median_us", t.cpu_median_us},
                                                 {"max_abs_error", t.max_abs_error}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
